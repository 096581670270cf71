"""The field's standard learners from the same demonstrations: baselines beside ergodic imitation.

Each baseline turns demonstrations (states and the operator's command u) into a feedback policy
u = pi(x) on the cart-pole state (theta, theta_dot, x, x_dot), trained on exactly the demonstrations one
of the study's task definitions is learned from, nothing more (`TRAINING_DEFINITION`):

- ``bc``: behaviour cloning, a small neural network regressing u on the state (robomimic's BC,
  `imitation`'s ``bc``), on the positives of posonly;
- ``bc-knn``: k-nearest-neighbour regression in the state space (non-parametric: what five demos can
  support without a fit), on the same positives;
- ``bc-neg``: behaviour cloning that also pushes its output away from what the negatives did (a hinge on
  the distance to the negative command, after Grollman & Billard's learning from failed demonstrations),
  on the positives and negatives of posneg.

Everything is numpy/numba written for the purpose, seeded, and bit-for-bit the same on every machine
(ergimit.fpmath's tanh, sin and cos, sums in a fixed order); policies are saved as JSON text weights
(`ergimit.baselines.policy`). The closed-loop evaluation (`ergimit.baselines.rollout`) is the
reconstructions' own: plant, command limits with the track's braking room, hanging start and seeds.
docs/method.md, "Baselines", says why these learners and what every file holds.
"""

from __future__ import annotations

# baseline -> the task definition whose demonstrations it is trained on (the expert subject: its one definition)
TRAINING_DEFINITION = {"bc": "posonly", "bc-knn": "posonly", "bc-neg": "posneg"}
BASELINE_SOURCES = tuple(TRAINING_DEFINITION)
# what each baseline's training set takes from that definition's demonstrations
USES_NEGATIVES = {"bc": False, "bc-knn": False, "bc-neg": True}
