"""ROS helpers shared by the Dexter nodes: environment, entry-point runner, message conversions."""
