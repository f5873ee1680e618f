"""Serial-chain robot model built from a Denavit-Hartenberg table.

Pure numpy. Internal units are SI: metres, radians (prismatic joints in
metres). Conversions to the Dexter units (mm, degrees) happen at the edges.
"""

from dataclasses import dataclass

import numpy as np

from .config import load_config
from .elbow import elbow_geometry
from .pose import transform_to_pose

#: Gravity, m/s^2, when a configuration names none (``gravity_m_s2``).
DEFAULT_GRAVITY_M_S2 = 9.81
REVOLUTE = "revolute"
PRISMATIC = "prismatic"


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in SI units (rad or m; per second and per second^2)."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    effort: np.ndarray


def _transform_from_config(entry):
    """4x4 transform from a ``{translation_mm, rotation_matrix}`` config entry."""
    T = np.eye(4)
    if entry:
        T[:3, 3] = np.asarray(entry.get("translation_mm", [0.0, 0.0, 0.0]), dtype=float) / 1000.0
        if "rotation_matrix" in entry:
            T[:3, :3] = np.asarray(entry["rotation_matrix"], dtype=float)
    return T


def _per_joint(values, n, name, default=None):
    """Array of one value per joint from a config list (or a default)."""
    if values is None:
        if default is None:
            raise KeyError(f"configuration lacks '{name}'")
        return np.full(n, float(default))
    array = np.asarray(values, dtype=float)
    if array.shape != (n,):
        raise ValueError(f"'{name}' needs {n} values, got {array.size}")
    return array


class RobotModel:
    """Kinematic model of a serial arm from standard DH parameters.

    ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; for a revolute joint the
    joint variable adds to ``theta_i``, for a prismatic one to ``d_i``.

    Parameters
    ----------
    config : dict
        Parsed robot configuration (see ``config/dexter.yaml``).
    """

    def __init__(self, config):
        self.config = config
        joints = config["joints"]
        self.name = config.get("name", "robot")
        self.n = len(joints)
        self.joint_names = [j["name"] for j in joints]
        self.prismatic = np.array([j.get("type", REVOLUTE) == PRISMATIC for j in joints])
        self.a = np.array([j["a_mm"] for j in joints], dtype=float) / 1000.0
        self.d = np.array([j["d_mm"] for j in joints], dtype=float) / 1000.0
        self.alpha = np.radians([j["alpha_deg"] for j in joints])
        self.theta_offset = np.radians([j.get("theta_offset_deg", 0.0) for j in joints])
        self._ca = np.cos(self.alpha)
        self._sa = np.sin(self.alpha)
        self.base = _transform_from_config(config.get("base"))
        self.tool = _transform_from_config(config.get("tool"))
        self.limits = self._limits(config, joints)
        elbow = config.get("elbow", {})
        self.elbow_frames = (
            (elbow["shoulder_frame"], elbow["elbow_frame"], elbow["wrist_frame"]) if elbow else None
        )
        self.home = self.from_user(config["home"]) if "home" in config else np.zeros(self.n)
        #: Magnitude of gravity along -z of the world (the base z axis points up), m/s^2.
        self.gravity = float(config.get("gravity_m_s2", DEFAULT_GRAVITY_M_S2))

    @classmethod
    def from_yaml(cls, name_or_path="dexter"):
        """Build the model from an installed configuration name or a YAML path."""
        return cls(load_config(name_or_path))

    def _limits(self, config, joints):
        lower, upper = [], []
        for j in joints:
            if j.get("type", REVOLUTE) == PRISMATIC:
                lo, hi = np.asarray(j["limits_mm"], dtype=float) / 1000.0
            else:
                lo, hi = np.radians(j["limits_deg"])
            lower.append(lo)
            upper.append(hi)
        scale = np.where(self.prismatic, 1.0 / 1000.0, np.pi / 180.0)
        limits = config.get("limits", {})
        velocity = _per_joint(limits.get("max_velocity"), self.n, "limits.max_velocity", np.inf)
        acceleration = _per_joint(
            limits.get("max_acceleration"), self.n, "limits.max_acceleration", np.inf
        )
        effort = _per_joint(limits.get("max_effort_nm"), self.n, "limits.max_effort_nm", np.inf)
        return JointLimits(
            lower=np.array(lower),
            upper=np.array(upper),
            velocity=velocity * scale,
            acceleration=acceleration * scale,
            effort=effort,
        )

    # --- unit conversion -------------------------------------------------

    def to_user(self, q):
        """Joint vector in user units: degrees (revolute) and mm (prismatic)."""
        return np.where(self.prismatic, np.asarray(q, dtype=float) * 1000.0, np.degrees(q))

    def from_user(self, q_user):
        """Joint vector in SI from user units (degrees, mm)."""
        q_user = np.asarray(q_user, dtype=float)
        return np.where(self.prismatic, q_user / 1000.0, np.radians(q_user))

    # --- kinematics ------------------------------------------------------

    def link_transforms(self, q):
        """DH transforms ``A_1 .. A_n``, shape (n, 4, 4)."""
        q = np.asarray(q, dtype=float)
        theta = self.theta_offset + np.where(self.prismatic, 0.0, q)
        d = self.d + np.where(self.prismatic, q, 0.0)
        ct, st = np.cos(theta), np.sin(theta)
        A = np.zeros((self.n, 4, 4))
        A[:, 0, 0] = ct
        A[:, 0, 1] = -st * self._ca
        A[:, 0, 2] = st * self._sa
        A[:, 0, 3] = self.a * ct
        A[:, 1, 0] = st
        A[:, 1, 1] = ct * self._ca
        A[:, 1, 2] = -ct * self._sa
        A[:, 1, 3] = self.a * st
        A[:, 2, 1] = self._sa
        A[:, 2, 2] = self._ca
        A[:, 2, 3] = d
        A[:, 3, 3] = 1.0
        return A

    def frames(self, q):
        """Poses of DH frames 0..n in the base frame (tool not applied).

        Parameters
        ----------
        q : array_like
            Joint vector, rad (m for prismatic joints).

        Returns
        -------
        numpy.ndarray
            Shape (n + 1, 4, 4), translations in metres.
        """
        A = self.link_transforms(q)
        T = np.empty((self.n + 1, 4, 4))
        T[0] = self.base
        for i in range(self.n):
            T[i + 1] = T[i] @ A[i]
        return T

    def fk(self, q):
        """End-effector transform (DH frame n times the tool), metres."""
        return self.frames(q)[-1] @ self.tool

    def jacobian(self, q, frames=None):
        """Geometric Jacobian of the end effector in the base frame.

        Parameters
        ----------
        q : array_like
            Joint vector, rad (m for prismatic joints).
        frames : numpy.ndarray, optional
            Output of :meth:`frames` for ``q``, to avoid recomputing it.

        Returns
        -------
        numpy.ndarray
            Shape (6, n): rows 0-2 linear velocity (m/s), rows 3-5 angular
            velocity (rad/s) per unit joint rate.
        """
        if frames is None:
            frames = self.frames(q)
        p_end = (frames[-1] @ self.tool)[:3, 3]
        return self.point_jacobian(frames, p_end, self.n, angular=True)

    def point_jacobian(self, frames, point, upto, angular=False):
        """Jacobian of a point rigidly attached to frame ``upto``.

        Parameters
        ----------
        frames : numpy.ndarray
            Output of :meth:`frames`.
        point : array_like
            The point in the base frame, metres.
        upto : int
            Index of the DH frame the point moves with; joints beyond it do
            not move it.
        angular : bool
            Also return the angular rows.

        Returns
        -------
        numpy.ndarray
            Shape (3, n), or (6, n) with ``angular``.
        """
        z = frames[:-1, :3, 2]
        origins = frames[:-1, :3, 3]
        linear = np.where(self.prismatic[:, None], z, np.cross(z, point - origins))
        rows = 6 if angular else 3
        J = np.zeros((rows, self.n))
        J[:3, :upto] = linear[:upto].T
        if angular:
            J[3:, :upto] = np.where(self.prismatic[:upto, None], 0.0, z[:upto]).T
        return J

    def elbow(self, q, frames=None):
        """Elbow angle (rad) and its gradient with respect to the joints.

        Returns
        -------
        tuple
            ``(angle, gradient, offset)``: rad, rad per joint unit (shape (n,))
            and ``|v_e|`` in metres (the angle is ill-conditioned when small).
        """
        if self.elbow_frames is None:
            raise ValueError(f"robot '{self.name}' defines no elbow frames")
        if frames is None:
            frames = self.frames(q)
        s, e, w = self.elbow_frames
        S, E, W = frames[s, :3, 3], frames[e, :3, 3], frames[w, :3, 3]
        geo = elbow_geometry(S, E, W)
        grad = (
            geo.grad_s @ self.point_jacobian(frames, S, s)
            + geo.grad_e @ self.point_jacobian(frames, E, e)
            + geo.grad_w @ self.point_jacobian(frames, W, w)
        )
        return geo.angle, grad, geo.offset

    def elbow_angle(self, q):
        """Elbow angle, rad."""
        return self.elbow(q)[0]

    def manipulability(self, q, rows=None, joints=None):
        """Yoshikawa manipulability ``sqrt(det(J J^T))``.

        Parameters
        ----------
        q : array_like
            Joint vector.
        rows, joints : sequence of int, optional
            Task rows (0-2 linear, 3-5 angular) and joint columns to keep,
            e.g. the planar position part of a SCARA: ``rows=[0, 1]``,
            ``joints=[0, 1]``. Default: the full 6 x n Jacobian.

        Returns
        -------
        float
            The manipulability (units of the selected Jacobian).
        """
        J = self.jacobian(q)
        if rows is not None:
            J = J[list(rows)]
        if joints is not None:
            J = J[:, list(joints)]
        return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))

    # --- Dexter-unit helpers ----------------------------------------------

    def pose(self, q):
        """Dexter pose ``[x y z phi theta psi]`` (mm, deg) of the end effector."""
        return transform_to_pose(self.fk(q))

    def within_limits(self, q, tol=0.0):
        """True when every joint is within its position limits (plus ``tol``)."""
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.limits.lower - tol) and np.all(q <= self.limits.upper + tol))

    def limit_violations(self, q):
        """Human-readable list of the joints outside their limits (user units)."""
        q = np.asarray(q, dtype=float)
        unit = np.where(self.prismatic, "mm", "deg")
        lo, hi, qu = self.to_user(self.limits.lower), self.to_user(self.limits.upper), self.to_user(q)
        return [
            f"{self.joint_names[i]} = {qu[i]:.3f} {unit[i]} outside [{lo[i]:.1f}, {hi[i]:.1f}] {unit[i]}"
            for i in range(self.n)
            if not lo[i] <= qu[i] <= hi[i]
        ]
