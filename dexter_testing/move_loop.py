"""Random moves run through the driver's services one after the other, each checked at its end.

A move runs to its end (``wait: true``) and is then checked against the motion accuracy: every
joint within the controller's joint goal tolerance (``controller.constraints.*.goal_deg``) for a
joint move, the measured position within :data:`CARTESIAN_POSITION_MM` of the pose for a
Cartesian one (and J0 within its goal tolerance of ``j0`` for c7). A move with a ``stop_at`` is
sent with ``wait: false``, stopped once ``motion_status`` reports that progress, and the loop
waits until the arm is at rest before the next one. A Cartesian line the planner refuses as
infeasible, naming the cause (a joint limit, a singular crossing or a workspace exit at s = ...), is
counted apart: a target within reach of a random joint vector can still lie beyond a line that stays
inside the limits, above all for ``move_arm_c7``, which has no redundancy left. Anything else, any
other refusal included, is an unexpected failure, reported with the driver's message.
"""

import dataclasses
import enum
import re
import time
from dataclasses import dataclass

import numpy as np

from .client import stamp_ns, wait_until
from .random_moves import MoveKind

NAMESPACE = "/dexter"
#: Largest final position error of a Cartesian move, mm.
CARTESIAN_POSITION_MM = 0.05
#: Wall seconds for one move to answer (a budget on a loaded machine, not a correctness timing).
CALL_TIMEOUT_S = 300.0
#: How the driver's answer starts when planner and controller did not accept within its wall-clock
#: ``response_timeout`` (at most 2 s): a budget a loaded machine can miss, which tests must not judge.
WALL_BUDGET_REFUSAL = "no answer from the planner and controller within"
#: A planner refusal that names why the line is infeasible (the values of dexter_planner.path.PathFault
#: other than "IK lost the path", which is the solver's failure, not the line's).
INFEASIBLE_REFUSAL = re.compile(r"planner refused the motion: (joint limit reached|singular crossing|workspace exit)"
                                r" at s = ")


class Outcome(enum.Enum):
    """How one move of the loop ended."""

    DONE = "done"                        # ran to its end, within the accuracy
    STOPPED = "stopped"                  # stopped mid-way as planned, arm at rest
    ENDED_BEFORE_STOP = "ended first"    # reached its end before the planned stop
    INFEASIBLE = "refused as infeasible"  # a line the planner refused, naming a joint limit, singularity or exit
    FAILED = "failed"                    # refused otherwise, failed, off target, or no answer


@dataclass(frozen=True)
class MoveResult:
    """A move and how it ended; errors are NaN where they do not apply."""

    move: object
    outcome: Outcome
    message: str
    joint_error_deg: float = float("nan")
    position_error_mm: float = float("nan")
    orientation_error_deg: float = float("nan")
    elbow_error_deg: float = float("nan")
    wall_s: float = float("nan")
    start_deg: object = None

    @property
    def wall_budget(self):
        """True for a move refused because planner and controller missed the driver's wall-clock budget."""
        return self.outcome == Outcome.FAILED and self.message.startswith(WALL_BUDGET_REFUSAL)

    def report(self):
        """The move, where it started and how it ended (for a failure: enough to replay it)."""
        start = "" if self.start_deg is None else f"\n    from q {np.round(self.start_deg, 3).tolist()} deg"
        source = ("" if self.move.kind == MoveKind.JOINT
                  else f"\n    target = FK of q {np.round(self.move.q_deg, 3).tolist()} deg")
        return f"{self.move.describe()}{start}{source}\n    -> {self.outcome.value}: {self.message}"


def joint_goal_tolerance_deg(model):
    """Per-joint goal tolerance of joint moves, deg (``controller.constraints.<joint>.goal_deg``)."""
    constraints = model.config["controller"]["constraints"]
    return np.array([float(constraints[name]["goal_deg"]) for name in model.joint_names])


class MoveLoop:
    """Runs :class:`~dexter_testing.random_moves.RandomMove` s through a running suite.

    Parameters
    ----------
    client : dexter_testing.client.RosClient
        Its service clients should use ``dexter_common.topics.SERVICE_QOS``.
    model : dexter_model.RobotModel
    """

    def __init__(self, client, model):
        from sensor_msgs.msg import JointState

        from dexter_interfaces.msg import MotionStatus

        self.client = client
        self.model = model
        self.joint_tolerance_deg = joint_goal_tolerance_deg(model)
        self.stopped_velocity = np.radians([float(model.config["controller"]["constraints"][n]["stopped_velocity_deg_s"])
                                            for n in model.joint_names])
        self.statuses = client.collect(MotionStatus, f"{NAMESPACE}/motion_status", depth=100,
                                       transform=lambda m: (m.motion_id, m.state, m.progress, stamp_ns(m)))
        self.states = client.collect(JointState, f"{NAMESPACE}/joint_states", depth=10, reliable=False,
                                     transform=lambda m: (stamp_ns(m), np.abs(np.asarray(m.velocity))))

    def read_q(self):
        from dexter_interfaces.srv import ReadArmQ

        response = self.client.call(ReadArmQ, f"{NAMESPACE}/read_arm_q", timeout=30.0)
        if not response.success:
            raise RuntimeError(f"read_arm_q failed: {response.message}")
        return np.asarray(response.q)

    def read_c(self):
        from dexter_interfaces.srv import ReadArmC

        response = self.client.call(ReadArmC, f"{NAMESPACE}/read_arm_c", timeout=30.0)
        if not response.success:
            raise RuntimeError(f"read_arm_c failed: {response.message}")
        return np.asarray(response.p), float(response.elbow)

    def _request(self, move, wait):
        from dexter_interfaces.srv import MoveArmC, MoveArmC7, MoveArmQ

        if move.kind == MoveKind.JOINT:
            return MoveArmQ, MoveArmQ.Request(q=move.q_deg.tolist(), velocity=move.velocity, wait=wait)
        if move.kind == MoveKind.CARTESIAN:
            return MoveArmC, MoveArmC.Request(p=move.p.tolist(), elbow=move.elbow_deg, velocity=move.velocity,
                                              wait=wait)
        return MoveArmC7, MoveArmC7.Request(p=move.p.tolist(), elbow=move.elbow_deg, j0=move.j0_deg,
                                            velocity=move.velocity, wait=wait)

    def send(self, move, wait=True):
        """Call the move's service; returns the response."""
        srv_type, request = self._request(move, wait)
        return self.client.call(srv_type, f"{NAMESPACE}/move_arm_{move.kind.value}", request, timeout=CALL_TIMEOUT_S)

    def run(self, move):
        """Run one move and check it; returns its :class:`MoveResult` (never raises on a failed move)."""
        first_status, first_state = len(self.statuses), len(self.states)
        started = time.monotonic()
        try:
            result = self._stopped(move) if move.stop_at is not None else self._to_the_end(move)
        except (TimeoutError, RuntimeError) as error:
            result = MoveResult(move, Outcome.FAILED, f"{type(error).__name__}: {error}")
        finally:  # only this move's messages matter: keep the lists short over thousands of moves
            del self.statuses[:first_status]
            del self.states[:max(0, first_state - 10)]
        return dataclasses.replace(result, wall_s=time.monotonic() - started)

    def _to_the_end(self, move):
        response = self.send(move, wait=True)
        if not response.success:
            return MoveResult(move, _refusal(move, response.message), response.message)
        q = self.read_q()
        if move.kind == MoveKind.JOINT:
            error = np.abs(q - move.q_deg)
            ok = bool(np.all(error <= self.joint_tolerance_deg))
            text = response.message if ok else (f"final joint error {np.round(error, 4).tolist()} deg beyond the goal "
                                                f"tolerance {self.joint_tolerance_deg.tolist()} deg")
            return MoveResult(move, Outcome.DONE if ok else Outcome.FAILED, text, joint_error_deg=float(error.max()))
        from dexter_model.pose import pose_to_transform, rotation_error

        p, elbow = self.read_c()
        T_goal, T = pose_to_transform(move.p), pose_to_transform(p)
        position_mm = 1000.0 * float(np.linalg.norm(T_goal[:3, 3] - T[:3, 3]))
        orientation_deg = float(np.degrees(np.linalg.norm(rotation_error(T_goal[:3, :3], T[:3, :3]))))
        elbow_deg = abs(elbow - move.elbow_deg)
        problems = []
        if position_mm > CARTESIAN_POSITION_MM:
            problems.append(f"final position error {position_mm:.4f} mm > {CARTESIAN_POSITION_MM} mm")
        j0_error = abs(q[0] - move.j0_deg) if move.kind == MoveKind.CARTESIAN_J0 else 0.0
        if j0_error > self.joint_tolerance_deg[0]:
            problems.append(f"J0 {q[0]:.4f} deg, {j0_error:.4f} deg from j0 (tolerance {self.joint_tolerance_deg[0]} deg)")
        return MoveResult(move, Outcome.FAILED if problems else Outcome.DONE, "; ".join(problems) or response.message,
                          joint_error_deg=j0_error if move.kind == MoveKind.CARTESIAN_J0 else float("nan"),
                          position_error_mm=position_mm, orientation_error_deg=orientation_deg,
                          elbow_error_deg=elbow_deg)

    def _stopped(self, move):
        from dexter_interfaces.msg import MotionStatus
        from std_srvs.srv import Trigger

        response = self.send(move, wait=False)
        if not response.success:
            return MoveResult(move, _refusal(move, response.message), response.message)
        found = re.match(r"motion (\d+) accepted", response.message)
        if found is None:
            return MoveResult(move, Outcome.FAILED, f"unexpected answer to a wait: false move: {response.message}")
        motion_id = int(found.group(1))

        def reached():
            return any(s[0] == motion_id and (s[1] >= MotionStatus.SUCCEEDED
                                              or (s[1] == MotionStatus.EXECUTING and s[2] >= move.stop_at))
                       for s in list(self.statuses))

        wait_until(reached, CALL_TIMEOUT_S, what=f"motion {motion_id} to reach progress {move.stop_at:.2f}")
        stop = self.client.call(Trigger, f"{NAMESPACE}/stop", timeout=30.0)
        if stop.message.startswith(f"motion {motion_id} stopped"):
            outcome = Outcome.STOPPED
        else:
            ended = [s[1] for s in list(self.statuses) if s[0] == motion_id and s[1] >= MotionStatus.SUCCEEDED]
            if ended != [MotionStatus.SUCCEEDED] * len(ended) or not ended:
                return MoveResult(move, Outcome.FAILED, f"stop answered '{stop.message}'; motion {motion_id} "
                                                        f"ended with states {ended}")
            outcome = Outcome.ENDED_BEFORE_STOP
        self.wait_at_rest()
        return MoveResult(move, outcome, stop.message)

    def wait_at_rest(self, timeout=CALL_TIMEOUT_S, settle_s=0.1):
        """Until every joint has been below its stopped velocity for ``settle_s`` s of sim time."""
        start = self.states[-1][0] if self.states else 0

        def at_rest():
            recent = list(self.states[-50:])
            if not recent or recent[-1][0] < start + 1e9 * settle_s:
                return False
            window = [v for t, v in recent if t >= recent[-1][0] - 1e9 * settle_s]
            return all(np.all(v <= self.stopped_velocity) for v in window)

        wait_until(at_rest, timeout, what="the arm to come to rest after stop")


def _refusal(move, message):
    """The outcome of a refused move: INFEASIBLE for a Cartesian line refused with a named cause."""
    if move.kind != MoveKind.JOINT and INFEASIBLE_REFUSAL.search(message):
        return Outcome.INFEASIBLE
    return Outcome.FAILED


def summarize(results):
    """Counts by outcome, the failures (and those of them refused for the wall-clock budget), the largest final errors."""
    def largest(field):
        values = [getattr(r, field) for r in results if np.isfinite(getattr(r, field))]
        return max(values) if values else float("nan")

    counts = {outcome: sum(r.outcome == outcome for r in results) for outcome in Outcome}
    failures = [r for r in results if r.outcome == Outcome.FAILED]
    return {"moves": len(results), "counts": counts, "failures": failures,
            "infeasible": [r for r in results if r.outcome == Outcome.INFEASIBLE],
            "beyond_wall_budget": [r for r in failures if r.wall_budget],
            "joint_error_deg": largest("joint_error_deg"), "position_error_mm": largest("position_error_mm"),
            "orientation_error_deg": largest("orientation_error_deg"), "elbow_error_deg": largest("elbow_error_deg")}


def run_moves(loop, generator, count, on_result=None, stop_when=None):
    """Run ``count`` moves (or until ``stop_when()``) from the measured joint vector; returns the results."""
    results = []
    q = loop.read_q()
    started = time.monotonic()
    while len(results) < count and not (stop_when is not None and stop_when()):
        result = dataclasses.replace(loop.run(generator.next(q)), start_deg=q)
        results.append(result)
        if on_result is not None:
            on_result(len(results), result, time.monotonic() - started)
        q = loop.read_q()
    return results


class MovesInBackground:
    """Runs random moves in a thread until the ``with`` block ends (the move under way is finished first).

    ``results`` fills as moves end; ``error`` holds what stopped the thread early (e.g. a read that
    failed between two moves), or None.

    Parameters
    ----------
    loop : MoveLoop
    generator : dexter_testing.random_moves.RandomMoves
    """

    def __init__(self, loop, generator):
        import threading

        self.loop, self.generator = loop, generator
        self.results = []
        self.error = None
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run, name="dexter-moves", daemon=True)

    def _run(self):
        try:
            run_moves(self.loop, self.generator, 10 ** 9, on_result=lambda n, r, e: self.results.append(r),
                      stop_when=self._done.is_set)
        except Exception as error:  # reported by the owner, who decides whether it is a failure
            self.error = error

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._done.set()
        self._thread.join(CALL_TIMEOUT_S)
        return False
