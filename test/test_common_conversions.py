"""Message <-> numpy conversions shared by the nodes (message types only, no node)."""

import numpy as np
import pytest
from builtin_interfaces.msg import Duration
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from dexter_common.conversions import duration_to_seconds, seconds_to_duration, trajectory_points


def point(t, positions, **fields):
    return JointTrajectoryPoint(positions=positions, time_from_start=seconds_to_duration(t), **fields)


def test_durations_convert_both_ways_to_the_nanosecond():
    assert duration_to_seconds(Duration(sec=2, nanosec=500_000_000)) == 2.5
    assert seconds_to_duration(1.2345678901) == Duration(sec=1, nanosec=234_567_890)
    assert seconds_to_duration(0.9999999999) == Duration(sec=1, nanosec=0)
    for seconds in (0.0, 0.004, 1.5, 12.345678912):
        assert duration_to_seconds(seconds_to_duration(seconds)) == pytest.approx(seconds, abs=1e-9)


def test_a_trajectory_becomes_times_and_one_matrix_per_field():
    trajectory = JointTrajectory(points=[
        point(0.0, [0.0, 1.0], velocities=[0.0, 0.0]),
        point(0.5, [0.5, 1.5], velocities=[1.0, -1.0]),
        point(1.25, [1.0, 2.0], velocities=[0.0, 0.0])])
    points = trajectory_points(trajectory)
    np.testing.assert_array_equal(points.times, [0.0, 0.5, 1.25])
    np.testing.assert_array_equal(points.matrix("positions"), [[0.0, 1.0], [0.5, 1.5], [1.0, 2.0]])
    np.testing.assert_array_equal(points.matrix("velocities"), [[0.0, 0.0], [1.0, -1.0], [0.0, 0.0]])
    assert points.matrix("accelerations") is None and points.matrix("effort") is None  # no point gives them
    # The arrays are the converter's own: changing the message changes nothing.
    trajectory.points[0].positions[0] = 9.0
    assert points.matrix("positions")[0, 0] == 0.0


def test_points_of_different_sizes_keep_each_point_and_refuse_a_matrix():
    trajectory = JointTrajectory(points=[point(0.0, [0.0, 1.0], velocities=[0.0, 0.0]),
                                         point(1.0, [1.0], effort=[2.0])])
    points = trajectory_points(trajectory)
    assert [row.tolist() for row in points.positions] == [[0.0, 1.0], [1.0]]
    assert [row.tolist() for row in points.velocities] == [[0.0, 0.0], []]
    assert [row.tolist() for row in points.effort] == [[], [2.0]]
    with pytest.raises(ValueError, match="the points give 1 or 2 positions"):
        points.matrix("positions")
    with pytest.raises(ValueError, match="the points give 0 or 2 velocities"):
        points.matrix("velocities")


def test_a_trajectory_without_points_has_no_fields():
    points = trajectory_points(JointTrajectory())
    assert points.times.shape == (0,)
    assert all(points.matrix(name) is None for name in ("positions", "velocities", "accelerations", "effort"))
