# Tolerance on one component of a joint with several degrees of freedom (planar or floating).
# The error between two MultiDOFJointTrajectoryPoint values is not one number, so each entry
# names the component it measures; one joint may have several entries.
#
# X_AXIS, Y_AXIS, Z_AXIS: the error along that axis only (Z_AXIS for floating joints only).
# TRANSLATION: the Euclidean distance. These four are in m, m/s and m/s^2.
# ROTATION: the angle of the quaternion difference, in rad, rad/s and rad/s^2.

uint16 X_AXIS=1
uint16 Y_AXIS=2
uint16 Z_AXIS=3
uint16 TRANSLATION=4
uint16 ROTATION=5

string joint_name     # joint name
uint16 component      # one of the constants above
float64 position      # m or rad, by component
float64 velocity      # m/s or rad/s
float64 acceleration  # m/s^2 or rad/s^2
