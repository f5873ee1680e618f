"""Conversions between ROS messages and numpy values (REP 103 units)."""

import array

import numpy as np
from scipy.spatial.transform import Rotation

from dexter_model.pose import matrix_to_quaternion


def stamp_to_ns(stamp):
    """builtin_interfaces/Time -> integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns, msg):
    """Fill a builtin_interfaces/Time from integer nanoseconds; returns it."""
    msg.sec, msg.nanosec = divmod(int(ns), 1_000_000_000)
    return msg


def transform_to_pose_msg(T, msg):
    """Fill a geometry_msgs/Pose (metres, quaternion) from a 4x4 transform; returns it."""
    rows = T.tolist()
    msg.position.x, msg.position.y, msg.position.z = rows[0][3], rows[1][3], rows[2][3]
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = matrix_to_quaternion(rows)
    return msg


def pose_msg_to_transform(msg):
    """4x4 transform (metres) of a geometry_msgs/Pose."""
    q = msg.orientation
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
    T[:3, 3] = [msg.position.x, msg.position.y, msg.position.z]
    return T


def float_array(values):
    """A numpy array as ``array.array('d')``: the fast path for float64[] message fields.

    Assigning a list makes rclpy convert element by element (about 3x slower for
    the 80-value fields of a joint command).
    """
    return array.array("d", np.ascontiguousarray(values, dtype=float).tobytes())


def tolerances_to_msg(requested, msg):
    """Fill a dexter_interfaces/TrajectoryTolerances from a
    :class:`~dexter_model.trajectory_goal.RequestedTolerances`; returns it."""
    msg.path_position = float_array(requested.path_position)
    msg.path_velocity = float_array(requested.path_velocity)
    msg.goal_position = float_array(requested.goal_position)
    msg.goal_velocity = float_array(requested.goal_velocity)
    msg.goal_time = float(requested.goal_time)
    return msg


def tolerances_from_msg(msg, n):
    """The :class:`~dexter_model.trajectory_goal.RequestedTolerances` of a TrajectoryTolerances message.

    An empty array means every joint at its default (0). Raises ValueError for another length.
    """
    from dexter_model.trajectory_goal import RequestedTolerances

    columns = {}
    for name in ("path_position", "path_velocity", "goal_position", "goal_velocity"):
        values = np.asarray(getattr(msg, name), dtype=float)
        if values.size == 0:
            values = np.zeros(n)
        elif values.shape != (n,):
            raise ValueError(f"tolerances.{name} has {values.size} values, expected {n} (or none)")
        columns[name] = values
    return RequestedTolerances(goal_time=float(msg.goal_time), **columns)
