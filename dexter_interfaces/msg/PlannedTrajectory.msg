# A time-parameterised joint trajectory, planner -> controller, or a refusal.
builtin_interfaces/Time stamp   # time the plan was made
uint32 motion_id                # id of the MotionRequest this answers
uint8 type                      # MotionRequest type constant of the request
bool success                    # false: no trajectory, message says why
string message                  # reason for refusal, or a summary of the plan
float64 duration                # s, time_from_start of the last point
trajectory_msgs/JointTrajectory trajectory  # rad, rad/s, rad/s^2 per joint J0..J7
# TYPE_TRAJECTORY only: trajectory.header.stamp is when time 0 falls (0 = the first state after the
# stamp), and the tolerances are the request's, passed on to the controller.
TrajectoryTolerances tolerances
