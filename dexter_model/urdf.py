"""URDF of the arm generated from the robot configuration (DH table + mass properties).

Link frames. URDF link ``link{i}`` (i = 1..n) is attached to the body that
joint ``i`` moves, with its frame placed at DH frame ``i-1`` turned by the
joint (``Rz(theta_i)``, or ``Tz(q_i)`` for a prismatic joint). Its joint axis
is then its own z axis through its own origin, which is what URDF needs. DH
frame ``i`` is fixed on that link at ``Tz(d_i) Tx(a_i) Rx(alpha_i)``; the
end-effector link ``ee_link`` is DH frame ``n`` times the configured tool.
"""

import os
import tempfile
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

# Colours of the rendered arm (RGBA): joint housings and links.
_HOUSING_RGBA = "0.15 0.15 0.18 1"
_LINK_RGBA = "0.85 0.55 0.15 1"
_BASE_RGBA = "0.3 0.3 0.35 1"
_MIN_SEGMENT_M = 1e-6
#: Names of the root link and of the end-effector link.
BASE_LINK = "base_link"
EE_LINK = "ee_link"


def link_names(model):
    """Names of the URDF links, root first: ``base_link``, ``link1`` .. ``link{n}``, ``ee_link``."""
    return [BASE_LINK] + [f"link{i + 1}" for i in range(model.n)] + [EE_LINK]


def joint_origin(model, i):
    """Origin of joint ``i`` (0-based) in its parent link's frame, 4x4: the fixed part of DH row ``i-1``
    (the base transform for the first joint) and the joint's zero offset (``Rz(theta_offset)``, or
    ``Tz(d)`` for a prismatic joint)."""
    parent_fixed = model.base if i == 0 else dh_fixed_transform(model, i - 1)
    offset = np.eye(4)
    offset[:3, :3] = Rotation.from_euler("z", model.theta_offset[i]).as_matrix()
    if model.prismatic[i]:
        offset[2, 3] = model.d[i]
    return parent_fixed @ offset


def ee_origin(model):
    """Origin of ``ee_link`` in the last link's frame, 4x4: DH row n's fixed part times the tool."""
    return dh_fixed_transform(model, model.n - 1) @ model.tool


def dh_fixed_transform(model, i):
    """Transform from link ``i+1``'s URDF frame to DH frame ``i+1``: Tz(d) Tx(a) Rx(alpha)."""
    T = np.eye(4)
    ca, sa = np.cos(model.alpha[i]), np.sin(model.alpha[i])
    T[:3, :3] = [[1, 0, 0], [0, ca, -sa], [0, sa, ca]]
    T[:3, 3] = [model.a[i], 0.0, 0.0 if model.prismatic[i] else model.d[i]]
    return T


def _origin(T):
    xyz = " ".join(f"{v:.9g}" for v in T[:3, 3])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gimbal lock is harmless here: any valid rpy will do
        rpy = " ".join(f"{v:.9g}" for v in Rotation.from_matrix(T[:3, :3]).as_euler("xyz"))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _cylinder_between(p0, p1, radius):
    """Origin and geometry of a cylinder from p0 to p1 (both in the link frame)."""
    axis = np.asarray(p1, dtype=float) - np.asarray(p0, dtype=float)
    length = float(np.linalg.norm(axis))
    T = np.eye(4)
    T[:3, 3] = (np.asarray(p0) + np.asarray(p1)) / 2.0
    rot, _ = Rotation.align_vectors([axis / length], [[0.0, 0.0, 1.0]])
    T[:3, :3] = rot.as_matrix()
    return _origin(T), f'<cylinder radius="{radius:.6g}" length="{length:.6g}"/>'


def _shape(origin, geometry, rgba, name):
    return (
        f'<visual>{origin}<geometry>{geometry}</geometry><material name="{name}"><color rgba="{rgba}"/></material></visual>'
        f"<collision>{origin}<geometry>{geometry}</geometry></collision>"
    )


def _link_shapes(model, i, radius):
    """Housing around joint i's axis plus the d and a segments of DH row i."""
    d = 0.0 if model.prismatic[i] else model.d[i]
    housing = _cylinder_between([0, 0, -radius], [0, 0, radius], radius)
    shapes = [_shape(*housing, _HOUSING_RGBA, "housing")]
    corner = np.array([0.0, 0.0, d])
    tip = np.array([model.a[i], 0.0, d])
    for p0, p1 in (([0.0, 0.0, 0.0], corner), (corner, tip)):
        if np.linalg.norm(np.subtract(p1, p0)) > _MIN_SEGMENT_M:
            shapes.append(_shape(*_cylinder_between(p0, p1, 0.7 * radius), _LINK_RGBA, "link"))
    return "".join(shapes)


def _inertial(mass, com, inertia, frame):
    """Inertial block; ``com`` and ``inertia`` are given in DH frame ``frame`` (4x4 in the link frame)."""
    T = frame.copy()
    T[:3, 3] = frame[:3, :3] @ com + frame[:3, 3]
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return (
        f'<inertial>{_origin(T)}<mass value="{mass:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" iyy="{iyy:.9g}" izz="{izz:.9g}" ixy="{ixy:.9g}" ixz="{ixz:.9g}" iyz="{iyz:.9g}"/></inertial>'
    )


def build_urdf(model, payload=False):
    """URDF text of the arm.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Model built from a configuration with ``links`` mass properties.
    payload : bool
        Add the configured payload (``payload.mass_kg``) to the end-effector link.

    Returns
    -------
    str
        The URDF document. Lengths in metres, masses in kg, inertias in kg m^2.
    """
    config = model.config
    links = config["links"]
    limits = model.limits
    names = link_names(model)
    parts = [f'<?xml version="1.0"?><robot name="{model.name}">']
    base_mass = float(config.get("base_mass_kg", 1.0))
    base_shape = _cylinder_between([0, 0, -0.12], [0, 0, 0.0], 0.12)
    parts.append(
        f'<link name="{names[0]}">{_inertial(base_mass, np.zeros(3), [0.05, 0.05, 0.05, 0, 0, 0], np.eye(4))}'
        f'{_shape(*base_shape, _BASE_RGBA, "base")}</link>'
    )
    parent = names[0]
    for i in range(model.n):
        link = links[i]
        radius = float(link.get("radius_mm", 40.0)) / 1000.0
        fixed = dh_fixed_transform(model, i)
        inertial = _inertial(
            float(link["mass_kg"]), np.asarray(link["com_mm"], dtype=float) / 1000.0, link["inertia_kgm2"], fixed
        )
        parts.append(f'<link name="{names[i + 1]}">{inertial}{_link_shapes(model, i, radius)}</link>')
        kind = "prismatic" if model.prismatic[i] else "revolute"
        parts.append(
            f'<joint name="{model.joint_names[i]}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{names[i + 1]}"/>'
            f'{_origin(joint_origin(model, i))}<axis xyz="0 0 1"/>'
            f'<limit lower="{limits.lower[i]:.9g}" upper="{limits.upper[i]:.9g}" '
            f'effort="{limits.effort[i]:.9g}" velocity="{limits.velocity[i]:.9g}"/>'
            f'<dynamics damping="0" friction="0"/></joint>'
        )
        parent = names[i + 1]
    ee_inertial = ""
    if payload:
        spec = config["payload"]
        mass = float(spec["mass_kg"])
        r = float(spec.get("radius_mm", 40.0)) / 1000.0
        solid = 0.4 * mass * r * r
        ee_inertial = _inertial(
            mass, np.asarray(spec["com_mm"], dtype=float) / 1000.0, [solid, solid, solid, 0, 0, 0], np.eye(4)
        )
        sphere = np.eye(4)
        sphere[:3, 3] = np.asarray(spec["com_mm"], dtype=float) / 1000.0
        ee_inertial += _shape(_origin(sphere), f'<sphere radius="{r:.6g}"/>', _HOUSING_RGBA, "payload")
    else:
        # A massless link is welded to its parent by PyBullet; give it a token mass.
        ee_inertial = _inertial(1e-4, np.zeros(3), [1e-8, 1e-8, 1e-8, 0, 0, 0], np.eye(4))
    parts.append(f'<link name="{names[-1]}">{ee_inertial}</link>')
    parts.append(
        f'<joint name="ee_fixed" type="fixed"><parent link="{parent}"/><child link="{names[-1]}"/>'
        f"{_origin(ee_origin(model))}</joint>"
    )
    parts.append("</robot>")
    return "\n".join(parts)


def load_into_pybullet(pybullet, client, urdf, base_position):
    """Load URDF text into a PyBullet world as a fixed-base body; returns the body id.

    The inertias are taken from the URDF (PyBullet would otherwise derive them
    from the collision shapes) and the link order is kept, so that link ``j``
    is moved by joint ``j``.
    """
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as handle:
        handle.write(urdf)
        path = handle.name
    try:
        return pybullet.loadURDF(
            path,
            basePosition=list(base_position),
            useFixedBase=True,
            flags=pybullet.URDF_USE_INERTIA_FROM_FILE | pybullet.URDF_MAINTAIN_LINK_ORDER,
            physicsClientId=client,
        )
    finally:
        os.unlink(path)
