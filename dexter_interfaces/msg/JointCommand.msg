# Joint reference stream, controller -> driver. The driver's PID tracks it at the control rate.
builtin_interfaces/Time stamp   # sim time of the joint_states sample this command answers
uint32 motion_id                # motion this command belongs to

uint8 MODE_TRACK=0              # follow the horizon below
uint8 MODE_HOLD=1               # hold the measured position (horizon ignored)
uint8 mode

# Horizon of N samples; sample k applies at stamp + sample_times[k].
float64[] sample_times          # s, offsets from stamp, increasing, N values
float64[] position              # rad, N x 8 row-major (joint J0..J7 fastest)
float64[] velocity              # rad/s, N x 8 row-major
float64[] effort                # N m feed-forward torque, N x 8 row-major
