"""The damped Newton iteration of the inverse kinematics (pure numpy, plain floats).

One attempt (:meth:`Newton.iterate`) runs from a start configuration to
convergence, to its iteration limit, or until it stops making progress. Each
step (:meth:`Newton.step`) is the damped least-squares solution of the task
with a null-space motion::

    dq = dq0 + J^T (J J^T + lambda^2 I)^-1 (e - J dq0)

Choices (the parameters are those of :class:`dexter_planner.ik.IKSolver`):

- Damping ``lambda^2 = damping^2 + damping_gain |e|^2`` (Levenberg-Marquardt
  with error-dependent damping, after Sugihara 2011; ``damping`` = 1e-4 m,
  ``damping_gain`` = 0.05): larger while the error is large (far from the
  goal), negligible near a solution, so that the last iterations converge
  quadratically. Near a singularity (seed 000) a step comes out large with
  ``|dq| > |r| / epsilon`` (Euclidean norms; ``r = e - J dq0`` the
  right-hand side the step solves, ``e`` without null-space motion), which
  proves ``sigma_min(J) < epsilon`` since ``|dq| <= |r| / sigma_min``; only
  then is the smallest singular value measured and the classic damped least
  squares applied, ``lambda^2 += lambda_max^2 (1 - (sigma_min / epsilon)^2)``
  (``epsilon`` = ``lambda_max`` = 0.02). A step in proportion to the error
  is left alone even where ``sigma_min < epsilon``: the error then does not
  point along the weak direction, and damping would only slow the strong
  ones. Steps whose largest joint change is below ``singular_step`` = 0.1 rad
  are never damped for singularity, so that the iteration still converges
  onto a solution near a singularity. Each step is finally limited to
  ``max_step`` = 0.5 rad per joint.
- Null space criterion (seeds 000/002: ``dq0`` = gradient of a joint-limit
  distance criterion): ``w(q) = -1/2 sum_i max(0, |q_i - mid_i| - (1 - z) h_i)^2``
  (``h_i`` half the range of joint i, ``z`` = ``null_zone`` = 0.2) and
  ``dq0 = null_gain grad w`` (``null_gain`` = 0.25): a joint in the outer 20 %
  of its range is pushed back towards the middle, the others are left alone.
  The classic ``-sum ((q_i - mid_i) / range_i)^2`` pulls every joint towards
  the middle all the time: along a path the redundant joints then drift at
  every sample and warm solves need more iterations (measured), for no gain in
  success. ``dq0`` fades out linearly with the error below ``null_fade`` =
  0.01 so that it does not spoil the last, quadratic iterations.
- Joint limits are hard: every iterate is clamped into the limits, and a joint
  at a limit that the next step would push further out is locked for that
  step (its column removed, the step solved again).
- An attempt stops after ``max_iterations`` steps, or when its error has not
  fallen by 1 % (``progress``) for ``patience`` = 4 steps.

The forward kinematics, Jacobian and elbow gradient come from the fused
kernel (:class:`dexter_model.kernel.FusedKernel`) on plain Python floats; a
whole Newton step is ~25 us, most of it numpy's fixed cost per call. The
small linear solve is a Cholesky solve with LAPACK ``dposv`` through
:mod:`scipy.linalg.lapack` (~0.9 us for 7x7 where ``numpy.linalg.solve``
spends ~4 us, mostly in argument checks and its error-state context).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import chain as _chain

import numpy as np
from scipy.linalg.lapack import dposv as _dposv
from scipy.linalg.lapack import dpotrf as _dpotrf
from scipy.linalg.lapack import dpotrs as _dpotrs

from dexter_model.pose import wrap_angle

__all__ = ["Attempt", "Newton"]

_array = np.array
_dot = np.dot

# Largest joint distance (rad) from the last step's configuration at which predicted_motion uses its Jacobian.
_FACTOR_REACH = 0.02


def _rotation_error(R, G):
    """Rotation vector and angle of ``R_goal R^T``.

    ``R`` and ``G`` are the current and goal rotations as 9-tuples of columns.
    Uses ``sin(theta) axis = 1/2 sum_k r_k x g_k`` and
    ``cos(theta) = (sum_k r_k . g_k - 1) / 2``; near 180 deg the axis comes
    from the symmetric part instead.
    """
    r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z = R
    g0x, g0y, g0z, g1x, g1y, g1z, g2x, g2y, g2z = G
    vx = 0.5 * ((r0y * g0z - r0z * g0y) + (r1y * g1z - r1z * g1y) + (r2y * g2z - r2z * g2y))
    vy = 0.5 * ((r0z * g0x - r0x * g0z) + (r1z * g1x - r1x * g1z) + (r2z * g2x - r2x * g2z))
    vz = 0.5 * ((r0x * g0y - r0y * g0x) + (r1x * g1y - r1y * g1x) + (r2x * g2y - r2y * g2x))
    c = 0.5 * (r0x * g0x + r0y * g0y + r0z * g0z + r1x * g1x + r1y * g1y + r1z * g1z
               + r2x * g2x + r2y * g2y + r2z * g2z - 1.0)
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    theta = math.atan2(s, c)
    if c > -0.99:
        if s < 1e-300:
            return 0.0, 0.0, 0.0, theta
        f = theta / s
        return vx * f, vy * f, vz * f, theta
    # Near pi: R_err + R_err^T = 2 c I + 2 (1 - c) a a^T.
    Rm = np.array(R).reshape(3, 3).T
    Gm = np.array(G).reshape(3, 3).T
    E = Gm @ Rm.T
    sym = (0.5 * (E + E.T) - c * np.eye(3)) / (1.0 - c)
    i = int(np.argmax(np.diag(sym)))
    axis = sym[:, i] / math.sqrt(max(sym[i, i], 1e-300))
    if axis[0] * vx + axis[1] * vy + axis[2] * vz < 0.0:
        axis = -axis
    return float(axis[0] * theta), float(axis[1] * theta), float(axis[2] * theta), theta



@dataclass
class Attempt:
    """Outcome of one Newton attempt: the final ``q`` (list, rad) and its residuals."""

    q: list
    converged: bool
    iterations: int
    position: float  # m
    orientation: float  # rad
    elbow: float  # rad (nan without elbow task)
    offset: float  # m (nan without elbow task)
    merit: float


class Newton:
    """Damped Newton attempts on the task of a fused kernel, inside joint limits.

    Parameters
    ----------
    kernel : dexter_model.kernel.FusedKernel
        Forward kinematics, Jacobian and elbow terms of the robot.
    lower, upper : sequence of float
        Joint limits, rad.
    position_tolerance, orientation_tolerance, elbow_tolerance : float
        Convergence tolerances, m, rad and rad.
    damping, damping_gain, singular_epsilon, singular_damping, singular_step, max_step : float
        Damping and step limits (see the module documentation), SI units.
    null_gain, null_fade, null_zone : float
        Null-space motion away from the joint limits.
    patience : int
        Steps without ``progress`` after which an attempt stops.
    progress : float
        Factor by which the merit must fall to count as progress.
    """

    def __init__(self, kernel, lower, upper, *, position_tolerance, orientation_tolerance, elbow_tolerance,
                 damping, damping_gain, singular_epsilon, singular_damping, singular_step, max_step,
                 null_gain, null_fade, null_zone, patience, progress):
        self.kernel = kernel
        self.n = kernel.n
        self.lower = [float(v) for v in lower]
        self.upper = [float(v) for v in upper]
        self.position_tolerance = float(position_tolerance)
        self.orientation_tolerance = float(orientation_tolerance)
        self.elbow_tolerance = float(elbow_tolerance)
        self.damping2 = float(damping) ** 2
        self.damping_gain = float(damping_gain)
        self.singular_epsilon = float(singular_epsilon)
        self.singular_damping2 = float(singular_damping) ** 2
        self.singular_step = float(singular_step)
        self.max_step = float(max_step)
        self.null_gain = float(null_gain)
        self.null_fade = float(null_fade)
        self.null_zone = float(null_zone)
        self.patience = int(patience)
        self.progress = float(progress)
        self.middle = [0.5 * (lo + hi) for lo, hi in zip(self.lower, self.upper)]
        self.null_inner = [(1.0 - self.null_zone) * 0.5 * (hi - lo) for lo, hi in zip(self.lower, self.upper)]
        # the final configuration of the last attempt and its kinematics (frames, elbow terms or None)
        self._last = (None, None)
        # the last step's configuration, free joints, Jacobian (k x m) and Cholesky factor of J J^T + lambda^2 I
        self._factor = (None, None, None, None)
        # the Cholesky factor of the last call of step, None where it took the singular branch
        self._cholesky = None

    def iterate(self, q, goal, free, has_elbow, elbow, max_iterations, clamp=True):
        """One damped Newton attempt from ``q`` (a list, modified in place).

        Parameters
        ----------
        q : list of float
            Start configuration, rad; becomes the final configuration.
        goal : tuple
            ``(R, p)``: goal rotation as a 9-tuple of columns and position (m).
        free : list of int
            Joints that move.
        has_elbow : bool
            Whether the elbow angle is a task.
        elbow : float
            Goal elbow angle, rad (ignored without elbow task).
        max_iterations : int
            Steps at most (0: only evaluate ``q``).
        clamp : bool
            Keep every iterate inside the joint limits (False: limits ignored).

        Returns
        -------
        Attempt
            The residuals at the final ``q``.
        """
        kernel = self.kernel
        frames, elbow_terms = kernel.frames, kernel.elbow_terms
        jacobian_all, jacobian_elbow = kernel.jacobian_all, getattr(kernel, "jacobian_elbow", None)
        all_free = len(free) == self.n
        lower, upper = self.lower, self.upper
        tol_p2, tol_o, tol_e = self.position_tolerance ** 2, self.orientation_tolerance, self.elbow_tolerance
        damping2, gain = self.damping2, self.damping_gain
        max_step = self.max_step
        patience, progress = self.patience, self.progress
        step = self.step
        G, (gx, gy, gz) = goal
        k = len(free)
        use_null = k > (7 if has_elbow else 6) and self.null_gain > 0.0
        array = np.array
        best_merit = math.inf
        since_best = 0
        it = 0
        de = offset = math.nan
        at_limit = clamp and any(q[j] <= lower[j] or q[j] >= upper[j] for j in free)
        last_q, last_kinematics = self._last
        while True:
            if it == 0 and last_q == q:
                # an attempt that starts where the last one ended (warm solves along a path): its
                # kinematics are known, the same bits
                O, Z, R, p, elbow_out = last_kinematics
            else:
                O, Z, R, p = frames(q)
                elbow_out = None
            ex, ey, ez = gx - p[0], gy - p[1], gz - p[2]
            rx, ry, rz, theta = _rotation_error(R, G)
            pos2 = ex * ex + ey * ey + ez * ez
            if has_elbow:
                if elbow_out is None:
                    elbow_out = elbow_terms(O)
                angle, offset, gS, gE, gW = elbow_out
                de = wrap_angle(elbow - angle)
                ee = offset * de
                merit = pos2 + theta * theta + ee * ee
                converged = pos2 <= tol_p2 and theta <= tol_o and -tol_e <= de <= tol_e
            else:
                merit = pos2 + theta * theta
                converged = pos2 <= tol_p2 and theta <= tol_o
            if converged or it >= max_iterations:
                break
            if merit < best_merit * progress:
                best_merit = merit
                since_best = 0
            else:
                since_best += 1
                if since_best >= patience:
                    break
            it += 1
            if has_elbow:
                cols = jacobian_elbow(O, Z, p, gS, gE, gW, offset)
                e = array((ex, ey, ez, rx, ry, rz, ee))
            else:
                cols = jacobian_all(O, Z, p)
                e = array((ex, ey, ez, rx, ry, rz))
            # k x m, built from one flat list: half the cost of numpy reading nested lists
            Jt = array(list(_chain(*(cols if all_free else [cols[j] for j in free])))).reshape(k, -1)
            lam2 = damping2 + gain * merit
            z = self.null_motion(q, free, merit) if use_null else None
            dq = step(Jt, e, z, lam2, merit)
            factor = (tuple(q), Jt, self._cholesky)
            if at_limit:
                # Joints at a limit that the step pushes further out: lock them, solve again.
                locked = [idx for idx, j in enumerate(free)
                          if (dq[idx] < 0.0 and q[j] <= lower[j]) or (dq[idx] > 0.0 and q[j] >= upper[j])]
                if locked and len(locked) < k:
                    factor = None
                    Jt[locked] = 0.0
                    if z is not None:
                        for idx in locked:
                            z[idx] = 0.0
                    dq = step(Jt, e, z, lam2, merit)
                    for idx in locked:
                        dq[idx] = 0.0
            peak = max(map(abs, dq))
            if peak > max_step:
                f = max_step / peak
                dq = [v * f for v in dq]
            if clamp:
                at_limit = False
                for j, d in zip(free, dq):
                    v = q[j] + d
                    if v <= lower[j]:
                        v = lower[j]
                        at_limit = True
                    elif v >= upper[j]:
                        v = upper[j]
                        at_limit = True
                    q[j] = v
            else:
                for j, d in zip(free, dq):
                    q[j] += d
        self._last = (list(q), (O, Z, R, p, elbow_out))
        if it and factor is not None and factor[2] is not None:
            self._factor = (factor[0], free, factor[1], factor[2])
        pos = math.sqrt(pos2)
        if has_elbow:
            return Attempt(q, converged, it, pos, theta, abs(de), offset, merit)
        return Attempt(q, converged, it, pos, theta, math.nan, math.nan, merit)

    def null_motion(self, q, free, merit):
        """The null-space joint motion ``z`` of a step at ``q`` (list, rad) with task error ``merit``: list or None.

        Gradient of ``w(q) = -1/2 sum max(0, |q - mid| - inner)^2``: pushes joints that are in the outer
        zone of their range back towards the middle, in proportion to the error up to ``null_fade``.
        None when every free joint is inside the zone.
        """
        middle, inner = self.middle, self.null_inner
        scale = math.sqrt(merit) / self.null_fade
        scale = self.null_gain * (scale if scale < 1.0 else 1.0)
        z = None
        for idx, j in enumerate(free):
            off = q[j] - middle[j]
            if off > inner[j]:
                if z is None:
                    z = [0.0] * len(free)
                z[idx] = scale * (inner[j] - off)
            elif off < -inner[j]:
                if z is None:
                    z = [0.0] * len(free)
                z[idx] = scale * (-inner[j] - off)
        return z

    def predicted_motion(self, q, dq, free):
        """The joint motion from ``q`` that a warm solve along a path starts with, for a predicted motion ``dq``.

        ``J^+ J dq + (I - J^+ J) z`` for the pose + elbow Jacobian ``J`` of the joints ``free`` at ``q``
        (lists, rad) and the null-space motion ``z`` (:meth:`null_motion`) for the task error ``J dq``:
        ``dq`` without its self-motion part, plus the self-motion that a Newton step from ``q`` towards the
        predicted pose would make. A solve started there leaves the redundant joints where a solve from
        ``q`` itself would (a prediction's own self-motion would carry on from sample to sample). The
        Jacobian is that of the last Newton step when it was taken within ``_FACTOR_REACH`` of ``q`` on the
        same joints (its Cholesky factor reused), else built at ``q``.

        Returns
        -------
        numpy.ndarray, shape (n,)
            rad; zero on the joints that are not free.
        """
        at, factor_free, Jt, c = self._factor
        if not (factor_free == free and max(abs(a - b) for a, b in zip(at, q)) <= _FACTOR_REACH):
            last_q, last_kinematics = self._last
            if last_q == q and last_kinematics[4] is not None:
                O, Z, _, p, (_, offset, gS, gE, gW) = last_kinematics
            else:
                O, Z, _, p = self.kernel.frames(q)
                _, offset, gS, gE, gW = self.kernel.elbow_terms(O)
            cols = self.kernel.jacobian_elbow(O, Z, p, gS, gE, gW, offset)
            Jt = _array(list(_chain(*[cols[j] for j in free]))).reshape(len(free), -1)  # k x 7
            A = _dot(Jt.T, Jt)
            A.flat[:: A.shape[0] + 1] += self.damping2
            c = _dpotrf(A)[0]
        task = _dot(_array([dq[j] for j in free]), Jt)  # J dq
        move = _dot(Jt, _dpotrs(c, task)[0])
        z = self.null_motion(q, free, float(_dot(task, task)))
        if z is not None:
            z = _array(z)
            move += z - _dot(Jt, _dpotrs(c, _dot(z, Jt))[0])
        out = np.zeros(self.n)
        out[free] = move
        return out

    def step(self, Jt, e, z, lam2, merit):
        """Damped least-squares step ``z + J^T (J J^T + lambda^2 I)^-1 (e - J z)`` (list).

        ``Jt`` is the transposed task Jacobian (k x m), ``e`` the task error,
        ``z`` the null-space joint motion (list or None).
        """
        m = Jt.shape[1]
        rhs = e - _dot(_array(z), Jt) if z is not None else e
        A = _dot(Jt.T, Jt)
        A.flat[:: m + 1] += lam2
        # A is symmetric positive definite when lam2 > 0: a Cholesky solve.
        c, x, info = _dposv(A, rhs)
        self._cholesky = c
        dq = _dot(Jt, x).tolist()
        # Singularity test (seed 000): the damping only shrinks the step, so |dq| <= |r| / sigma_min
        # for the right-hand side r (the task error e less J z); a step with |dq| > |r| / epsilon
        # therefore proves sigma_min < epsilon. Only then is sigma_min measured and the classic damped
        # least squares applied. Steps whose largest joint change is below singular_step are never
        # damped, so that the iteration still converges onto a solution near a singularity. A failed
        # factorisation (info > 0: J J^T + lambda^2 I singular) and NaN count as singular.
        if info or (not max(map(abs, dq)) <= self.singular_step
                    and not math.hypot(*dq) * self.singular_epsilon <= math.sqrt(float(_dot(rhs, rhs)))):
            A = _dot(Jt.T, Jt)
            # sigma_min^2: the smallest eigenvalue of the smaller Gram matrix (J J^T has m - k
            # zero eigenvalues when fewer joints than task rows are free)
            smin2 = max(float(np.linalg.eigvalsh(A if m <= Jt.shape[0] else _dot(Jt, Jt.T))[0]), 0.0)
            eps2 = self.singular_epsilon ** 2
            extra = self.singular_damping2 * (1.0 - smin2 / eps2) if smin2 < eps2 else 0.0
            A.flat[:: m + 1] += lam2 + extra + 1e-12
            dq = _dot(Jt, np.linalg.solve(A, rhs)).tolist()
            self._cholesky = None
        if z is not None:
            dq = [a + b for a, b in zip(dq, z)]
        return dq
