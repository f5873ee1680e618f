# Tolerances of a followed joint trajectory (FollowJointTrajectory goal), one value per joint J0..J7.
# Meaning as in control_msgs/JointTolerance and joint_trajectory_controller: a value > 0 is the
# tolerance, 0 takes the controller's default (config/dexter.yaml, controller.constraints), -1 leaves
# it unchecked. Empty arrays: every joint takes the default.
float64[] path_position         # rad, largest |reference - measured| position while the trajectory runs
float64[] path_velocity         # rad/s, largest |reference - measured| velocity while the trajectory runs
float64[] goal_position         # rad, largest |goal - measured| position at the end
float64[] goal_velocity         # rad/s, largest |measured| velocity at the end
float64 goal_time               # s after the trajectory's end to meet the goal; 0 default, -1 no limit
