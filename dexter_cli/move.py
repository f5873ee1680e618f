"""``dexter move-q``, ``move-c``, ``move-c7``: move the arm through the MoveArm action, with progress.

A live progress line (percent, simulated time left, tracking error) is drawn
from the action's feedback while stdout is a terminal; never when it is
piped. Ctrl-C during a move cancels the goal, which stops the arm (controlled
stop, then hold); if the cancel is not answered the ``stop`` service is called.

Exit codes: 0 goal reached; 1 not done (unreachable, aborted, busy, stopped);
2 bad input (the message names the field and the limit); 3 the suite, or its
planner or controller, is not running; 130 interrupted (arm stopped).
"""

import json
import sys
import uuid

from .common import (EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_NO_SUITE, EXIT_OK, finite_float, finite_or_none,
                     format_numbers, json_option, numbers_json, open_session, parse_numbers, velocity_ratio)
from .progress import ProgressLine, progress_line
from .session import START_HINT, CallFailed, SuiteNotRunning, wait_future

#: Wall seconds to wait for the answer to a cancel before calling the stop service instead.
CANCEL_TIMEOUT_S = 3.0
#: Wall seconds to wait for the result once the arm was told to stop.
RESULT_AFTER_STOP_S = 15.0


def add_parsers(sub, ros):
    """Register ``move-q``, ``move-c`` and ``move-c7``."""
    parents = [ros, json_option()]
    epilog = ("exit codes: 0 goal reached; 1 not done (reason printed); 2 bad input; 3 suite not running; "
              "130 interrupted (the arm was stopped)")
    q = sub.add_parser("move-q", parents=parents, epilog=epilog, help="joint move to J0..J7 (deg), move_arm_q",
                       description="Move every joint to the given angles (degrees) with the synchronised time law "
                       "of move_arm_q, through the /dexter/move_arm action.")
    q.add_argument("q", nargs="*", metavar="J", help="goal joint angle, degrees (8 values, J0..J7)")
    c = sub.add_parser("move-c", parents=parents, epilog=epilog,
                       help="straight line to a pose (mm, deg) + elbow (deg), IK on 8 joints, move_arm_c",
                       description="Move the end effector on a straight line to [x y z] mm, Z-Y-Z "
                       "[phi theta psi] deg with the given elbow angle (move_arm_c: IK on all 8 joints).")
    c.add_argument("p", nargs="*", metavar="P", help="goal pose x y z (mm) phi theta psi (deg)")
    c.add_argument("--elbow", type=finite_float, required=True, metavar="E", help="goal elbow angle, deg")
    c7 = sub.add_parser("move-c7", parents=parents, epilog=epilog,
                        help="straight line to a pose with J0 driven to --j0, move_arm_c7",
                        description="Move the end effector on a straight line to the pose while J0 goes to "
                        "--j0 with the path's time law (move_arm_c7: IK on J1..J7).")
    c7.add_argument("p", nargs="*", metavar="P", help="goal pose x y z (mm) phi theta psi (deg)")
    c7.add_argument("--elbow", type=finite_float, required=True, metavar="E", help="goal elbow angle, deg")
    c7.add_argument("--j0", type=finite_float, required=True, metavar="J", help="final J0 angle, deg")
    for parser, mode in ((q, "q"), (c, "c"), (c7, "c7")):
        parser.add_argument("--velocity", type=velocity_ratio, default=0.5, metavar="V",
                            help="ratio of the maximum velocity in (0, 1] (default 0.5)")
        parser.set_defaults(run=run, subparser=parser, mode=mode)


def build_goal(args):
    """The MoveArm goal of parsed arguments (numbers checked: a usage error exits with code 2)."""
    from dexter_interfaces.action import MoveArm

    Goal = MoveArm.Goal
    if args.mode == "q":
        target = parse_numbers(args.subparser, args.q, 8, "move-q")
        return Goal(mode=Goal.MODE_Q, target=target, velocity=args.velocity)
    target = parse_numbers(args.subparser, args.p, 6, f"move-{args.mode} pose [x y z phi theta psi]")
    if args.mode == "c":
        return Goal(mode=Goal.MODE_C, target=target, elbow=args.elbow, velocity=args.velocity)
    return Goal(mode=Goal.MODE_C7, target=target, elbow=args.elbow, j0=args.j0, velocity=args.velocity)


def error_names():
    """MoveArm result error code -> name (``SUCCESS``, ``ERROR_BUSY``, ...)."""
    from dexter_interfaces.action import MoveArm

    return {getattr(MoveArm.Result, n): n for n in dir(MoveArm.Result)
            if (n == "SUCCESS" or n.startswith("ERROR_")) and isinstance(getattr(MoveArm.Result, n), int)}


def exit_code(result):
    """Exit code of a MoveArm result."""
    from dexter_interfaces.action import MoveArm

    codes = {MoveArm.Result.SUCCESS: EXIT_OK, MoveArm.Result.ERROR_INVALID_GOAL: EXIT_BAD_INPUT,
             MoveArm.Result.ERROR_NODE_MISSING: EXIT_NO_SUITE}
    return codes.get(result.error_code, EXIT_FAILED)


def result_json(result, interrupted=False):
    """A MoveArm result as a JSON-ready dict (degrees, mm)."""
    return {
        "success": bool(result.success),
        "error_code": int(result.error_code),
        "error": error_names().get(result.error_code, str(result.error_code)),
        "message": result.message,
        "q": numbers_json(result.q),
        "joint_error": numbers_json(result.joint_error),
        "position_error_mm": finite_or_none(result.position_error),
        "orientation_error_deg": finite_or_none(result.orientation_error),
        "elbow_error_deg": finite_or_none(result.elbow_error),
        "max_tracking_error_deg": finite_or_none(result.max_tracking_error),
        "interrupted": interrupted,
    }


class Mover:
    """Sends MoveArm goals of one session and waits for them, drawing progress on ``stream``."""

    def __init__(self, session, stream=None):
        from rclpy.action import ActionClient

        from dexter_common.topics import MOVE_ARM
        from dexter_interfaces.action import MoveArm

        self.session = session
        self.name = session.name(MOVE_ARM)
        self.action = ActionClient(session.node, MoveArm, self.name)
        self.stream = stream if stream is not None else sys.stdout

    def wait_ready(self):
        """Wait for the action server; then check that it answers (a cancel of a goal that does not exist)."""
        from action_msgs.srv import CancelGoal

        self.session.discover(lambda timeout: self.action.wait_for_server(timeout_sec=timeout), f"action {self.name}")
        probe = CancelGoal.Request()
        probe.goal_info.goal_id.uuid = list(uuid.uuid4().bytes)
        self.session.call(CancelGoal, f"{self.name}/_action/cancel_goal", probe, timeout=10.0, repeatable=True)

    def run(self, goal, label):
        """Send ``goal``, draw progress, return ``(result, interrupted)``; Ctrl-C stops the arm."""
        progress = ProgressLine(self.stream)

        def on_feedback(message):
            f = message.feedback
            progress.show(progress_line(label, f.progress, f.time_remaining, f.tracking_error, f.max_tracking_error))

        sent = self.session.in_spin_thread(lambda: self.action.send_goal_async(goal, feedback_callback=on_feedback))
        if not wait_future(sent, 30.0):
            raise SuiteNotRunning(f"{self.name} did not answer the goal within 30 s; {START_HINT}")
        handle = sent.result()
        if not handle.accepted:
            raise CallFailed(f"{self.name} rejected the goal")
        result_future = self.session.in_spin_thread(handle.get_result_async)
        interrupted = False
        try:
            while not wait_future(result_future, 0.5):
                pass
        except KeyboardInterrupt:
            interrupted = True
            progress.clear()
            print("dexter: interrupted; stopping the arm", file=sys.stderr)
            self._stop(handle)
            wait_future(result_future, RESULT_AFTER_STOP_S)
        progress.clear()
        if not result_future.done():
            raise CallFailed(f"no result from {self.name} {RESULT_AFTER_STOP_S:g} s after the stop")
        return result_future.result().result, interrupted

    def _stop(self, handle):
        """Cancel the goal (controlled stop); call the stop service if the cancel is not answered."""
        from std_srvs.srv import Trigger

        from dexter_common.topics import STOP

        cancel = self.session.in_spin_thread(handle.cancel_goal_async)
        if wait_future(cancel, CANCEL_TIMEOUT_S):
            return
        self.session.call(Trigger, STOP, timeout=10.0, repeatable=True)


def print_result(result, as_json, interrupted=False):
    """The result on stdout: JSON, or the message and the measured joints."""
    if as_json:
        print(json.dumps(result_json(result, interrupted)))
        return
    stream = sys.stdout if result.success else sys.stderr
    print(result.message if result.success else f"dexter: {result.message}", file=stream)
    print(format_numbers(result.q, 4))


def run(args, parser, session=None):
    """Run a move command; returns the exit code."""
    goal = build_goal(args)
    with open_session(args, session) as s:
        mover = Mover(s)
        mover.wait_ready()
        result, interrupted = mover.run(goal, f"move-{args.mode}")
    print_result(result, args.json, interrupted)
    if interrupted:
        return EXIT_INTERRUPTED
    if exit_code(result) == EXIT_NO_SUITE and not args.json:
        print(f"dexter: {START_HINT}", file=sys.stderr)
    return exit_code(result)
