"""States and outcome codes of a motion, shared by the driver, planner and controller (no ROS).

:class:`MotionState` equals the state constants of
``dexter_interfaces/msg/MotionStatus`` and :class:`ErrorCode` its error-code
constants (a test holds them equal). The error codes of
``control_msgs/action/FollowJointTrajectory`` are kept where they fit (0 to
-5); the others name what only this suite can report.
"""

from enum import IntEnum


class MotionState(IntEnum):
    """Life of one motion, from the request to its end."""

    #: The driver sent the request; neither planner nor controller has answered (never on the wire).
    PENDING = -1
    ACCEPTED = 0
    EXECUTING = 1
    SUCCEEDED = 2
    ABORTED = 3
    PREEMPTED = 4
    STOPPED = 5
    REJECTED = 6

    @property
    def terminal(self):
        """True for the states that end a motion."""
        return self in TERMINAL_STATES

    @property
    def label(self):
        """Lower-case name for messages."""
        return self.name.lower()


TERMINAL_STATES = frozenset({MotionState.SUCCEEDED, MotionState.ABORTED, MotionState.PREEMPTED,
                             MotionState.STOPPED, MotionState.REJECTED})


class ErrorCode(IntEnum):
    """Why a motion ended (``SUCCESSFUL`` when it reached its goal)."""

    SUCCESSFUL = 0
    #: The request or trajectory is malformed or outside the limits.
    INVALID_GOAL = -1
    #: Joint names missing, repeated or unknown.
    INVALID_JOINTS = -2
    #: The goal's start time has already passed.
    OLD_HEADER_TIMESTAMP = -3
    #: A joint's tracking error exceeded its path tolerance.
    PATH_TOLERANCE_VIOLATED = -4
    #: The goal tolerance was not met within the goal time tolerance.
    GOAL_TOLERANCE_VIOLATED = -5
    #: The planner found no feasible path (unreachable pose, limit, singular crossing).
    PLANNING_FAILED = -10
    #: Replaced by a newer motion.
    PREEMPTED_BY_NEWER = -11
    #: Ended by a stop request (stop service, cancel).
    STOPPED_BY_REQUEST = -12
    #: The controller's command stream stopped during the motion (watchdog).
    COMMANDS_LOST = -13
    #: Planner or controller did not answer the request in time.
    NO_RESPONSE = -14
    #: Another motion is running (one motion at a time).
    BUSY = -15
    #: The planner or controller is not running.
    NODE_MISSING = -16
