"""The emulated Dexter hardware, without ROS: physics, encoders, joint servos, command horizon, servo core.

Nothing here imports rclpy: the ROS driver (the package above) owns threads,
topics and services and calls :class:`~dexter_driver.hardware.core.DriverCore`
once per control period.
"""
