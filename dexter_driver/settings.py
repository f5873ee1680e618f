"""Every setting of the driver node, declared once (defaults from the robot configuration, ROS parameters by name)."""

from dataclasses import dataclass
from enum import Enum

from dexter_model.settings import SettingsBase, setting

from .hardware.transmission import Transmission


class Mode(str, Enum):
    """How simulated time relates to the wall clock."""

    REALTIME = "realtime"
    FAST = "fast"


class ReadServerKind(str, Enum):
    """Who answers read_arm_q / read_arm_c."""

    PROCESS = "process"
    NODE = "node"


@dataclass(frozen=True)
class DriverSettings(SettingsBase):
    """The driver's parameters; each field is a ``dexter_driver`` parameter of the same name."""

    mode: str = setting("realtime: paced to the wall clock; fast: as fast as possible, publishes /clock",
                        default=Mode.REALTIME.value, choices=tuple(m.value for m in Mode))
    control_rate_hz: float = setting("physics step and PID rate, Hz (simulated time advances one period per step)",
                                     config_key="driver.control_rate_hz", low=100.0, high=3000.0)
    state_rate_hz: float = setting("joint_states / ee_pose publish rate, Hz of simulated time",
                                   config_key="driver.state_rate_hz", low=1.0, high=1000.0)
    command_timeout: float = setting(
        "s of simulated time past the last sample of a motion's newest joint_command before its watchdog trips and "
        "the motion fails with lost commands (the arm brakes along its path before: from one state period after "
        "that command's stamp in fast mode, two in realtime mode, when no newer command has come)",
        config_key="driver.command_timeout_s", low=0.001, high=10.0)
    transmission: str = setting(
        "cable: the Dexter's elastic, coupled transmissions with motor-side encoders (the driver reports the "
        "decoupled encoders; the true links go to ground_truth/*); rigid: an ideal arm whose encoders read the links",
        default=Transmission.CABLE.value, choices=tuple(t.value for t in Transmission))
    payload: bool = setting("simulate the configured 2 kg payload at the end effector", default=False)
    gravity_compensation: bool = setting(
        "add the simulator's gravity torque inside the driver (off: the controller's feed-forward provides it)",
        default=False)
    gui: bool = setting("open a PyBullet window (needs a display; default headless DIRECT mode)", default=False)
    fast_idle_rtf: float = setting(
        "fast mode: maximum real-time factor while no motion runs; 0 pauses until a motion, < 0 unlimited",
        default=5.0, low=-1.0, high=1000.0)
    lockstep_timeout: float = setting("fast mode: wall s to wait for the command answering a state before "
                                      "stepping on", default=0.5, low=0.001, high=10.0)
    response_timeout: float = setting("wall s to wait for the planner and controller to accept a move before "
                                      "refusing it", default=2.0, low=0.1, high=2.0)
    steps_per_wakeup: int = setting(
        "realtime mode and fast idle: control steps run per wake-up of the loop; 0 = control_rate_hz / "
        "state_rate_hz (one wake-up per state publication), 1 = one per control period", default=0, low=0, high=100)
    read_server: str = setting(
        "who answers read_arm_q / read_arm_c: process = a helper process reading the encoder values from shared "
        "memory (never competes with the servo loop; Linux), node = this node itself",
        default=ReadServerKind.PROCESS.value, choices=tuple(k.value for k in ReadServerKind))
    allow_direct_commands: bool = setting(
        "accept joint_command messages of motion id 0 (direct servo references, e.g. for servo tuning) while "
        "no motion runs; off by default, since any process on the DDS domain could otherwise drive the arm",
        default=False)
    max_command_jump_deg: float = setting(
        "largest distance of a motion command's first sample from the measured position; a command further "
        "off is dropped (the controller aborts a motion at its 2 deg path tolerance), deg",
        default=5.0, low=0.1, high=90.0)
    max_catch_up_steps: int = setting("realtime mode: largest backlog of periods caught up after a stall",
                                      default=50, low=1, high=100000)
    trajectory_start_tolerance_deg: float = setting(
        "FollowJointTrajectory: largest distance of a first point at time 0 from the measured position, deg",
        config_key="driver.trajectory_start_tolerance_deg", low=0.0, high=180.0)
    tf_rate_hz: float = setting("/tf publish rate, Hz of simulated time (state_rate_hz divided by a whole number)",
                                config_key="driver.tf_rate_hz", low=1.0, high=1000.0)
    frame_prefix: str = setting(
        "prefix of the link frames on /tf: auto = none in /dexter, '<namespace>/' in any other namespace",
        default="auto")
    world_frame: str = setting("parent frame of base_link on /tf_static (never prefixed)", default="world")
    mount_x_m: float = setting("x of base_link in the world frame, m", default=0.0, low=-100.0, high=100.0)
    mount_y_m: float = setting("y of base_link in the world frame, m", default=0.0, low=-100.0, high=100.0)
    initial_q: object = setting(
        "where the arm starts, and where a reset of the simulation (reset_simulation, SCOPE_STATE) puts it, at "
        "rest: home, or one angle per joint in degrees of the move services' convention (J1 first), as a list "
        "of numbers or a comma-separated string", default="home", dynamic_typing=True)
    max_sim_steps: int = setting(
        "fast mode: largest number of control periods one step_simulation request or simulate_steps goal may "
        "ask for (a larger request is refused)", default=100000, low=1, high=100000000)
    mount_yaw_deg: float = setting("rotation of base_link about the world z axis, deg", default=0.0, low=-180.0,
                                   high=180.0)

    @property
    def fast(self):
        """True in fast mode."""
        return self.mode == Mode.FAST.value

    @property
    def brake_after(self):
        """Sim s after a command's stamp at which, no newer command having come, the arm brakes to a stop.

        The command answering a state is applied from the step after the next state in fast mode
        (lockstep), and up to one state period later in realtime mode (the loop wakes once per state);
        half a control period on top keeps the comparison clear of rounding.
        """
        periods = 1 if self.fast else 2
        return periods * self.decimation / self.control_rate_hz + 0.5 / self.control_rate_hz

    def core_options(self):
        """The keywords of :class:`~dexter_driver.hardware.core.DriverCore` these settings fix."""
        return dict(control_rate_hz=self.control_rate_hz, command_timeout=self.command_timeout, payload=self.payload,
                    gravity_compensation=self.gravity_compensation, gui=self.gui, brake_after=self.brake_after,
                    transmission=self.transmission)

    @property
    def decimation(self):
        """Control steps per state publication."""
        return max(1, int(round(self.control_rate_hz / self.state_rate_hz)))

    @property
    def tf_decimation(self):
        """State publications per /tf publication."""
        return max(1, int(round(self.state_rate_hz / self.tf_rate_hz)))
