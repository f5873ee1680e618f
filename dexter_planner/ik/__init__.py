"""Inverse kinematics of the Dexter arm (pure numpy, no ROS).

Closed-loop inverse kinematics (CLIK, seeds 000 and 002) on the geometric
Jacobian, iterated to convergence as a damped Newton / Levenberg-Marquardt
scheme::

    dq = dq0 + J^T (J J^T + lambda^2 I)^-1 (e - J dq0)

which is the damped form of ``dq = J+ e + (I - J+ J) dq0``: the first term
drives the task error ``e`` to zero, the second moves the redundant joints in
the null space of the task towards the middle of their ranges.

Tasks (``m`` task rows on ``k`` free joints):

=================  =================================  ====  ====  =========
service            task                                m     k    redundancy
=================  =================================  ====  ====  =========
``move_arm_c``     pose + elbow angle                   7     8    1
(pose only)        pose                                 6     8    2
``move_arm_c7``    pose + elbow angle, J0 fixed         7     7    0
=================  =================================  ====  ====  =========

Task error ``e`` (SI): position error in m (3 rows), rotation vector of
``R_goal R^T`` in rad (3 rows) and, with an elbow task, the elbow angle error
wrapped to (-pi, pi] times the elbow offset ``|v_e|`` (1 row, m). Scaling the
elbow row by ``|v_e|`` turns it into the arc length the elbow travels about
the shoulder-wrist line: it has the scale of the position rows, and it fades
out by itself where the angle is ill-conditioned (the elbow near the
shoulder-wrist line, ``|v_e|`` small). The Newton step is invariant to this
row scaling; only the damping sees it.

Tolerances: position 0.001 mm, orientation 0.001 deg (angle of the rotation
error), elbow 0.001 deg. A solution is reported successful only when all
three hold and every joint is inside its limits; a returned ``q`` is always
inside the limits.

Start and restarts: the first attempt starts from ``q0`` (warm start: the
previous solution along a path) or, cold, from the nearest entry of a seed
library (:class:`SeedLibrary`: FK of 8000 random joint vectors, compared with
the goal pose and elbow angle using the J0 symmetry; with ``library_size=0``
the home pose instead). If it fails, the next ``library_seeds`` = 10 library
entries are tried, then up to ``restarts`` = 100 uniform random joint vectors
inside the limits, drawn from ``numpy.random.default_rng(seed)``
(deterministic).

Modules:

- :mod:`.solver` -- :class:`IKSolver`: requests, starts and restarts;
- :mod:`.step` -- the damped Newton iteration: damping, singularities, null
  space, joint-limit locking;
- :mod:`.seeds` -- :class:`SeedLibrary`;
- :mod:`.failure` -- the reach test and why a failed solve failed;
- :mod:`.result` -- :class:`IKSolution` and :class:`IKFailure`, the kinds of
  failure (``solution.failure``; ``solution.reason`` is the message).
"""

from .result import IKFailure, IKSolution
from .seeds import SeedLibrary
from .solver import IKSolver

__all__ = [
    "IKFailure",
    "IKSolution",
    "IKSolver",
    "SeedLibrary",
]
