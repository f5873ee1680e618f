"""Straight-line Cartesian paths with axis-angle orientation (seed 000).

The end effector moves from pose ``(p0, R0)`` to ``(p1, R1)``:

- position on the segment: ``p(t) = p0 + s(t) (p1 - p0)``;
- orientation about one fixed axis: ``R(t) = R0 rot(u, s(t) theta)`` where
  ``rot(u, theta) = R0^T R1``;

both driven by the same quintic law ``s(t) = r(t / T)``. A sample also hands
out ``s`` and its time derivatives, so that callers can move any other channel
(elbow angle, J0 of ``move_arm_c7``) with the same law through
:meth:`CartesianSample.lerp`. Units: m, rad, s. Pure numpy plus
``scipy.spatial.transform.Rotation`` (robust matrix logarithm near pi).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .timing import (QUINTIC_PEAK_ACCELERATION, QUINTIC_PEAK_VELOCITY, checked_duration,
                     quintic_law)

__all__ = ["CartesianSample", "CartesianLine", "axis_angle_matrix"]

# input rotation matrices may carry this much non-orthonormality
_ORTHONORMAL_TOL = 1e-6


def _skew(u):
    return np.array([[0.0, -u[2], u[1]],
                     [u[2], 0.0, -u[0]],
                     [-u[1], u[0], 0.0]])


def axis_angle_matrix(axis, angles):
    """Rotation matrices ``rot(axis, angle)`` (Rodrigues formula).

    Parameters
    ----------
    axis : array_like, shape (3,)
        Unit rotation axis.
    angles : float or ndarray, shape (m,)
        Rotation angles [rad].

    Returns
    -------
    ndarray, shape (3, 3) or (m, 3, 3)
    """
    k = _skew(np.asarray(axis, dtype=float))
    angles = np.asarray(angles, dtype=float)
    s = np.sin(angles)[..., None, None]
    c = np.cos(angles)[..., None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


@dataclass(frozen=True)
class CartesianSample:
    """State of a :class:`CartesianLine` at one time (or at ``m`` times).

    Attributes
    ----------
    p : ndarray, shape (3,) or (m, 3)
        Position [m].
    R : ndarray, shape (3, 3) or (m, 3, 3)
        Orientation (rotation matrix, base frame).
    v : ndarray, shape (3,) or (m, 3)
        Linear velocity [m/s].
    w : ndarray, shape (3,) or (m, 3)
        Angular velocity in the base frame [rad/s].
    s, sd, sdd : float or ndarray, shape (m,)
        Path parameter in [0, 1] and its rates [1/s], [1/s^2].
    """

    p: np.ndarray
    R: np.ndarray
    v: np.ndarray
    w: np.ndarray
    s: float | np.ndarray
    sd: float | np.ndarray
    sdd: float | np.ndarray

    def lerp(self, a, b):
        """Move another channel from ``a`` to ``b`` with the path's law.

        Parameters
        ----------
        a, b : float or array_like
            Start and end values (e.g. elbow angle [rad]).

        Returns
        -------
        value, rate, accel
            ``a + s (b - a)``, ``sd (b - a)``, ``sdd (b - a)``; shape of ``a``
            (with a leading ``m`` axis for a multi-time sample).
        """
        a = np.asarray(a, dtype=float)
        d = np.asarray(b, dtype=float) - a
        return (a + np.multiply.outer(self.s, d), np.multiply.outer(self.sd, d),
                np.multiply.outer(self.sdd, d))


def _point(x, name):
    p = np.array(x, dtype=float)
    if p.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite, got {p}")
    return p


def _rotation(x, name):
    """Validate a rotation matrix and return its nearest proper rotation."""
    r = np.array(x, dtype=float)
    if r.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3), got {r.shape}")
    if not np.all(np.isfinite(r)):
        raise ValueError(f"{name} must be finite")
    err = np.max(np.abs(r.T @ r - np.eye(3)))
    if err > _ORTHONORMAL_TOL or np.linalg.det(r) <= 0.0:
        raise ValueError(
            f"{name} is not a rotation matrix (|R^T R - I| = {err:.3g}, "
            f"tolerance {_ORTHONORMAL_TOL}; det = {np.linalg.det(r):.6g})")
    # snap to SO(3) so that the interpolated matrices are orthonormal to
    # rounding, whatever small drift the caller's matrix had
    u, _, vt = np.linalg.svd(r)
    return u @ vt


def _limit(x, name, optional=False):
    if x is None and optional:
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {v}")
    return v


class CartesianLine:
    """Straight line with axis-angle orientation, quintic time law.

    Parameters
    ----------
    p0, p1 : array_like, shape (3,)
        Start and goal positions [m].
    R0, R1 : array_like, shape (3, 3)
        Start and goal orientations (rotation matrices, base frame).
    vmax_lin : float
        Peak linear speed [m/s], > 0.
    vmax_ang : float
        Peak angular speed [rad/s], > 0.
    amax_lin, amax_ang : float, optional
        Peak linear [m/s^2] and angular [rad/s^2] accelerations, > 0.
    duration : float, optional
        Duration [s]; defaults to the minimum that keeps the peaks of the
        quintic law (speed ``15/8 D / T``, acceleration ``10/sqrt(3) D / T^2``)
        within the limits for ``D = length`` and ``D = angle``; a shorter
        one raises ``ValueError``.

    Attributes
    ----------
    duration : float
        [s].
    min_duration : float
        Minimum duration allowed by the limits [s].
    length : float
        Distance ``|p1 - p0|`` [m].
    angle : float
        Rotation angle ``theta`` in [0, pi] [rad].
    axis : ndarray, shape (3,)
        Unit rotation axis ``u`` in the start frame (``R0^T R1 = rot(u,
        theta)``); ``[0, 0, 1]`` when there is no rotation. At ``theta = pi``
        either of the two opposite axes is returned.
    """

    def __init__(self, p0, R0, p1, R1, vmax_lin, vmax_ang, amax_lin=None,
                 amax_ang=None, duration=None):
        self.p0 = _point(p0, "p0")
        self.p1 = _point(p1, "p1")
        self.R0 = _rotation(R0, "R0")
        self.R1 = _rotation(R1, "R1")
        vmax_lin = _limit(vmax_lin, "vmax_lin")
        vmax_ang = _limit(vmax_ang, "vmax_ang")
        amax_lin = _limit(amax_lin, "amax_lin", optional=True)
        amax_ang = _limit(amax_ang, "amax_ang", optional=True)

        self.delta = self.p1 - self.p0
        self.length = float(np.linalg.norm(self.delta))
        # scipy goes through a quaternion (Shepperd's method): well conditioned
        # near theta = pi where the seed's (R - R^T) / (2 sin theta) is not
        rotvec = Rotation.from_matrix(self.R0.T @ self.R1).as_rotvec()
        self.angle = float(np.linalg.norm(rotvec))
        if self.angle > 0.0:
            self.axis = rotvec / self.angle
            self.axis /= np.linalg.norm(self.axis)
        else:
            self.axis = np.array([0.0, 0.0, 1.0])
        # the angular velocity direction is fixed in the base frame
        self._w_dir = self.R0 @ self.axis * self.angle
        # R(s) = R0 + sin(s theta) R0 K + (1 - cos(s theta)) R0 K^2 (Rodrigues, K = skew(axis)), as floats
        k = _skew(self.axis)
        self._rodrigues = tuple(tuple(float(v) for v in m.ravel()) for m in (self.R0, self.R0 @ k, self.R0 @ k @ k))
        self._p0_delta = tuple(zip(map(float, self.p0), map(float, self.delta)))

        terms = [QUINTIC_PEAK_VELOCITY * self.length / vmax_lin,
                 QUINTIC_PEAK_VELOCITY * self.angle / vmax_ang]
        if amax_lin is not None:
            terms.append(math.sqrt(QUINTIC_PEAK_ACCELERATION * self.length / amax_lin))
        if amax_ang is not None:
            terms.append(math.sqrt(QUINTIC_PEAK_ACCELERATION * self.angle / amax_ang))
        self.min_duration = max(terms)
        self.duration = checked_duration(duration, self.min_duration, "the speed/acceleration limits")

    def with_duration(self, duration):
        """The same line with another duration (s, at least :attr:`min_duration`; ``ValueError`` if shorter).

        Returns
        -------
        CartesianLine
            A copy; the geometry is not computed again.
        """
        line = copy.copy(self)
        line.duration = checked_duration(duration, self.min_duration, "the speed/acceleration limits")
        return line

    def _law(self, ts):
        """Path parameter and its time rates at times ``ts`` (shape (m,))."""
        T = self.duration
        if T == 0.0:
            s = (ts >= 0.0).astype(float)
            return s, np.zeros_like(ts), np.zeros_like(ts)
        # quintic_law clamps tau: at rest at p0/R0 before 0, at p1/R1 after T
        r, dr, ddr = quintic_law(ts / T)
        return r, dr / T, ddr / (T * T)

    def sample_many(self, ts):
        """Path state at several times.

        Parameters
        ----------
        ts : array_like, shape (m,)
            Times since the start [s]; clamped (rest at the ends).

        Returns
        -------
        CartesianSample
            With a leading axis of length ``m`` on every field.
        """
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        if ts.ndim != 1:
            raise ValueError(f"ts must be 1-D, got shape {ts.shape}")
        if not np.all(np.isfinite(ts)):
            raise ValueError("sample times must be finite")
        s, sd, sdd = self._law(ts)
        p = self.p0 + np.outer(s, self.delta)
        R = self.R0 @ axis_angle_matrix(self.axis, s * self.angle)
        v = np.outer(sd, self.delta)
        w = np.outer(sd, self._w_dir)
        return CartesianSample(p=p, R=R, v=v, w=w, s=s, sd=sd, sdd=sdd)

    def pose_at(self, s):
        """End-effector pose at path parameter ``s``.

        Parameters
        ----------
        s : float
            Path parameter in [0, 1] (0: start, 1: goal).

        Returns
        -------
        ndarray, shape (4, 4)
            Homogeneous transform [m].
        """
        s = float(s)
        if not (math.isfinite(s) and 0.0 <= s <= 1.0):
            raise ValueError(f"path parameter must be in [0, 1], got {s}")
        T = np.eye(4)
        T[:3, 3] = self.p0 + s * self.delta
        T[:3, :3] = self.R0 @ axis_angle_matrix(self.axis, s * self.angle)
        return T

    def pose_rows(self, s):
        """:meth:`pose_at` as nested lists of floats, for callers in a loop (a few us instead of tens).

        Parameters
        ----------
        s : float
            Path parameter in [0, 1] (not checked).

        Returns
        -------
        list of list of float
            The 4x4 homogeneous transform row by row [m].
        """
        a = s * self.angle
        sn, c1 = math.sin(a), 1.0 - math.cos(a)
        r = [a + sn * b + c1 * c for a, b, c in zip(*self._rodrigues)]
        (x0, dx), (y0, dy), (z0, dz) = self._p0_delta
        return [[r[0], r[1], r[2], x0 + s * dx], [r[3], r[4], r[5], y0 + s * dy], [r[6], r[7], r[8], z0 + s * dz],
                [0.0, 0.0, 0.0, 1.0]]

    def sample(self, t):
        """Path state at one time.

        Parameters
        ----------
        t : float
            Time since the start [s]; clamped (rest at the ends).

        Returns
        -------
        CartesianSample
            ``p`` (3,) [m], ``R`` (3, 3), ``v`` (3,) [m/s], ``w`` (3,)
            [rad/s], and scalars ``s``, ``sd``, ``sdd``.
        """
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"sample time must be finite, got {t}")
        b = self.sample_many(np.array([t]))
        return CartesianSample(p=b.p[0], R=b.R[0], v=b.v[0], w=b.w[0],
                               s=float(b.s[0]), sd=float(b.sd[0]),
                               sdd=float(b.sdd[0]))
