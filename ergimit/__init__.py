"""ergimit: ergodic imitation, learning a task from demonstrations of what to do and what not to do.

Kalinowska, Prabhakar, Fitzsimons, Murphey, "Ergodic imitation: Learning from what to do and
what not to do", ICRA 2021.
"""

import os as _os
import sys as _sys

__version__ = "0.1.0"

# One compile target on every machine (docs/engine.md, "Bit-for-bit on every machine"): numba reads
# NUMBA_CPU_NAME when it is first imported, so this holds where ergimit is imported before numba
# (every command and pipeline job); a value set by the user is kept.
if "numba" not in _sys.modules:
    _os.environ.setdefault("NUMBA_CPU_NAME", "generic")
