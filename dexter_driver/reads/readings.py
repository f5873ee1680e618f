"""The Dexter read services' answers, built from an encoder reading (no ROS).

Shared by the read-server process and the driver node's own read services,
so both answer exactly alike.
"""

import numpy as np


def fill_read_arm_q(model, time_s, position, response):
    """``read_arm_q``: joint angles in Dexter units (deg; mm for prismatic joints) of the encoder reading.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot model (unit conversion).
    time_s : float
        Simulated time of the reading, s.
    position : numpy.ndarray
        Measured joint positions, rad (m for prismatic joints).
    response : object
        ``ReadArmQ.Response`` to fill; returned.
    """
    response.q = (model.to_user(position) + 0.0).tolist()
    response.success = True
    response.message = f"encoder reading at t = {time_s:.3f} s"
    return response


def fill_read_arm_c(model, time_s, position, response):
    """``read_arm_c``: Z-Y-Z pose (mm, deg) and elbow angle (deg) of the encoder reading (FK of ``read_arm_q``)."""
    response.p = model.pose(position).tolist()
    response.elbow = float(np.degrees(model.elbow_angle(position)))
    response.success = True
    response.message = f"forward kinematics of the encoder reading at t = {time_s:.3f} s"
    return response


def fill_unavailable(response, reason):
    """A read that cannot be answered: ``success`` false, the reason, and NaN in every value field.

    NaN rather than zeros: a zero vector looks like a valid joint position.
    """
    for field in ("q", "p"):
        if hasattr(response, field):
            setattr(response, field, [float("nan")] * len(getattr(response, field)))
    if hasattr(response, "elbow"):
        response.elbow = float("nan")
    response.success = False
    response.message = reason
    return response
