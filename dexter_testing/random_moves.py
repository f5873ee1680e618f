"""Random Dexter moves near the current joint vector (no ROS): joint, Cartesian (8-joint IK) and c7.

Every target is built from a joint vector: the current one plus uniform offsets within
``+-span_deg`` on every joint, kept inside a box around home and off the joint limits. A Cartesian
target is the FK pose and elbow angle of that vector, so it is reachable by construction; vectors
whose elbow angle is ill-conditioned (the elbow near the shoulder-wrist line) or whose Jacobian is
near-singular are drawn again.
"""

import enum
from dataclasses import dataclass

import numpy as np


class MoveKind(enum.Enum):
    """Which service a move calls."""

    JOINT = "q"
    CARTESIAN = "c"
    CARTESIAN_J0 = "c7"


@dataclass(frozen=True)
class RandomMove:
    """One random move.

    Attributes
    ----------
    kind : MoveKind
    q_deg : numpy.ndarray
        The joint vector the target comes from, deg (the goal of a joint move).
    p : numpy.ndarray
        FK pose of ``q_deg``: mm and Z-Y-Z deg (Cartesian moves).
    elbow_deg : float
        Elbow angle of ``q_deg``, deg.
    j0_deg : float
        ``q_deg[0]``, deg (the ``j0`` of a c7 move).
    velocity : float
        Ratio of the maximum velocity, (0, 1].
    stop_at : float or None
        Progress (0..1) at which ``stop`` is called, or None for a move that runs to its end.
    """

    kind: MoveKind
    q_deg: np.ndarray
    p: np.ndarray
    elbow_deg: float
    j0_deg: float
    velocity: float
    stop_at: float | None

    def describe(self):
        """One line: the service, its target and velocity."""
        target = (f"q {np.round(self.q_deg, 3).tolist()}" if self.kind == MoveKind.JOINT
                  else f"p {np.round(self.p, 3).tolist()} elbow {self.elbow_deg:.3f}")
        if self.kind == MoveKind.CARTESIAN_J0:
            target += f" j0 {self.j0_deg:.3f}"
        stop = f", stop at progress {self.stop_at:.2f}" if self.stop_at is not None else ""
        return f"move_arm_{self.kind.value} {target} velocity {self.velocity:.3f}{stop}"


class RandomMoves:
    """Draws random moves from the arm's current joint vector.

    Parameters
    ----------
    model : dexter_model.RobotModel
    seed : int
        Seed of the generator (a run is repeatable from its seed).
    span_deg : float
        Largest offset of a target from the current joint vector, per joint, deg.
    box_deg : float
        Targets stay within ``home +- box_deg`` on every joint (the random walk does not drift off).
    margin_deg : float
        Distance kept from every joint limit, deg.
    velocity : tuple of float
        Range of the velocity ratio.
    stop_probability : float
        Share of the moves stopped mid-way.
    kinds : sequence of MoveKind
        Kinds drawn, with equal probability.
    min_elbow_offset_mm : float
        Smallest distance of the elbow from the shoulder-wrist line at a Cartesian target, mm.
    min_manipulability_ratio : float
        Smallest manipulability of a Cartesian target, as a ratio of the manipulability at home.
    """

    def __init__(self, model, seed=0, span_deg=30.0, box_deg=60.0, margin_deg=10.0, velocity=(0.3, 1.0),
                 stop_probability=0.1, kinds=tuple(MoveKind), min_elbow_offset_mm=20.0,
                 min_manipulability_ratio=0.3):
        self.model = model
        self.rng = np.random.default_rng(seed)
        self.span_deg = float(span_deg)
        home = model.to_user(model.home)
        self.lower = np.maximum(home - box_deg, model.to_user(model.limits.lower) + margin_deg)
        self.upper = np.minimum(home + box_deg, model.to_user(model.limits.upper) - margin_deg)
        self.velocity = tuple(float(v) for v in velocity)
        self.stop_probability = float(stop_probability)
        self.kinds = tuple(kinds)
        self.min_elbow_offset_m = 1e-3 * float(min_elbow_offset_mm)
        self.min_manipulability = float(min_manipulability_ratio) * model.manipulability(model.home)

    def _target(self, q_deg):
        """A joint vector within ``span_deg`` of ``q_deg`` and inside the box, deg."""
        low = np.maximum(self.lower, q_deg - self.span_deg)
        high = np.minimum(self.upper, q_deg + self.span_deg)
        return self.rng.uniform(np.minimum(low, high), np.maximum(low, high))

    def _well_conditioned(self, q_rad):
        _, _, offset = self.model.elbow(q_rad)
        return offset >= self.min_elbow_offset_m and self.model.manipulability(q_rad) >= self.min_manipulability

    def next(self, q_current_deg, attempts=100):
        """The next move from the measured joint vector ``q_current_deg`` (deg).

        Raises
        ------
        RuntimeError
            No well-conditioned Cartesian target found in ``attempts`` draws.
        """
        q_current_deg = np.asarray(q_current_deg, dtype=float)
        kind = self.kinds[self.rng.integers(len(self.kinds))]
        velocity = float(self.rng.uniform(*self.velocity))
        stop_at = float(self.rng.uniform(0.1, 0.8)) if self.rng.random() < self.stop_probability else None
        for _ in range(attempts):
            q_deg = self._target(q_current_deg)
            q_rad = self.model.from_user(q_deg)
            if kind == MoveKind.JOINT or self._well_conditioned(q_rad):
                break
        else:
            raise RuntimeError(f"no well-conditioned target near {q_current_deg.round(3).tolist()} in {attempts} draws")
        return RandomMove(kind=kind, q_deg=q_deg, p=np.asarray(self.model.pose(q_rad)),
                          elbow_deg=float(np.degrees(self.model.elbow_angle(q_rad))), j0_deg=float(q_deg[0]),
                          velocity=velocity, stop_at=stop_at)
