"""The ``dexter_planner`` node: motion requests in, time-parameterised joint trajectories out, with ROS-free time laws,
trajectory generators, Cartesian paths and inverse kinematics (:mod:`~dexter_planner.ik`) beside the node."""
