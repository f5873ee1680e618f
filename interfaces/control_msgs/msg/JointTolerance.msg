# How far a joint may stray from its set-point before a trajectory goal fails.
#
# Two values have a special meaning for each tolerance:
#   0   not given: the action server keeps its own default;
#   -1  no limit: the joint may deviate without bound, even if a default exists.

string name           # joint name
float64 position      # rad (revolute joint) or m (prismatic joint)
float64 velocity      # rad/s or m/s
float64 acceleration  # rad/s^2 or m/s^2
