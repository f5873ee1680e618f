"""Conversions between ROS messages and numpy values (REP 103 units)."""

import array
from dataclasses import dataclass

import numpy as np
from builtin_interfaces.msg import Duration
from scipy.spatial.transform import Rotation

from dexter_model.pose import matrix_to_quaternion


def stamp_to_ns(stamp):
    """builtin_interfaces/Time -> integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns, msg):
    """Fill a builtin_interfaces/Time from integer nanoseconds; returns it."""
    msg.sec, msg.nanosec = divmod(int(ns), 1_000_000_000)
    return msg


def duration_to_seconds(duration):
    """builtin_interfaces/Duration -> float seconds."""
    return duration.sec + 1e-9 * duration.nanosec


def seconds_to_duration(seconds):
    """A builtin_interfaces/Duration of ``seconds`` (s, rounded to the nanosecond)."""
    sec, nanosec = divmod(int(round(seconds * 1e9)), 1_000_000_000)
    return Duration(sec=sec, nanosec=nanosec)


#: The per-joint fields of a trajectory_msgs/JointTrajectoryPoint.
POINT_FIELDS = ("positions", "velocities", "accelerations", "effort")


@dataclass(frozen=True)
class TrajectoryPoints:
    """The points of a trajectory_msgs/JointTrajectory as numpy values, in the message's joint order.

    Attributes
    ----------
    times : numpy.ndarray
        ``time_from_start`` of each point, s, shape (k,).
    positions, velocities, accelerations, effort : numpy.ndarray or tuple of numpy.ndarray
        rad, rad/s, rad/s^2, N m: a (k, m) array when every point gives the field with m values (m = 0
        when none does); else, the points differing, one 1-D array per point (the receiver's checks
        name the point).
    """

    times: np.ndarray
    positions: np.ndarray | tuple
    velocities: np.ndarray | tuple
    accelerations: np.ndarray | tuple
    effort: np.ndarray | tuple

    def matrix(self, name):
        """The (k, m) array of the field ``name``, or None when no point gives it.

        Raises ValueError when the points give it with different sizes (some of them, none).
        """
        values = getattr(self, name)
        if isinstance(values, tuple):
            sizes = sorted({row.size for row in values})
            raise ValueError(f"the points give {' or '.join(map(str, sizes))} {name}")
        return values if values.shape[1] else None


def _point_field(points, name):
    rows = [getattr(p, name) for p in points]
    if not rows:
        return np.zeros((0, 0))
    if len({len(row) for row in rows}) == 1:
        return np.array(rows, dtype=float)
    return tuple(np.asarray(row, dtype=float) for row in rows)


def trajectory_points(trajectory):
    """The :class:`TrajectoryPoints` of a trajectory_msgs/JointTrajectory."""
    points = trajectory.points
    times = np.array([duration_to_seconds(p.time_from_start) for p in points], dtype=float)
    return TrajectoryPoints(times, *(_point_field(points, name) for name in POINT_FIELDS))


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
