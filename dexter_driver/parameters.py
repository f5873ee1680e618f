"""Every parameter of the driver node, declared in one place."""

from dexter_common.parameters import Param


def driver_parameters(driver_config):
    """Parameter specifications of ``dexter_driver``; defaults from the config's ``driver`` section."""
    return [
        Param("mode", "realtime", "realtime: paced to the wall clock; fast: as fast as possible, publishes /clock",
              choices=("realtime", "fast")),
        Param("control_rate_hz", float(driver_config["control_rate_hz"]),
              "physics step and PID rate, Hz (simulated time advances one period per step)", low=100.0, high=3000.0),
        Param("state_rate_hz", float(driver_config["state_rate_hz"]),
              "joint_states / ee_pose publish rate, Hz of simulated time", low=1.0, high=1000.0),
        Param("command_timeout", float(driver_config["command_timeout_s"]),
              "s of simulated time past the last joint_command sample before the arm holds", low=0.001, high=10.0),
        Param("payload", False, "simulate the configured 2 kg payload at the end effector"),
        Param("gravity_compensation", False,
              "add the simulator's gravity torque inside the driver (off: the controller's feed-forward provides it)"),
        Param("gui", False, "open a PyBullet window (default headless DIRECT mode)"),
        Param("fast_idle_rtf", 5.0,
              "fast mode: maximum real-time factor while no motion runs; 0 pauses until a motion, < 0 unlimited",
              low=-1.0, high=1000.0),
        Param("lockstep_timeout", 0.5,
              "fast mode: wall s to wait for the command answering a state before stepping on", low=0.001, high=10.0),
        Param("response_timeout", 2.0,
              "wall s to wait for the planner and controller to accept a move before refusing it", low=0.1, high=2.0),
        Param("steps_per_wakeup", 0,
              "realtime mode and fast idle: control steps run per wake-up of the loop; 0 = control_rate_hz / "
              "state_rate_hz (one wake-up per state publication), 1 = one per control period", low=0, high=100),
        Param("read_server", "process",
              "who answers read_arm_q / read_arm_c: process = a helper process reading the encoder values from "
              "shared memory (never competes with the servo loop; Linux), node = this node itself",
              choices=("process", "node")),
        Param("max_catch_up_steps", 50, "realtime mode: largest backlog of periods caught up after a stall",
              low=1, high=100000),
    ]
