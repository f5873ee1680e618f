"""The ``dexter_driver`` node: the emulated Dexter hardware (:mod:`~dexter_driver.hardware`, no ROS), its servo loop
and command gate, the Dexter services and both move actions (MoveArm, FollowJointTrajectory), the read-service process, /tf and /diagnostics."""
