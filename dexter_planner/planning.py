"""Motion planning without ROS: joint moves and Cartesian straight lines with IK along the path.

Every planner returns a :class:`Plan` with ``success`` and a human-readable
``reason``; a plan that is returned successful has been checked: joint limits,
speed and acceleration limits (after kinematic time scaling), continuity of
the IK solutions along the path, and the final pose.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from dexter_model.motion_state import ErrorCode
from dexter_model.pose import rotation_error, wrap_angle
from dexter_model.trajectory import SampledTrajectory

from .cartesian import CartesianLine
from .ik import IKFailure
from .path import PathFault, follow_line
from .settings import PROFILES, PlannerSettings
from .timing import QUINTIC_PEAK_VELOCITY, path_parameter_at, path_time_law, quintic_law, scaled_limits, time_scaled
from .trajectory import CubicSpline, Quintic, QuinticHermite, Trapezoidal


@dataclass
class Plan:
    """A sampled joint trajectory, or the reason there is none.

    Attributes
    ----------
    success : bool
        A trajectory was produced and passed every check.
    reason : str
        Why planning failed ("" on success).
    times : numpy.ndarray
        Sample times from the start, s, shape (k,).
    positions, velocities, accelerations : numpy.ndarray
        Shape (k, n): rad, rad/s, rad/s^2.
    summary : str
        One line describing the plan (profile, duration, scaling).
    time_scale : float
        Kinematic time-scaling factor applied (1 = none).
    error_code : ErrorCode
        ``SUCCESSFUL``, ``INVALID_GOAL`` (the request itself is wrong) or ``PLANNING_FAILED``.
    ik_failure : dexter_planner.ik.IKFailure or None
        Why the inverse kinematics failed when that is why planning failed
        (the goal pose, or a sample along a Cartesian path); else None.
    path_fault : dexter_planner.path.PathFault or None
        Why a Cartesian path has no continuous IK solution (joint limit, singular crossing, workspace
        exit) when that is why planning failed; else None.
    """

    success: bool
    reason: str = ""
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    velocities: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    accelerations: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    summary: str = ""
    time_scale: float = 1.0
    error_code: ErrorCode = ErrorCode.SUCCESSFUL
    ik_failure: IKFailure | None = None
    path_fault: PathFault | None = None

    @property
    def duration(self):
        """Duration of the plan, s."""
        return float(self.times[-1]) if self.times.size else 0.0


def _failure(reason, error_code=ErrorCode.PLANNING_FAILED, ik_failure=None, path_fault=None):
    return Plan(success=False, reason=reason, error_code=error_code, ik_failure=ik_failure, path_fault=path_fault)


def _sample_times(duration, period):
    """Sample times 0, period, ... with the last one exactly at ``duration``."""
    if duration <= 0.0:
        return np.array([0.0])
    count = int(math.ceil(duration / period - 1e-9))
    return np.linspace(0.0, duration, count + 1)


def _grid_with_knots(duration, period, knots):
    """The sample grid of ``duration`` with every knot added (a knot closer than 1 us to a grid time replaces it)."""
    grid = _sample_times(duration, period)
    keep = np.abs(grid[:, None] - knots[None, :]).min(axis=1) > 1e-6
    return np.union1d(grid[keep], knots)


def _check_limits(model, positions, velocities, accelerations, vmax, amax):
    violations = model.limit_violations(positions.min(axis=0)) + model.limit_violations(positions.max(axis=0))
    if violations:
        return "trajectory leaves the joint limits: " + "; ".join(violations)
    tol = 1.0 + 1e-6
    for name, values, limit, unit in (("speed", velocities, vmax, "deg/s"), ("acceleration", accelerations, amax,
                                                                                "deg/s^2")):
        peak = np.abs(values).max(axis=0)
        over = np.nonzero(peak > limit * tol)[0]
        if over.size:
            j = over[0]
            return (f"J{j} {name} {math.degrees(peak[j]):.2f} {unit} above its limit "
                    f"{math.degrees(limit[j]):.2f} {unit}")
    return ""


def _timed_samples(times, Q, vmax, amax):
    """Velocities and accelerations of joint samples (finite differences, at rest at both ends), the time axis
    stretched where they exceed a limit (seed 004 kinematic scaling): ``(times, QD, QDD, scale)``."""
    QD = np.gradient(Q, times, axis=0, edge_order=2)
    QDD = np.gradient(QD, times, axis=0, edge_order=2)
    QD[0] = QD[-1] = 0.0
    QDD[0] = QDD[-1] = 0.0
    return time_scaled(times, QD, QDD, vmax, amax)


def _nominal_rate(line, s):
    """Path rate (1/s) of the line's quintic law where it passes the path parameters ``s`` (0 at the ends)."""
    lo, hi = np.zeros_like(s), np.ones_like(s)
    for _ in range(60):  # bisection of the monotonic law: 2^-60 in normalised time
        mid = 0.5 * (lo + hi)
        below = quintic_law(mid)[0] < s
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    rate = quintic_law(0.5 * (lo + hi))[1] / line.duration
    rate[0] = rate[-1] = 0.0
    return rate


def _retime(model, solve, path, line, vmax, amax, settings):
    """Time law of a refined path and its samples at the planner's period.

    The law (:func:`~dexter_planner.timing.path_time_law`) sees every sample
    of the refined path, so it slows the motion where the refinement put them
    (where the joints turn fast) and nowhere else more than the joint limits
    need; it never runs faster than the line's own law. The published samples
    are then taken every sample period of time: ``s`` from the law, the IK
    solved there from the path sample just before. Finite differences of
    those samples may still exceed a limit (the law's derivatives are finite
    differences on the path's grid: a kink, where a joint stops at its limit,
    is seen too softly); the whole time axis is then stretched (the samples
    are then ``scale`` periods apart). Computing the law again on lower
    limits, or with its cap lowered around the samples over a limit, was
    tried: both made the motion slower and did not remove the excess.

    Returns
    -------
    tuple or Plan
        ``(Q, times, QD, QDD, scale)`` or a refusal.
    """
    try:
        t, sdot, sddot = path_time_law(path.s, path.positions, _nominal_rate(line, path.s), vmax, amax)
    except ValueError as error:
        return _failure(f"no time law within the joint limits along the refined path: {error}")
    times = _sample_times(t[-1], settings.sample_period_s)
    s_values, index = path_parameter_at(times, t, sdot, sddot, path.s)
    Q = np.empty((times.size, model.n))
    for k, (s, i) in enumerate(zip(s_values, index)):
        if k == times.size - 1:
            Q[k] = path.positions[-1]
        elif s == path.s[i]:
            Q[k] = path.positions[i]
        else:
            # warm start on the chord between the path samples around s: on the path's branch, closer than
            # either sample
            f = (s - path.s[i]) / (path.s[i + 1] - path.s[i])
            solution = solve(float(s), path.positions[i] + f * (path.positions[i + 1] - path.positions[i]))
            if not solution.success or np.abs(solution.q - path.positions[i]).max() > settings.max_joint_step_rad:
                return _failure(f"IK of the sample at s = {s:.4f} of the slowed path leaves the path's branch: "
                                f"{solution.reason or 'jump from the path sample before it'}",
                                ik_failure=solution.failure)
            Q[k] = solution.q
    return Q, *_timed_samples(times, Q, vmax, amax)


def plan_joint_move(model, q_start, q_goal, velocity_ratio, profile="", settings=None):
    """Joint-space move with a synchronised profile.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot (limits).
    q_start, q_goal : array_like
        Start and goal joint positions, rad.
    velocity_ratio : float
        Ratio of the maximum joint speeds, (0, 1]; accelerations scale with its square.
    profile : str
        "trapezoidal", "quintic" or "" for the settings' default.
    settings : PlannerSettings, optional
        Default: the settings of ``model``'s configuration.

    Returns
    -------
    Plan
    """
    settings = settings or PlannerSettings.from_config(model.config)
    profile = profile or settings.default_profile
    if profile not in PROFILES:
        return _failure(f"unknown profile '{profile}' (one of {', '.join(PROFILES)})", ErrorCode.INVALID_GOAL)
    q_start, q_goal = np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float)
    violations = model.limit_violations(q_goal)
    if violations:
        return _failure("goal outside joint limits: " + "; ".join(violations), ErrorCode.INVALID_GOAL)
    try:
        vmax, amax = scaled_limits(model.limits.velocity, model.limits.acceleration, velocity_ratio)
        law = (Trapezoidal if profile == "trapezoidal" else Quintic)(q_start, q_goal, vmax, amax)
    except ValueError as error:
        return _failure(str(error))
    times = _sample_times(law.duration, settings.sample_period_s)
    Q, QD, QDD = law.sample_many(times)
    # The last sample is the goal at rest: the braking acceleration of the profile's final instant
    # must not reach the controller's feed-forward (it would be handed over to the hold).
    Q[-1], QD[-1], QDD[-1] = q_goal, 0.0, 0.0
    reason = _check_limits(model, Q, QD, QDD, vmax, amax)
    if reason:
        return _failure(reason)
    return Plan(True, "", times, Q, QD, QDD, summary=f"{profile} joint move of {law.duration:.3f} s")


def plan_cartesian_move(model, ik, q_start, T_goal, elbow_goal, velocity_ratio, j0_goal=None, settings=None):
    """Straight line of the end effector (axis-angle orientation, quintic law), IK at every sample.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot.
    ik : dexter_planner.ik.IKSolver
        Solver used along the path (warm-started sample to sample).
    q_start : array_like
        Measured joint positions at the start, rad.
    T_goal : array_like
        4x4 goal of the end effector, m.
    elbow_goal : float
        Goal elbow angle, rad (interpolated from the start value with the same law).
    velocity_ratio : float
        Ratio of the maximum Cartesian speed, (0, 1].
    j0_goal : float, optional
        ``move_arm_c7``: final J0, rad; J0 follows the path's time law and the
        IK runs on J1..J7. ``None``: IK on all joints (``move_arm_c``).
    settings : PlannerSettings, optional
        Default: the settings of ``model``'s configuration.

    Returns
    -------
    Plan
    """
    settings = settings or PlannerSettings.from_config(model.config)
    if not 0.0 < velocity_ratio <= 1.0:
        return _failure(f"velocity {velocity_ratio} outside (0, 1]", ErrorCode.INVALID_GOAL)
    q_start = np.asarray(q_start, dtype=float)
    T_goal = np.asarray(T_goal, dtype=float)
    goal = ik.solve(T_goal, elbow=elbow_goal, q0=q_start, j0=j0_goal, restarts=settings.goal_restarts)
    if not goal.success:
        return _failure(f"goal pose cannot be reached: {goal.reason}", ik_failure=goal.failure)
    T_start = model.fk(q_start)
    elbow_start = model.elbow_angle(q_start)
    elbow_delta = wrap_angle(elbow_goal - elbow_start)
    j0_delta = 0.0 if j0_goal is None else j0_goal - q_start[0]
    vlin = settings.max_cartesian_speed_m_s * velocity_ratio
    vang = settings.max_angular_speed_rad_s * velocity_ratio
    vj0 = model.limits.velocity[0] * velocity_ratio
    line = CartesianLine(T_start[:3, 3], T_start[:3, :3], T_goal[:3, 3], T_goal[:3, :3], vlin, vang)
    duration = max(line.min_duration, QUINTIC_PEAK_VELOCITY * abs(elbow_delta) / vang,
                   QUINTIC_PEAK_VELOCITY * abs(j0_delta) / vj0)
    if duration == 0.0:
        Q = q_start[None, :].copy()
        return Plan(True, "", np.zeros(1), Q, np.zeros_like(Q), np.zeros_like(Q), summary="already at the goal")
    line = line.with_duration(duration)
    times = _sample_times(duration, settings.sample_period_s)
    s_grid = line.sample_many(times).s
    s_grid[-1] = 1.0

    def solve(s, q_warm):
        if s >= 1.0:
            return ik.solve(T_goal, elbow=elbow_goal, q0=q_warm, j0=j0_goal, restarts=0)
        j0 = None if j0_goal is None else q_start[0] + s * j0_delta
        return ik.solve(line.pose_rows(s), elbow=elbow_start + s * elbow_delta, q0=q_warm, j0=j0, restarts=0)

    free = list(range(model.n)) if j0_goal is None else list(range(1, model.n))
    path = follow_line(model, ik, solve, s_grid, q_start, settings.max_joint_step_rad,
                       settings.max_bisections, free,
                       describe=lambda s: f" ({1000.0 * s * line.length:.1f} mm along the line)",
                       sweep_rate=math.radians(settings.self_motion_sweep_deg))
    if not path.success:
        return _failure(path.reason, ik_failure=path.ik_failure, path_fault=path.fault)
    Q = path.positions
    if j0_goal is not None:
        Q[:, 0] = q_start[0] + path.s * j0_delta
        Q[-1, 0] = j0_goal
    vmax, amax = scaled_limits(model.limits.velocity, model.limits.acceleration, velocity_ratio)
    if path.inserted:
        retimed = _retime(model, solve, path, line, vmax, amax, settings)
        if isinstance(retimed, Plan):
            return retimed
        Q, times, QD, QDD, scale = retimed
    else:
        # The same path, slower where needed, so that no joint exceeds its limits.
        times, QD, QDD, scale = _timed_samples(times, Q, vmax, amax)
    reason = _check_limits(model, Q, QD, QDD, vmax, amax)
    if reason:
        return _failure(reason)
    T_end = model.fk(Q[-1])
    position_error = 1000.0 * np.linalg.norm(T_end[:3, 3] - T_goal[:3, 3])
    orientation_error = math.degrees(np.linalg.norm(rotation_error(T_goal[:3, :3], T_end[:3, :3])))
    elbow_error = math.degrees(abs(wrap_angle(model.elbow_angle(Q[-1]) - elbow_goal)))
    if (position_error > settings.final_position_tolerance_mm
            or orientation_error > settings.final_orientation_tolerance_deg
            or elbow_error > settings.final_elbow_tolerance_deg):
        return _failure(f"final configuration misses the goal by {position_error:.4f} mm, "
                        f"{orientation_error:.4f} deg, elbow {elbow_error:.4f} deg")
    summary = (f"Cartesian line of {1000.0 * line.length:.1f} mm, {math.degrees(line.angle):.1f} deg in "
               f"{times[-1]:.3f} s" + (f" (time scaled x{scale:.2f} for the joint limits)" if scale > 1.0 else ""))
    if path.self_motion:
        summary += (f"; redundant joints swept along the self-motion ({'+' if path.self_motion > 0 else '-'} "
                    "direction): the first pass was refused")
    if path.inserted:
        summary += (f"; {path.inserted} IK samples inserted where the joints turn fast, the motion slowed there "
                    f"to the joint limits")
    return Plan(True, "", times, Q, QD, QDD, summary=summary, time_scale=scale)


def plan_followed_trajectory(model, times, Q, QD=None, QDD=None, q_start=None, settings=None):
    """A trajectory through given points (a FollowJointTrajectory goal), sampled for the controller.

    Interpolation, as joint_trajectory_controller does it where the points give velocities:
    accelerations given, quintic Hermite (C2); velocities given, cubic Hermite (C1); positions only,
    a C2 cubic spline at rest at both ends (joint_trajectory_controller would interpolate linearly,
    with velocity jumps at every point). A first point after time 0 is reached from ``q_start`` at
    rest. The spline is sampled at the planner rate with every point among the samples, so the
    controller's reference passes through each point exactly. Its positions must stay within the
    joint limits (else refused); where its speed or acceleration between the points exceeds a limit
    the whole trajectory is played slower (seed 004 kinematic scaling, reported in the summary),
    never clipped. The points themselves have been checked by the driver.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot (limits).
    times : array_like, shape (k,)
        ``time_from_start`` of the points, s, strictly increasing, >= 0.
    Q : array_like, shape (k, n)
        Positions, rad.
    QD, QDD : array_like, shape (k, n), optional
        Velocities (rad/s) and accelerations (rad/s^2).
    q_start : array_like, optional
        Measured position, rad: the start when ``times[0] > 0``.
    settings : PlannerSettings, optional
        Default: the settings of ``model``'s configuration.

    Returns
    -------
    Plan
    """
    settings = settings or PlannerSettings.from_config(model.config)
    times = np.asarray(times, dtype=float)
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    QD = None if QD is None else np.atleast_2d(np.asarray(QD, dtype=float))
    QDD = None if QDD is None else np.atleast_2d(np.asarray(QDD, dtype=float))
    prepended = bool(times.size and times[0] > 0.0)
    if prepended:
        if q_start is None:
            return _failure("the first point is after time 0 and no start position is given", ErrorCode.INVALID_GOAL)
        times = np.concatenate([[0.0], times])
        Q = np.vstack([np.asarray(q_start, dtype=float), Q])
        QD = None if QD is None else np.vstack([np.zeros(Q.shape[1]), QD])
        QDD = None if QDD is None else np.vstack([np.zeros(Q.shape[1]), QDD])
    if times.size == 1:
        zeros = np.zeros_like(Q)
        return Plan(True, "", times, Q.copy(), zeros, zeros.copy(), summary="one point: hold it")
    try:
        if QDD is not None:
            spline, kind = QuinticHermite(times, Q, QD, QDD), "quintic"
        elif QD is not None:
            spline, kind = SampledTrajectory(times, Q, QD), "cubic"
        else:
            spline, kind = CubicSpline(times, Q), "C2 cubic spline"
    except ValueError as error:
        return _failure(f"points cannot be interpolated: {error}", ErrorCode.INVALID_GOAL)
    samples = _grid_with_knots(spline.duration, settings.sample_period_s, times - times[0])
    P, PD, PDD = spline.sample_many(samples)
    P[-1], PD[-1], PDD[-1] = Q[-1], 0.0, 0.0
    for row in (P.argmin(axis=0), P.argmax(axis=0)):
        violations = [(j, P[row[j], j]) for j in range(model.n)
                      if not model.limits.lower[j] <= P[row[j], j] <= model.limits.upper[j]]
        if violations:
            j, value = violations[0]
            segment = int(np.searchsorted(times, samples[row[j]], side="right")) - 1 - int(prepended)
            between = f"points {segment} and {segment + 1}" if segment >= 0 else "the start and point 0"
            lower, upper = np.degrees(model.limits.lower[j]), np.degrees(model.limits.upper[j])
            return _failure(f"the {kind} between {between} takes {model.joint_names[j]} to "
                            f"{math.degrees(value):.3f} deg, outside its limits [{lower:.1f}, {upper:.1f}] deg",
                            ErrorCode.INVALID_GOAL)
    vmax, amax = model.limits.velocity, model.limits.acceleration
    summary = f"{kind} through {len(times)} points in {samples[-1]:.3f} s"
    samples, PD, PDD, scale = time_scaled(samples, PD, PDD, vmax, amax)
    if scale > 1.0:
        summary += (f", time-scaled x{scale:.4f} (the interpolation between the points exceeded a speed or "
                    "acceleration limit)")
    reason = _check_limits(model, P, PD, PDD, vmax, amax)
    if reason:
        return _failure(reason)
    return Plan(True, "", samples, P, PD, PDD, summary=summary, time_scale=scale)
