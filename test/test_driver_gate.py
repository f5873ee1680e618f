"""The driver's command gate: a joint_command reaches the servo core only if it could be the controller's."""

import numpy as np
import pytest
from builtin_interfaces.msg import Time

from dexter_common.drops import DropCounter, DropReason
from dexter_driver.servo.command_gate import CommandGate
from dexter_driver.hardware.core import DriverCore
from dexter_driver.hardware.lifecycle import RefusalKind
from dexter_driver.motions.motion import MotionBook
from dexter_interfaces.msg import JointCommand, MotionRequest, MotionStatus
from dexter_model import RobotModel

MODEL = RobotModel.from_yaml("dexter")
N = MODEL.n


@pytest.fixture
def gate():
    core = DriverCore(MODEL)
    book = MotionBook(core.lifecycle)
    record = book.open(MotionRequest.TYPE_JOINT, True, 1e9)
    record.request = MotionRequest(motion_id=record.motion_id)
    drops = DropCounter()
    g = CommandGate(core, book, 0, drops, allow_direct_commands=False, max_jump=np.radians(5.0))
    g.latest_state_ns = 8_000_000
    yield g, core, book, record.motion_id, drops
    core.close()


def command(motion_id, stamp_ns, position, mode=JointCommand.MODE_TRACK):
    position = np.atleast_2d(position)
    return JointCommand(stamp=Time(sec=0, nanosec=stamp_ns), motion_id=motion_id, mode=mode,
                        sample_times=[0.004 * k for k in range(position.shape[0])],
                        position=position.ravel().tolist(), velocity=[0.0] * position.size,
                        effort=[0.0] * position.size)


def test_a_command_of_the_running_motion_is_applied_once(gate):
    g, core, _, motion, drops = gate
    q = core.measurement().position
    assert g.apply(command(motion, 4_000_000, q))
    assert not g.apply(command(motion, 4_000_000, q))  # the same stamp again: a replay
    assert drops.count(reason=DropReason.STALE_STAMP) == 1


@pytest.mark.parametrize("case, reason", [
    ("other motion", DropReason.NOT_THE_RUNNING_MOTION),
    ("future", DropReason.FUTURE_STAMP),
    ("jump", DropReason.JUMP),
    ("nan", DropReason.MALFORMED),
    ("short", DropReason.MALFORMED),
    ("outside limits", DropReason.MALFORMED),
])
def test_a_command_that_cannot_be_the_controllers_is_dropped_and_counted(gate, case, reason):
    g, core, _, motion, drops = gate
    q = core.measurement().position.copy()
    msg = {
        "other motion": command(motion + 7, 4_000_000, q),
        "future": command(motion, 12_000_000, q),
        "jump": command(motion, 4_000_000, q + np.radians(6.0)),
        "nan": command(motion, 4_000_000, np.full(N, np.nan)),
        "short": JointCommand(stamp=Time(sec=0, nanosec=4_000_000), motion_id=motion, sample_times=[0.0],
                              position=[0.0] * 7, velocity=[0.0] * 7, effort=[0.0] * 7),
        "outside limits": command(motion, 4_000_000, np.where(np.arange(N) == 1, MODEL.limits.upper[1] + 0.01, q)),
    }[case]
    if case == "outside limits":
        g.max_jump = np.radians(180.0)  # far from the measured J1: only the limit check refuses it
    assert not g.apply(msg)
    assert drops.count(topic="joint_command", reason=reason) == 1
    assert not core.tracking and g.last_stamp_ns == -1  # nothing reached the core


def test_direct_commands_are_opt_in(gate):
    g, core, book, _, drops = gate
    book.stop("test")
    q = core.measurement().position
    assert not g.apply(command(0, 4_000_000, q))
    assert drops.count(reason=DropReason.DIRECT_COMMANDS_OFF) == 1
    g.allow_direct_commands = True
    assert g.apply(command(0, 4_000_000, q))


def test_the_final_hold_of_the_motion_just_ended_is_applied_once(gate):
    g, core, book, motion, drops = gate
    q = core.measurement().position
    assert g.apply(command(motion, 4_000_000, q))
    book.update(MotionStatus(motion_id=motion, state=MotionStatus.SUCCEEDED, stamp=Time(sec=0, nanosec=4_000_000)))
    hold = command(motion, 8_000_000, q, mode=JointCommand.MODE_HOLD)
    assert g.apply(hold) and core.lifecycle.take_applied_final_hold() == motion
    g.latest_state_ns = 12_000_000
    assert not g.apply(command(motion, 12_000_000, q, mode=JointCommand.MODE_HOLD))
    assert drops.count(reason=DropReason.OLD_MOTION) == 1


def test_a_command_checked_just_before_a_stop_cannot_take_the_arm_over_again(gate):
    # The servo loop checks a command against the book, then the stop service ends the motion and stops
    # the core, then the loop hands the command to the core: the core refuses it, the stop ramp stays.
    g, core, book, motion, drops = gate
    q = core.measurement().position
    assert g.apply(command(motion, 4_000_000, q))
    core.stop(ends=motion)
    reason = core.command(0.008, [0.0, 0.004], np.tile(q, 2), np.zeros(2 * N), np.zeros(2 * N), motion)
    assert reason.kind is RefusalKind.ENDED and "after the motion was ended" in reason.text
    assert "after the motion was ended" in core.hold(q, motion_id=motion).text
    core.step()
    assert core.tracking and core.measurement().position.tolist() == q.tolist()  # the stop ramp runs
    book.stop("test")
    next_motion = book.open(MotionRequest.TYPE_JOINT, True, 1e9).motion_id
    assert g.apply(command(next_motion, 8_000_000, q)), "a new motion's commands are applied"


def test_a_command_the_core_refuses_for_its_ended_motion_counts_as_the_old_motions(gate):
    g, core, book, motion, drops = gate
    core.stop(ends=motion)  # the stop is through the core; the book has not closed the motion yet
    assert not g.apply(command(motion, 4_000_000, core.measurement().position))
    assert drops.count(reason=DropReason.OLD_MOTION) == 1 and g.last_stamp_ns == -1
    assert drops.count(reason=DropReason.NOT_THE_RUNNING_MOTION) == 0


def test_after_a_stop_the_stopped_motions_commands_are_old_and_any_others_not_the_running_ones(gate):
    # The controller's command in flight when the stop service ends the motion is its own, not foreign.
    g, core, book, motion, drops = gate
    q = core.measurement().position
    assert g.apply(command(motion, 4_000_000, q))
    book.stop("test")
    assert not g.apply(command(motion, 8_000_000, q))
    assert drops.count(reason=DropReason.OLD_MOTION) == 1
    assert not g.apply(command(motion + 3, 8_000_000, q)) and not g.apply(command(motion + 7, 8_000_000, q))
    assert drops.count(reason=DropReason.NOT_THE_RUNNING_MOTION) == 2 and g.last_stamp_ns == 4_000_000


def test_the_final_hold_is_applied_after_the_next_motions_request_until_that_motion_is_accepted(gate):
    # A client waiting for the motion's end asks for the next one at its final status; the hold,
    # sent before that status on another topic, may come after the next request.
    g, core, book, motion, drops = gate
    q = core.measurement().position
    assert g.apply(command(motion, 4_000_000, q))
    book.update(MotionStatus(motion_id=motion, state=MotionStatus.SUCCEEDED, stamp=Time(sec=0, nanosec=4_000_000)))
    following = book.open(MotionRequest.TYPE_JOINT, True, 1e9).motion_id
    assert g.apply(command(motion, 8_000_000, q, mode=JointCommand.MODE_HOLD))
    assert core.lifecycle.take_applied_final_hold() == motion and not core.lifecycle.final_hold_owed()
    g.latest_state_ns = 16_000_000
    assert g.apply(command(following, 12_000_000, q)) and not book.has_pending()
    late = command(motion - 1, 16_000_000, q, mode=JointCommand.MODE_HOLD)
    assert not g.apply(late), "only the motion that ended last has a final hold"


def test_a_hold_of_a_motion_whose_watchdog_tripped_is_stale(gate):
    # A controller frozen (SIGSTOP) past the watchdog and resumed may end its motion with a hold at
    # where it last saw the arm: the arm has braked to a stop since, and must stay there.
    g, core, book, motion, drops = gate
    q = core.measurement().position
    assert g.apply(command(motion, 4_000_000, q))
    for _ in range(100):  # the command's 36 ms horizon and the 20 ms timeout pass: the watchdog trips
        core.step()
    assert core.lifecycle.commands_lost(motion)
    book.update(MotionStatus(motion_id=motion, state=MotionStatus.ABORTED, stamp=Time(sec=0, nanosec=4_000_000)))
    refusal = core.hold(q, motion_id=motion)
    assert refusal.kind is RefusalKind.TRIPPED and "after its watchdog tripped (stale)" in refusal.text
    assert not g.apply(command(motion, 8_000_000, q, mode=JointCommand.MODE_HOLD))
    assert drops.count(reason=DropReason.OLD_MOTION) == 1


def test_the_gate_and_the_core_must_share_the_motion_lifecycle():
    core = DriverCore(MODEL)
    try:
        with pytest.raises(ValueError, match="share one motion lifecycle"):
            CommandGate(core, MotionBook(), 0, DropCounter())
    finally:
        core.close()


class ClosingBook(MotionBook):
    """A book whose motion the executor thread closes (its final SUCCEEDED status) just after the gate's
    first look at it: the race between the servo loop taking a final hold and the status being handled."""

    def __init__(self, lifecycle, status):
        super().__init__(lifecycle)
        self.status = status

    def _close_now(self):
        if self.status is not None:
            status, self.status = self.status, None
            self.update(status)

    def active_id(self):
        motion_id = super().active_id()
        self._close_now()
        return motion_id

    def follows(self, motion_id):
        followed = super().follows(motion_id)
        self._close_now()
        return followed


def test_a_final_hold_racing_its_motions_end_is_applied():
    core = DriverCore(MODEL)
    try:
        book = ClosingBook(core.lifecycle, None)
        record = book.open(MotionRequest.TYPE_JOINT, True, 1e9)
        record.request = MotionRequest(motion_id=record.motion_id)
        book.update(MotionStatus(motion_id=record.motion_id, state=MotionStatus.ACCEPTED))
        book.status = MotionStatus(motion_id=record.motion_id, state=MotionStatus.SUCCEEDED)
        drops = DropCounter()
        g = CommandGate(core, book, 0, drops, allow_direct_commands=False, max_jump=np.radians(5.0))
        g.latest_state_ns = 8_000_000
        q = core.measurement().position
        hold = command(record.motion_id, 4_000_000, q, mode=JointCommand.MODE_HOLD)
        hold.sample_times, hold.velocity, hold.effort = [], [], []
        hold.position = q.tolist()
        assert g.apply(hold), drops.last
        assert book.active_id() == 0 and drops.count() == 0
    finally:
        core.close()
