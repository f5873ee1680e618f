# MoveIt 2 (Jazzy) controller configuration for the Dexter driver suite: the
# moveit_simple_controller_manager snippet of a MoveIt config package
# (config/moveit_controllers.yaml there), loaded into move_group.
#
# MoveIt makes its action client at <controller name>/<action_ns>, relative to
# move_group's namespace: run move_group in the arm's namespace
# (--ros-args -r __ns:=/dexter) and it talks to
#   /dexter/arm_controller/follow_joint_trajectory   (the driver's action server)
# and reads /dexter/joint_states and /dexter/robot_description. A move_group
# outside that namespace needs its joint_states remapped instead
# (-r joint_states:=/dexter/joint_states) and the controller named
# dexter/arm_controller.
#
# The driver preempts a running goal with a new one, as joint_trajectory_controller
# does; while a Dexter service move (move_arm_q / move_arm_c / move_arm_c7) runs,
# a goal ends ABORTED with error code -15 (busy).
moveit_controller_manager: moveit_simple_controller_manager/MoveItSimpleControllerManager

moveit_simple_controller_manager:
  controller_names:
    - arm_controller

  arm_controller:
    type: FollowJointTrajectory
    action_ns: follow_joint_trajectory
    default: true
    joints:
      - J0
      - J1
      - J2
      - J3
      - J4
      - J5
      - J6
      - J7

# The driver checks the start state itself (driver parameter trajectory_start_tolerance_deg,
# 1 deg); MoveIt's own check before it sends a goal:
trajectory_execution:
  allowed_start_tolerance: 0.01          # rad
  allowed_execution_duration_scaling: 1.2
  allowed_goal_duration_margin: 2.5      # s: the driver's default goal_time tolerance is 2 s
