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

float64 progress                # 0..1 of the planned duration
float64 time_remaining          # s of planned time left
float64[] tracking_error        # rad, reference minus measured, J0..J7
float64 max_tracking_error      # rad, max |tracking_error| seen in this motion so far
string message                  # human-readable detail
