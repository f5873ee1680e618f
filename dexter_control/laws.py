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

from dexter_model.pose import rotation_error, wrap_angle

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


def task_error(model, q_desired, q_measured):
    """Pose and elbow error (7,) of the measured configuration: m, rad (rotation vector), rad."""
    T_d, T = model.fk(q_desired), model.fk(q_measured)
    e = np.empty(7)
    e[:3] = T_d[:3, 3] - T[:3, 3]
    e[3:6] = rotation_error(T_d[:3, :3], T[:3, :3])
    delta = model.elbow_angle(q_desired) - model.elbow_angle(q_measured)
    e[6] = wrap_angle(delta)
    return e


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
    model : dexter_model.RobotModel
        Robot.
    gain : float
        ``K``, 1/s.
    position_gain : float
        ``k_p``, dimensionless.
    damping : float
        Damping of the pseudo-inverse, in task units (m, rad).
    max_offset : float
        Bound on each joint's position correction, rad (the correction is a trim, not a planner).
    """

    def __init__(self, model, gain, position_gain, damping=1e-3, max_offset=math.radians(0.5)):
        self.model = model
        self.gain = float(gain)
        self.position_gain = float(position_gain)
        self.damping2 = float(damping) ** 2
        self.max_offset = float(max_offset)

    def correct(self, q_desired, q_measured, free):
        """Position and velocity corrections (rad, rad/s; shape (n,)) on the ``free`` joints."""
        error = task_error(self.model, q_desired, q_measured)
        frames = self.model.frames(q_measured)
        J = np.empty((7, self.model.n))
        J[:6] = self.model.jacobian(q_measured, frames)
        J[6] = self.model.elbow(q_measured, frames)[1]
        J = J[:, free]
        dq = np.zeros(self.model.n)
        dq[free] = J.T @ np.linalg.solve(J @ J.T + self.damping2 * np.eye(7), error)
        dq = np.clip(dq, -self.max_offset, self.max_offset)
        return self.position_gain * dq, self.gain * dq
