"""Checks of a joint-trajectory goal (FollowJointTrajectory) and its tolerances, without ROS.

:func:`check_trajectory_goal` takes the goal as plain values (the ROS adapter
converts the message), the robot model and the measured state, and returns a
:class:`TrajectoryGoal`: the points in the model's joint order with every
joint filled in, or the reason for refusal with its FollowJointTrajectory
error code. Semantics (README, "FollowJointTrajectory"):

- joint names in any order, each known joint at most once; a goal naming only
  some joints holds the others at their measured position;
- at least one point; ``time_from_start`` strictly increasing and >= 0;
  every value finite; positions of the named joints, velocities and
  accelerations either given for every point or for none (accelerations only
  with velocities); no efforts; the last point at rest when velocities are given;
- positions within the joint limits, given velocities and accelerations
  within the speed and acceleration limits (refused, never retimed: only the
  spline between the points may be stretched in time by the planner);
- a first point at ``time_from_start`` 0 within ``start_tolerance`` of the
  measured position (a first point later than 0 is reached from the measured
  position, as joint_trajectory_controller does);
- ``header.stamp`` 0 starts at once; a stamp whose trajectory has already
  ended is ``OLD_HEADER_TIMESTAMP``; a stamp in the future starts then (the
  arm holds until then); a start in the past of a trajectory not yet over
  starts at once from its first point (shifted, not cut: no jump);
- tolerances: per joint, > 0 the tolerance, 0 the default, -1 unchecked
  (control_msgs/JointTolerance); any other negative value is refused; an
  acceleration tolerance > 0 is refused (the driver measures no acceleration);
  component tolerances and multi-DOF trajectories are refused.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from .motion_state import ErrorCode

#: The value of a tolerance that means "not checked" (control_msgs/JointTolerance).
ERASE = -1.0
#: How far a tolerance may be from -1 and still mean it (joint_trajectory_controller compares with
#: the float epsilon too).
_ERASE_EPS = 1.2e-7
#: Relative slack of the speed and acceleration checks (rounding of limits converted to rad).
_LIMIT_SLACK = 1e-9


@dataclass(frozen=True)
class GoalPoint:
    """One trajectory point as received: ``time_from_start`` s and per-joint lists in the goal's order."""

    time_from_start: float
    positions: tuple
    velocities: tuple = ()
    accelerations: tuple = ()
    effort: tuple = ()


@dataclass(frozen=True)
class JointToleranceSpec:
    """One ``control_msgs/JointTolerance``: rad, rad/s, rad/s^2 (> 0, 0 = default, -1 = unchecked)."""

    name: str
    position: float = 0.0
    velocity: float = 0.0
    acceleration: float = 0.0


@dataclass(frozen=True)
class RequestedTolerances:
    """The goal's tolerances per model joint, still with the JTC meaning (> 0, 0 = default, -1 = unchecked).

    Attributes
    ----------
    path_position, path_velocity, goal_position, goal_velocity : numpy.ndarray
        Shape (n,): rad, rad/s, rad, rad/s.
    goal_time : float
        s after the trajectory's end (0 = default, -1 = no limit).
    """

    path_position: np.ndarray
    path_velocity: np.ndarray
    goal_position: np.ndarray
    goal_velocity: np.ndarray
    goal_time: float = 0.0

    @classmethod
    def defaults(cls, n):
        """Every tolerance at its default (all zeros)."""
        z = np.zeros(n)
        return cls(z, z.copy(), z.copy(), z.copy(), 0.0)


@dataclass(frozen=True)
class ResolvedTolerances:
    """Tolerances to check, per joint: a positive value is checked, 0 is not (the internal JTC form).

    Attributes
    ----------
    path_position, path_velocity, goal_position, goal_velocity : numpy.ndarray
        rad, rad/s, rad, rad/s; 0 = unchecked.
    goal_time : float
        s after the trajectory's end to meet the goal; ``math.inf`` = no limit.
    """

    path_position: np.ndarray
    path_velocity: np.ndarray
    goal_position: np.ndarray
    goal_velocity: np.ndarray
    goal_time: float


def resolve_tolerance(default, requested):
    """The JTC rule for one tolerance: ``requested`` > 0 wins, 0 keeps ``default``, -1 gives 0 (unchecked).

    Raises
    ------
    ValueError
        ``requested`` is negative but not -1, or not finite.
    """
    requested = float(requested)
    if not math.isfinite(requested):
        raise ValueError(f"tolerance {requested} is not finite")
    if requested > 0.0:
        return requested
    if abs(requested - ERASE) < _ERASE_EPS:
        return 0.0
    if requested < 0.0:
        raise ValueError(f"tolerance {requested} is negative (only -1, 'unchecked', is allowed)")
    return float(default)


def resolve_tolerances(defaults, requested):
    """Apply :func:`resolve_tolerance` joint by joint; ``defaults`` and the result are :class:`ResolvedTolerances`.

    A goal time of 0 keeps the default, -1 means no limit (``math.inf``).
    """
    def column(name):
        return np.array([resolve_tolerance(d, r) for d, r in zip(getattr(defaults, name), getattr(requested, name))])

    goal_time = float(requested.goal_time)
    if goal_time > 0.0:
        resolved_time = goal_time
    elif abs(goal_time - ERASE) < _ERASE_EPS:
        resolved_time = math.inf
    elif goal_time == 0.0:
        resolved_time = defaults.goal_time
    else:
        raise ValueError(f"goal_time_tolerance {goal_time} s is negative (only -1, 'no limit', is allowed)")
    return ResolvedTolerances(column("path_position"), column("path_velocity"), column("goal_position"),
                              column("goal_velocity"), resolved_time)


@dataclass(frozen=True)
class TrajectoryGoal:
    """A checked trajectory goal, or why it is refused.

    Attributes
    ----------
    success : bool
        The goal can be executed.
    reason : str
        What is wrong, naming the point, the joint and the limit ("" on success).
    error_code : ErrorCode
        ``SUCCESSFUL``, ``INVALID_GOAL``, ``INVALID_JOINTS`` or ``OLD_HEADER_TIMESTAMP``.
    times : numpy.ndarray
        ``time_from_start`` of the points, s, shape (k,).
    positions : numpy.ndarray
        Shape (k, n), rad, every joint in the model's order.
    velocities, accelerations : numpy.ndarray or None
        Shape (k, n), rad/s and rad/s^2, or None when the goal gave none.
    start_ns : int
        When ``time_from_start`` 0 falls, in the stamp's clock (ns); 0 = at once.
    tolerances : RequestedTolerances
        The goal's tolerances per model joint (JTC meaning kept; the controller resolves them).
    """

    success: bool
    reason: str = ""
    error_code: ErrorCode = ErrorCode.SUCCESSFUL
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    positions: np.ndarray = None
    velocities: np.ndarray = None
    accelerations: np.ndarray = None
    start_ns: int = 0
    tolerances: RequestedTolerances = None


def _refuse(reason, code=ErrorCode.INVALID_GOAL):
    return TrajectoryGoal(False, reason, code)


def _deg(model, j, value):
    """A joint value in user units with its unit, for messages."""
    if model.prismatic[j]:
        return f"{1000.0 * value:.3f} mm"
    return f"{math.degrees(value):.3f} deg"


def _joint_indices(model, joint_names):
    """Model index of each goal joint, or a refusal."""
    if not joint_names:
        return None, _refuse("trajectory.joint_names is empty (expected some of " + ", ".join(model.joint_names)
                             + ")", ErrorCode.INVALID_JOINTS)
    index = {name: i for i, name in enumerate(model.joint_names)}
    seen = set()
    indices = []
    for name in joint_names:
        if name not in index:
            return None, _refuse(f"unknown joint '{name}' in trajectory.joint_names (this arm has "
                                 + ", ".join(model.joint_names) + ")", ErrorCode.INVALID_JOINTS)
        if name in seen:
            return None, _refuse(f"joint '{name}' appears twice in trajectory.joint_names", ErrorCode.INVALID_JOINTS)
        seen.add(name)
        indices.append(index[name])
    return indices, None


def _field_matrix(points, attribute, count, label):
    """The (k, count) array of one point field, None when no point has it, or a reason string."""
    sizes = [len(getattr(p, attribute)) for p in points]
    if all(s == 0 for s in sizes):
        return None, ""
    for i, s in enumerate(sizes):
        if s != count:
            return None, (f"point {i}: {label} has {s} values, expected {count} (one per joint name, "
                          f"given for every point or for none)")
    values = np.array([[float(v) for v in getattr(p, attribute)] for p in points])
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        i, j = bad[0]
        return None, f"point {i}: {label}[{j}] is not finite ({values[i, j]})"
    return values, ""


def _check_points(model, points, indices, names):
    """Times and the (k, m) arrays of the goal's joints, or a refusal."""
    m = len(indices)
    times = np.array([float(p.time_from_start) for p in points])
    for i, t in enumerate(times):
        if not math.isfinite(t) or t < 0.0:
            return None, _refuse(f"point {i}: time_from_start {t} s must be finite and >= 0")
        if i > 0 and t <= times[i - 1]:
            return None, _refuse(f"point {i}: time_from_start {t:.9g} s is not after point {i - 1}'s "
                                 f"{times[i - 1]:.9g} s (times must increase strictly)")
    fields = {}
    for attribute, label in (("positions", "positions"), ("velocities", "velocities"),
                             ("accelerations", "accelerations")):
        values, reason = _field_matrix(points, attribute, m, label)
        if reason:
            return None, _refuse(reason)
        fields[attribute] = values
    if fields["positions"] is None:
        return None, _refuse("the points carry no positions (positions are required for every point)")
    if fields["accelerations"] is not None and fields["velocities"] is None:
        return None, _refuse("accelerations given without velocities (give velocities too, or neither)")
    for i, p in enumerate(points):
        if len(p.effort):
            return None, _refuse(f"point {i}: effort is not supported (this controller commands positions)")
    lower, upper = model.limits.lower, model.limits.upper
    Q = fields["positions"]
    for i in range(Q.shape[0]):
        for c, j in enumerate(indices):
            if not lower[j] <= Q[i, c] <= upper[j]:
                return None, _refuse(f"point {i}: {names[c]} position {_deg(model, j, Q[i, c])} outside its limits "
                                     f"[{_deg(model, j, lower[j])}, {_deg(model, j, upper[j])}]")
    for attribute, limits, label, unit in (("velocities", model.limits.velocity, "speed", "/s"),
                                           ("accelerations", model.limits.acceleration, "acceleration", "/s^2")):
        values = fields[attribute]
        if values is None:
            continue
        for i in range(values.shape[0]):
            for c, j in enumerate(indices):
                if abs(values[i, c]) > limits[j] * (1.0 + _LIMIT_SLACK):
                    return None, _refuse(f"point {i}: {names[c]} {label} {_deg(model, j, abs(values[i, c]))}{unit} "
                                         f"above its limit {_deg(model, j, limits[j])}{unit}")
    if fields["velocities"] is not None and np.any(fields["velocities"][-1] != 0.0):
        c = int(np.flatnonzero(fields["velocities"][-1] != 0.0)[0])
        return None, _refuse(f"point {len(points) - 1} (the last): {names[c]} velocity "
                             f"{_deg(model, indices[c], fields['velocities'][-1, c])}/s is not 0 "
                             "(a trajectory must end at rest)")
    return (times, fields), None


def _tolerances(model, path, goal, goal_time_s, component_count):
    """The goal's tolerances per model joint, or a refusal."""
    if component_count:
        return None, _refuse("component_path_tolerance / component_goal_tolerance are not supported "
                             "(give per-joint path_tolerance and goal_tolerance)")
    index = {name: i for i, name in enumerate(model.joint_names)}
    columns = {key: np.zeros(model.n) for key in ("path_position", "path_velocity", "goal_position", "goal_velocity")}
    for kind, specs in (("path", path), ("goal", goal)):
        for spec in specs:
            if spec.name not in index:
                return None, _refuse(f"{kind}_tolerance names unknown joint '{spec.name}' (this arm has "
                                     + ", ".join(model.joint_names) + ")", ErrorCode.INVALID_JOINTS)
            j = index[spec.name]
            for component in ("position", "velocity", "acceleration"):
                value = float(getattr(spec, component))
                try:
                    resolve_tolerance(0.0, value)
                except ValueError as error:
                    return None, _refuse(f"{kind}_tolerance of {spec.name}: {component} {error}")
                if component == "acceleration":
                    if value > 0.0:
                        return None, _refuse(f"{kind}_tolerance of {spec.name}: acceleration tolerances are not "
                                             "supported (the driver measures no acceleration; use 0 or -1)")
                    continue
                columns[f"{kind}_{component}"][j] = value
    goal_time_s = float(goal_time_s)
    if not math.isfinite(goal_time_s) or (goal_time_s < 0.0 and abs(goal_time_s - ERASE) >= _ERASE_EPS):
        return None, _refuse(f"goal_time_tolerance {goal_time_s} s must be > 0, 0 (the default) or -1 (no limit)")
    return RequestedTolerances(goal_time=float(goal_time_s), **columns), None


def check_trajectory_goal(model, joint_names, points, measured, now_ns, start_tolerance, stamp_ns=0,
                          path_tolerance=(), goal_tolerance=(), goal_time_tolerance_s=0.0,
                          component_tolerance_count=0, multi_dof_joint_count=0):
    """Check a FollowJointTrajectory goal; returns a :class:`TrajectoryGoal`.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot (joint names, limits).
    joint_names : sequence of str
        ``trajectory.joint_names``.
    points : sequence of GoalPoint
        ``trajectory.points``, values in the order of ``joint_names`` (rad, rad/s, rad/s^2; s).
    measured : array_like
        Measured joint positions J0..J7, rad (start state; held joints keep it).
    now_ns : int
        The current time in the clock of ``stamp_ns``, ns.
    start_tolerance : float
        Largest distance of a first point at time 0 from the measured position, rad.
    stamp_ns : int
        ``trajectory.header.stamp``, ns (0 = start at once).
    path_tolerance, goal_tolerance : sequence of JointToleranceSpec
        The goal's per-joint tolerances.
    goal_time_tolerance_s : float
        ``goal_time_tolerance``, s.
    component_tolerance_count, multi_dof_joint_count : int
        Number of component tolerances and of multi-DOF joint names (refused when not 0).
    """
    if multi_dof_joint_count:
        return _refuse("multi_dof_trajectory is not supported (this arm has only single-DOF joints)",
                       ErrorCode.INVALID_JOINTS)
    indices, refusal = _joint_indices(model, list(joint_names))
    if refusal:
        return refusal
    names = list(joint_names)
    if not points:
        return _refuse("the trajectory has no points")
    checked, refusal = _check_points(model, points, indices, names)
    if refusal:
        return refusal
    times, fields = checked
    tolerances, refusal = _tolerances(model, path_tolerance, goal_tolerance, goal_time_tolerance_s,
                                      component_tolerance_count)
    if refusal:
        return refusal
    measured = np.asarray(measured, dtype=float)
    k = times.shape[0]
    positions = np.tile(measured, (k, 1))
    positions[:, indices] = fields["positions"]
    velocities = accelerations = None
    if fields["velocities"] is not None:
        velocities = np.zeros((k, model.n))
        velocities[:, indices] = fields["velocities"]
    if fields["accelerations"] is not None:
        accelerations = np.zeros((k, model.n))
        accelerations[:, indices] = fields["accelerations"]
    if times[0] == 0.0:
        offset = np.abs(positions[0] - measured)
        j = int(np.argmax(offset))
        if offset[j] > start_tolerance:
            return _refuse(f"point 0 (at time 0): {model.joint_names[j]} is {_deg(model, j, offset[j])} from the "
                           f"measured position {_deg(model, j, measured[j])}, more than the start tolerance "
                           f"{_deg(model, j, start_tolerance)} (start the trajectory at the present state)")
    start_ns = int(stamp_ns)
    if start_ns != 0:
        end_ns = start_ns + int(round(times[-1] * 1e9))
        if end_ns < now_ns:
            return _refuse(f"header.stamp {start_ns * 1e-9:.3f} s: the trajectory ended "
                           f"{(now_ns - end_ns) * 1e-9:.3f} s ago (now {now_ns * 1e-9:.3f} s)",
                           ErrorCode.OLD_HEADER_TIMESTAMP)
        if start_ns <= now_ns:
            start_ns = 0
    return TrajectoryGoal(True, "", ErrorCode.SUCCESSFUL, times, positions, velocities, accelerations, start_ns,
                          tolerances)
