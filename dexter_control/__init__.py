"""The ``dexter_controller`` node: tracks planned trajectories and commands the driver, with ROS-free control laws,
tracking and message plausibility beside the node."""
