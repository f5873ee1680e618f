# A batch of coordinate-frame transforms, as carried on /tf and /tf_static.
# Each entry gives the pose of child_frame_id in header.frame_id at header.stamp
# (translation in metres, rotation as a unit quaternion).
geometry_msgs/TransformStamped[] transforms
