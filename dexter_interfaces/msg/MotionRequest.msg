# A motion request, driver -> planner. REP 103 units.
builtin_interfaces/Time stamp   # time the request was made (sim time in fast mode)
uint32 motion_id                # increasing id, unique within a driver run (0 is never used)

uint8 TYPE_JOINT=0              # joint-space move to goal_position
uint8 TYPE_CARTESIAN=1          # straight line to goal_pose + goal_elbow, IK on all 8 joints
uint8 TYPE_CARTESIAN_J0=2       # straight line to goal_pose + goal_elbow, J0 driven to goal_j0
uint8 TYPE_STOP=3               # cancel motion motion_id: the driver has taken over with a controlled stop
uint8 TYPE_TRAJECTORY=4         # follow `trajectory` through its points (FollowJointTrajectory goal)
uint8 type

float64[] start_position        # measured joint positions J0..J7 at the request, rad
float64[] goal_position         # TYPE_JOINT goal J0..J7, rad
geometry_msgs/Pose goal_pose    # Cartesian goal of the end effector in the base frame, m
float64 goal_elbow              # Cartesian goal elbow angle, rad
float64 goal_j0                 # TYPE_CARTESIAN_J0 final J0 position, rad
float64 velocity                # ratio of the maximum velocity, (0, 1]
string profile                  # joint time law: "" (planner default), "trapezoidal" or "quintic"

# TYPE_TRAJECTORY: the points to pass through, every joint J0..J7 in this order (the driver has
# checked them and filled the joints a goal left out with their measured position). rad, rad/s,
# rad/s^2; time_from_start s, strictly increasing. velocities empty: C2 cubic spline at rest at
# both ends; velocities given: cubic Hermite; accelerations given too: quintic Hermite.
# header.stamp: when time_from_start 0 falls (0 = at the first state after the request).
trajectory_msgs/JointTrajectory trajectory
TrajectoryTolerances tolerances # TYPE_TRAJECTORY: the goal's tolerances (JTC meaning of 0 and -1)
