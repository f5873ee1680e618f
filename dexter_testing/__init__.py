"""Harness shared by the tests and the benchmarks; no node package imports it.

- :mod:`~dexter_testing.environment`: loopback-only DDS and a private ``ROS_DOMAIN_ID``,
  set in ``os.environ`` before rclpy starts, inherited by every process started here;
- :mod:`~dexter_testing.processes`: nodes started from their console scripts, stopped by id;
- :mod:`~dexter_testing.client`: an rclpy client spun in a background thread, wait helpers;
- :mod:`~dexter_testing.suite`: driver, planner and controller together, homing;
- :mod:`~dexter_testing.invariants`: joint_states checked against the robot's limits;
- :mod:`~dexter_testing.closed_loop`: the driver's servo cycle and the tracker in fast-mode lockstep, without ROS processes;
- :mod:`~dexter_testing.random_moves`: random q / c / c7 moves near the current joint vector (no ROS);
- :mod:`~dexter_testing.move_loop`: those moves run through the services, each checked at its end;
- :mod:`~dexter_testing.read_load`: client processes calling the read services flat out, and their counts.

Importing the package imports neither rclpy nor any node package: each module pulls in what it needs.
"""
