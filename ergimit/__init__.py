"""ergimit: ergodic imitation, learning a task from demonstrations of what to do and what not to do.

Kalinowska, Prabhakar, Fitzsimons, Murphey, "Ergodic imitation: Learning from what to do and
what not to do", ICRA 2021.
"""

__version__ = "0.1.0"
