"""Elbow angle of an anthropomorphic arm and its gradient.

Definition (fixed by the design): S, E, W are the shoulder, elbow and wrist
points. ``u = (W - S) / |W - S|``; ``v_e`` is ``E - S`` with its ``u``
component removed; ``v_ref`` is the base z axis with its ``u`` component
removed (the base x axis when ``u`` is within 1e-6 of vertical). The elbow
angle is ``atan2(u . (v_ref x v_e), v_ref . v_e)``.

With ``r = E - S`` and ``c`` the reference axis this reduces to
``atan2(r . (u x c), c . r - (u . c)(u . r))``, which is what is computed
here together with its analytic gradient.
"""

from dataclasses import dataclass

import numpy as np

_VERTICAL_EPS = 1e-6
_Z = np.array([0.0, 0.0, 1.0])
_X = np.array([1.0, 0.0, 0.0])


@dataclass(frozen=True)
class ElbowGeometry:
    """Elbow angle at one configuration.

    Attributes
    ----------
    angle : float
        Elbow angle, rad.
    offset : float
        ``|v_e|``, distance of the elbow from the shoulder-wrist line, in the
        unit of the input points. The angle is undefined when it is 0.
    grad_s, grad_e, grad_w : numpy.ndarray
        Gradient of the angle with respect to S, E and W (rad per unit length).
    """

    angle: float
    offset: float
    grad_s: np.ndarray
    grad_e: np.ndarray
    grad_w: np.ndarray


def reference_axis(u):
    """Reference axis for the elbow angle: base z, or base x when ``u`` is vertical."""
    return _X if np.hypot(u[0], u[1]) < _VERTICAL_EPS else _Z


def elbow_geometry(S, E, W):
    """Elbow angle and its gradient with respect to the three points.

    Parameters
    ----------
    S, E, W : array_like
        Shoulder, elbow and wrist positions, shape (3,), any length unit.

    Returns
    -------
    ElbowGeometry
        The angle (rad), the elbow offset and the gradients.
    """
    S = np.asarray(S, dtype=float)
    r = np.asarray(E, dtype=float) - S
    w = np.asarray(W, dtype=float) - S
    length = np.linalg.norm(w)
    u = w / length
    c = reference_axis(u)
    uc = u @ c
    ur = u @ r
    y = r @ np.cross(u, c)
    x = c @ r - uc * ur
    offset = np.linalg.norm(r - ur * u)
    angle = np.arctan2(y, x)

    denom = x * x + y * y
    dy_dr = np.cross(u, c)
    dx_dr = c - uc * u
    dy_du = np.cross(c, r)
    dx_du = -ur * c - uc * r
    if denom > 0.0:
        de_dr = (x * dy_dr - y * dx_dr) / denom
        de_du = (x * dy_du - y * dx_du) / denom
    else:
        de_dr = np.zeros(3)
        de_du = np.zeros(3)
    de_dw = (de_du - u * (u @ de_du)) / length
    return ElbowGeometry(
        angle=float(angle),
        offset=float(offset),
        grad_s=-de_dr - de_dw,
        grad_e=de_dr,
        grad_w=de_dw,
    )
