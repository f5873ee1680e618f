"""Control laws of the controller (pure numpy): feed-forward torques and the operational-space correction.

* ``pd_gravity`` -- PD (the driver's joint servo) plus gravity compensation
  ``g(q_ref)`` (seeds 001 and 004).
* ``computed_torque`` -- inverse dynamics ``B(q_ref) qdd_ref + n(q_ref, qd_ref)``
  as feed-forward (seeds 001 and 003).
* ``pid_only`` -- no feed-forward: the joint PID alone.

For Cartesian moves the reference is corrected on the measured end-effector
pose with the kinematic control law of seed 000,
``qd = J+ (xd_dot + K e) + (I - J+ J) qd0``: ``xd_dot`` is already in the
planned joint velocity and the null-space term in the plan, so the
correction adds ``J+ K e`` (damped pseudo-inverse) to the velocity reference
and ``J+ k_p e`` to the position reference.
"""

import math

import numpy as np

from dexter_model.kernel import FusedKernel
from dexter_model.pose import matrix_to_quaternion, wrap_angle

MODES = ("pd_gravity", "computed_torque", "pid_only")


def feedforward(mode, dynamics, q, qd, qdd):
    """Feed-forward torques (N m) for reference samples ``q, qd, qdd`` of shape (k, n)."""
    if mode == "pid_only":
        return np.zeros_like(q)
    if mode == "pd_gravity":
        return np.array([dynamics.gravity(qk) for qk in q])
    if mode == "computed_torque":
        return np.array([dynamics.inverse_dynamics(qk, vk, ak) for qk, vk, ak in zip(q, qd, qdd)])
    raise ValueError(f"unknown control mode '{mode}' (one of {', '.join(MODES)})")


def rotation_vector(M):
    """Rotation vector (rad) of the rotation matrix ``M`` (rows, plain floats), as scipy's ``as_rotvec``.

    On floats, as :func:`dexter_model.pose.matrix_to_quaternion`: scipy's ``Rotation`` costs some 50 us per
    matrix, the controller needs one per state of a Cartesian move.
    """
    x, y, z, w = matrix_to_quaternion(M)
    norm = math.sqrt(x * x + y * y + z * z)
    angle = 2.0 * math.atan2(norm, w)
    if angle <= 1e-3:  # scipy's series of angle / sin(angle / 2) below this
        angle2 = angle * angle
        scale = 2.0 + angle2 / 12.0 + 7.0 * angle2 * angle2 / 2880.0
    else:
        scale = angle / math.sin(angle / 2.0)
    return scale * x, scale * y, scale * z


class TaskKinematics:
    """The pose and elbow task of the arm (7 rows: m, rad as a rotation vector, rad) on the fused kernel.

    The same quantities as :meth:`RobotModel.fk`, :func:`~dexter_model.pose.rotation_error`,
    :meth:`RobotModel.jacobian` and :meth:`RobotModel.elbow` (tested against them), on plain floats:
    a few tens of us per state where the numpy model costs milliseconds.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot with elbow frames.
    """

    def __init__(self, model):
        self.n = model.n
        self.kernel = FusedKernel(model)

    def _pose(self, q):
        O, Z, R, p = self.kernel.frames(np.asarray(q, dtype=float).tolist())
        angle, offset, gS, gE, gW = self.kernel.elbow_terms(O)
        return O, Z, R, p, angle, (gS, gE, gW)

    def _error(self, desired, measured):
        _, _, Rd, pd, angle_d, _ = desired
        _, _, Rm, pm, angle_m, _ = measured
        # R_goal R^T with R given as its columns: element (i, j) = sum_k Rd[3k + i] Rm[3k + j].
        M = [[Rd[i] * Rm[j] + Rd[3 + i] * Rm[3 + j] + Rd[6 + i] * Rm[6 + j] for j in range(3)] for i in range(3)]
        e = np.empty(7)
        e[:3] = pd[0] - pm[0], pd[1] - pm[1], pd[2] - pm[2]
        e[3:6] = rotation_vector(M)
        e[6] = wrap_angle(angle_d - angle_m)
        return e

    def error(self, q_desired, q_measured):
        """Pose and elbow error (7,) of the measured configuration: m, rad (rotation vector), rad."""
        return self._error(self._pose(q_desired), self._pose(q_measured))

    def error_and_jacobian(self, q_desired, q_measured):
        """:meth:`error` and the task Jacobian (7 x n) at ``q_measured``: the end effector's geometric
        Jacobian and the elbow angle's gradient."""
        measured = self._pose(q_measured)
        O, Z, _, p, _, gradients = measured
        J = np.array(self.kernel.jacobian_elbow(O, Z, p, *gradients, 1.0)).T
        return self._error(self._pose(q_desired), measured), J


class OperationalSpaceCorrection:
    """Joint reference correction that pulls the measured pose and elbow onto the desired ones.

    The kinematic control law of seed 000 on the measured task error ``e``:
    the velocity reference gets ``J+ K e`` (``K`` in 1/s, the D channel of the
    servo) and the position reference ``J+ k_p e`` (dimensionless ``k_p``: a
    task-space stiffness added to the joint servo's). Neither has state, so
    the correction cannot wind up or leave an offset at the goal; both vanish
    when the measured pose is on the path.

    Parameters
    ----------
    task : TaskKinematics
        The arm's task kinematics (shared with the tracker's goal check).
    gain : float
        ``K``, 1/s.
    position_gain : float
        ``k_p``, dimensionless.
    damping : float
        Damping of the pseudo-inverse, in task units (m, rad).
    max_offset : float
        Bound on each joint's position correction, rad (the correction is a trim, not a planner).
    """

    def __init__(self, task, gain, position_gain, damping=1e-3, max_offset=math.radians(0.5)):
        self.task = task
        self.gain = float(gain)
        self.position_gain = float(position_gain)
        self.damping = float(damping) ** 2 * np.eye(7)
        self.max_offset = float(max_offset)

    def correct(self, q_desired, q_measured, free):
        """Position and velocity corrections (rad, rad/s; shape (n,)) on the ``free`` joints."""
        error, J = self.task.error_and_jacobian(q_desired, q_measured)
        J = J[:, free]
        dq = np.zeros(self.task.n)
        dq[free] = J.T @ np.linalg.solve(J @ J.T + self.damping, error)
        dq = np.clip(dq, -self.max_offset, self.max_offset)
        return self.position_gain * dq, self.gain * dq
