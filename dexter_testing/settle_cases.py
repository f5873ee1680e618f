"""Joint moves of the cable arm that once failed to settle at their goal, kept as data.

Each was found by a benchmark run over ROS and reproduced in the closed loop without ROS
(``dexter_testing.closed_loop``), where it is deterministic. ``test/test_cable_friction_compensation.py``
keeps each one as a regression test and ``bench/bench_settle.py`` runs it from many approaches::

    from dexter_testing.settle_cases import SOAK_WRIST_STALL
    SOAK_WRIST_STALL.approach(setup)              # from the approach that stalled (or: pre, velocity)
    trace = SOAK_WRIST_STALL.to_goal(setup)       # the move that stalled

No ROS import anywhere in this module.
"""

from dataclasses import dataclass

from dexter_testing.closed_loop import plan_joint, run_move


@dataclass(frozen=True)
class StallingMove:
    """A joint move ``start -> goal`` and an approach to its start after which it once stalled.

    Attributes
    ----------
    what : str
        Where it was found and how it failed.
    pre_deg : tuple of float
        Where the arm is put before the approach, user degrees.
    approach_velocity : float
        Velocity ratio of the approach ``pre -> start`` (0, 1].
    start_deg, goal_deg : tuple of float
        The failing move's start and goal, user degrees.
    velocity : float
        The failing move's velocity ratio (0, 1].
    """

    what: str
    pre_deg: tuple
    approach_velocity: float
    start_deg: tuple
    goal_deg: tuple
    velocity: float

    def start(self, model):
        """The start, rad (model joint space)."""
        return model.from_user(list(self.start_deg))

    def goal(self, model):
        """The goal, rad (model joint space)."""
        return model.from_user(list(self.goal_deg))

    def approach(self, setup, pre=None, velocity=None, settle_s=0.05):
        """Put the arm at ``pre`` (rad; default: this case's) and move it to the start at ``velocity``
        (default: this case's).

        Returns
        -------
        Trace
            The approach's trace (``closed_loop.run_move``).

        Raises
        ------
        RuntimeError
            If the planner refuses the approach.
        """
        model = setup.model
        setup.core.reset(model.from_user(list(self.pre_deg)) if pre is None else pre)
        return _run(setup, self.start(model), self.approach_velocity if velocity is None else velocity, settle_s)

    def to_goal(self, setup, settle_s=0.05):
        """The failing move itself, from wherever the arm is (after ``approach``); returns its trace."""
        return _run(setup, self.goal(setup.model), self.velocity, settle_s)


def _run(setup, goal, velocity, settle_s):
    move = plan_joint(setup, goal, velocity)
    if not move.success:
        raise RuntimeError(f"the planner refused a settle-case move: {move.reason}")
    return run_move(setup, move, settle_s=settle_s)


#: ``bench_soak`` move 819 of 2,020 (``move_arm_q``): J7's motor overshot while settling and stuck
#: 7.5 counts past its reference; without the integral boost at standstill it stayed 0.002023 deg off
#: (tolerance 0.002 deg) for the whole 2 s goal time and the move ended ABORTED. The approach is the
#: one of 40 random ones after which the closed loop stalls the same way.
SOAK_WRIST_STALL = StallingMove(
    what="bench_soak move 819: J7 stuck past its reference, ABORTED without the standstill boost",
    pre_deg=(-21.193, 1.064, 42.577, 47.83, 85.45, -28.455, 64.505, 34.803),
    approach_velocity=0.337,
    start_deg=(-23.823, -9.55, 64.807, 41.326, 106.869, -16.694, 72.588, 27.628),
    goal_deg=(-6.449, -33.702, 66.556, 58.387, 105.863, 13.091, 81.146, 41.891),
    velocity=0.913,
)
