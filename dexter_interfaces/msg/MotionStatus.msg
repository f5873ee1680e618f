# Progress and outcome of a motion, planner/controller -> driver.
builtin_interfaces/Time stamp   # time of this status
uint32 motion_id                # motion this status belongs to

uint8 ACCEPTED=0                # trajectory received, not yet started
uint8 EXECUTING=1               # tracking the trajectory
uint8 SUCCEEDED=2               # every joint within goal tolerance and settled
uint8 ABORTED=3                 # path tolerance violated or goal time exceeded; arm holds
uint8 PREEMPTED=4               # replaced by a newer motion
uint8 STOPPED=5                 # ended by the stop service; arm holds
uint8 REJECTED=6                # planner refused the request (message says why)
uint8 state

# Why the motion ended; 0 while it runs and on success. Codes 0..-5 are those of
# control_msgs/action/FollowJointTrajectory; the others are this suite's.
int32 SUCCESSFUL=0
int32 INVALID_GOAL=-1              # request or trajectory malformed or outside the limits
int32 INVALID_JOINTS=-2            # joint names missing, repeated or unknown
int32 OLD_HEADER_TIMESTAMP=-3      # the goal's start time has already passed
int32 PATH_TOLERANCE_VIOLATED=-4   # a joint's tracking error exceeded its path tolerance
int32 GOAL_TOLERANCE_VIOLATED=-5   # goal tolerance not met within the goal time tolerance
int32 PLANNING_FAILED=-10          # no feasible path (unreachable, joint limit, singular crossing)
int32 PREEMPTED_BY_NEWER=-11       # replaced by a newer motion
int32 STOPPED_BY_REQUEST=-12       # ended by the stop service or a cancel
int32 COMMANDS_LOST=-13            # the controller's command stream stopped (watchdog)
int32 NO_RESPONSE=-14              # planner or controller did not answer in time
int32 BUSY=-15                     # another motion is running
int32 NODE_MISSING=-16             # planner or controller not running
int32 error_code

float64 progress                # 0..1 of the planned duration
float64 time_remaining          # s of planned time left
float64[] tracking_error        # rad, reference minus measured, J0..J7
float64 max_tracking_error      # rad, max |tracking_error| seen in this motion so far
float64[] desired_position      # rad, the reference J0..J7 at this status (empty before tracking starts)
float64[] desired_velocity      # rad/s, the reference velocity J0..J7
float64[] actual_position       # rad, the measured position J0..J7 the reference was compared with
float64[] actual_velocity       # rad/s, the measured velocity J0..J7
string message                  # human-readable detail
