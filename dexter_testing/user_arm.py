"""The arm a user's integration test gets from the ``dexter_arm`` fixture (:mod:`dexter_testing.user_plugin`),
and the session behind it: one fast-mode suite on a private loopback domain, a client of its own, the
joint_states invariants.

Imported when a test first asks for the fixture, never when the plugin loads: it pulls in rclpy.
"""

import os
from dataclasses import dataclass

import numpy as np

from .environment import DISCOVERY_RANGE, DOMAIN, TEST_DOMAINS, UNSAFE_VARIABLES, isolate
from .suite import NAMESPACE, Suite, move_arm_c, move_arm_q, read_c, read_q

#: The robot whose limits every joint_states message is checked against.
ROBOT_CONFIG = "dexter"
#: Wall seconds for a call that does not move the arm (reads, stop, reset, state).
CALL_TIMEOUT_S = 30.0


class ArmError(RuntimeError):
    """The simulation refused what the fixture needs (a reset, a state change): the arm is not fresh."""


@dataclass(frozen=True)
class Answer:
    """What a move or ``stop`` answered.

    Attributes
    ----------
    success : bool
        Done (a move: accepted and, with ``wait``, ended at its target).
    message : str
        The driver's text (the reason when not done).
    q : numpy.ndarray or None
        Measured joint angles at the answer, deg (moves only).
    """

    success: bool
    message: str
    q: np.ndarray = None


@dataclass(frozen=True)
class SimResult:
    """What a simulation_interfaces call answered.

    Attributes
    ----------
    ok : bool
        RESULT_OK, or already in the target state.
    result : str
        The result's name (``RESULT_OK``, ``RESULT_INCORRECT_STATE``, ...).
    message : str
        The simulator's ``error_message``.
    """

    ok: bool
    result: str
    message: str


class DexterArm:
    """The arm of the session's suite, in Dexter units (deg, mm), for a user's test.

    Parameters
    ----------
    client : dexter_testing.client.RosClient
        The session's client node.
    """

    namespace = NAMESPACE

    def __init__(self, client):
        from sensor_msgs.msg import JointState

        from dexter_common.topics import JOINT_STATES, STREAM_DEPTH

        self._client = client
        self._latest = None
        client.node.create_subscription(JointState, f"{NAMESPACE}/{JOINT_STATES}", self._on_state, STREAM_DEPTH)

    def _on_state(self, msg):
        self._latest = msg

    def read_q(self):
        """Measured joint angles J0..J7, deg (``read_arm_q``)."""
        return read_q(self._client)

    def read_c(self):
        """``(p, elbow)``: measured pose [x y z] mm, Z-Y-Z [phi theta psi] deg, and elbow angle, deg."""
        return read_c(self._client)

    def move_q(self, q, velocity=0.5, wait=True):
        """Joint move to ``q`` (deg) at ``velocity`` (ratio of the maximum, (0, 1]); returns an :class:`Answer`."""
        return _answer(move_arm_q(self._client, q, velocity, wait))

    def move_c(self, p, elbow, velocity=0.5, wait=True):
        """Straight line to the pose ``p`` (mm, Z-Y-Z deg) with the elbow angle ``elbow`` (deg), IK on 8 joints;
        returns an :class:`Answer`."""
        return _answer(move_arm_c(self._client, p, elbow, velocity, wait))

    def stop(self):
        """Controlled stop of any motion, then hold; returns an :class:`Answer`."""
        from std_srvs.srv import Trigger

        from dexter_common.topics import STOP

        response = self._client.call(Trigger, f"{NAMESPACE}/{STOP}", timeout=CALL_TIMEOUT_S)
        return Answer(bool(response.success), response.message)

    def reset(self, state=True, time=True):
        """Reset the simulation (both by default: as a fresh start) and play it; raises :class:`ArmError`."""
        from simulation_interfaces.msg import SimulationState
        from simulation_interfaces.srv import ResetSimulation

        from dexter_common.topics import RESET_SIMULATION

        Request = ResetSimulation.Request
        scope = (Request.SCOPE_STATE if state else 0) | (Request.SCOPE_TIME if time else 0)
        if scope == Request.SCOPE_STATE | Request.SCOPE_TIME:
            scope = Request.SCOPE_ALL
        answer = self._sim_call(ResetSimulation, RESET_SIMULATION, Request(scope=scope))
        if not answer.ok:
            raise ArmError(f"reset_simulation refused ({answer.result}): {answer.message}")
        self._set_state(SimulationState.STATE_PLAYING)

    def pause(self):
        """Stop stepping (simulated time stands still); returns a :class:`SimResult`."""
        from simulation_interfaces.msg import SimulationState

        return self._set_state(SimulationState.STATE_PAUSED, check=False)

    def play(self):
        """Step on after :meth:`pause`; returns a :class:`SimResult`."""
        from simulation_interfaces.msg import SimulationState

        return self._set_state(SimulationState.STATE_PLAYING, check=False)

    def step(self, steps):
        """While paused, advance ``steps`` servo periods of 1 ms; returns a :class:`SimResult`."""
        from simulation_interfaces.srv import StepSimulation

        from dexter_common.topics import STEP_SIMULATION

        return self._sim_call(StepSimulation, STEP_SIMULATION, StepSimulation.Request(steps=int(steps)),
                              timeout=CALL_TIMEOUT_S + 0.01 * int(steps))

    def simulation_state(self):
        """``playing``, ``paused``, ``stopped``, ... (``get_simulation_state``)."""
        from simulation_interfaces.srv import GetSimulationState

        from dexter_cli.sim import state_names
        from dexter_common.topics import GET_SIMULATION_STATE

        response = self._client.call(GetSimulationState, f"{NAMESPACE}/{GET_SIMULATION_STATE}",
                                     timeout=CALL_TIMEOUT_S)
        return state_names().get(response.state.state, str(response.state.state))

    def sim_time(self):
        """Stamp of the newest joint_states received, s of simulated time (None before the first)."""
        latest = self._latest
        return None if latest is None else latest.header.stamp.sec + 1e-9 * latest.header.stamp.nanosec

    def describe(self):
        """The arm's state as text, for a failing test's report; what cannot be read says why."""
        lines = []
        for label, read in (("q [deg]", lambda: np.round(self.read_q(), 4).tolist()),
                            ("p [mm, deg], elbow [deg]", lambda: _pose_text(*self.read_c())),
                            ("simulation", self.simulation_state),
                            ("newest joint_states at [s of sim time]", self.sim_time)):
            try:
                lines.append(f"{label}: {read()}")
            except Exception as error:  # a report must not hide the test's own failure
                lines.append(f"{label}: not read ({type(error).__name__}: {error})")
        return "\n".join(lines)

    def _sim_call(self, srv_type, name, request, timeout=CALL_TIMEOUT_S):
        from dexter_cli.sim import done, result_names

        response = self._client.call(srv_type, f"{NAMESPACE}/{name}", request, timeout=timeout)
        code = response.result.result
        return SimResult(done(code), result_names().get(code, str(code)), response.result.error_message)

    def _set_state(self, state, check=True):
        from simulation_interfaces.msg import SimulationState
        from simulation_interfaces.srv import SetSimulationState

        from dexter_common.topics import SET_SIMULATION_STATE

        answer = self._sim_call(SetSimulationState, SET_SIMULATION_STATE,
                                SetSimulationState.Request(state=SimulationState(state=state)))
        if check and not answer.ok:
            raise ArmError(f"set_simulation_state refused ({answer.result}): {answer.message}")
        return answer


def _answer(response):
    return Answer(bool(response.success), response.message, np.array(response.q))


def _pose_text(p, elbow):
    return f"{np.round(p, 3).tolist()}, {elbow:.3f}"


class ArmSession:
    """The suite of a user's test session: its environment, rclpy context, processes, client and monitor.

    Parameters
    ----------
    driver_params : dict, optional
        The driver's ROS parameters (fast mode whatever they say).
    """

    def __init__(self, driver_params=None):
        import rclpy
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions

        from dexter_common.topics import SERVICE_QOS
        from dexter_model import RobotModel

        from .client import RosClient
        from .invariants import JointStateMonitor

        self._saved = {key: os.environ.get(key) for key in (DOMAIN, DISCOVERY_RANGE, *UNSAFE_VARIABLES)}
        # Not the domain the run started in: a run started from a test would share its parent's arm.
        self.domain_id = isolate([d for d in TEST_DOMAINS if str(d) != self._saved[DOMAIN]])
        self.context = Context()
        # pytest keeps Ctrl-C: rclpy installs no signal handler.
        rclpy.init(context=self.context, domain_id=self.domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.monitor = JointStateMonitor(RobotModel.from_yaml(ROBOT_CONFIG), "dexter_arm_monitor", self.context)
        self.client = RosClient("dexter_arm_client", self.context, service_qos=SERVICE_QOS)
        self.suite = Suite(driver_params={**(driver_params or {}), "mode": "fast"})
        try:
            self.suite.wait_ready(self.client)
            # The driver may see the planner and the controller a little after the client does: a move to
            # where the arm is asks until it does, so that a test's first move (any kind) is not refused.
            move_arm_q(self.client, read_q(self.client), velocity=1.0)
        except BaseException:
            self.close()
            raise
        self.arm = DexterArm(self.client)

    def close(self):
        """Stop the suite, the client and the monitor, give the environment back; ``{node: exit code}``."""
        codes = self.suite.stop()
        self.client.close()
        self.monitor.close()
        self.context.try_shutdown()
        for key, value in self._saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        return codes
