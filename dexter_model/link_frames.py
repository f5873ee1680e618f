"""The URDF link frames as parent -> child transforms of a joint vector, on plain floats (for /tf).

What robot_state_publisher would compute from :func:`dexter_model.urdf.build_urdf`:
one transform per moving joint, from its parent link to its child link
(``origin * Rz(q)``, or ``origin * Tz(q)`` for a prismatic joint), and the
fixed ``ee_fixed`` joint from the last link to ``ee_link``. The origins come
from the same functions the URDF is written from, so the frames line up with
RViz's RobotModel; composed along the chain they equal the DH frames of
:meth:`dexter_model.RobotModel.frames` (``link{i+1} = DH frame i * Rz(theta_i)``).

The per-joint work is one quaternion product with a rotation about z: a few
microseconds for the whole arm, cheap enough for the driver's servo thread.
"""

import math

import numpy as np

from .pose import matrix_to_quaternion
from .urdf import ee_origin, joint_origin, link_names


def _quaternion(T):
    """(x, y, z, w) of the rotation of a 4x4 transform, as floats."""
    return tuple(float(v) for v in matrix_to_quaternion(np.asarray(T)[:3, :3].tolist()))


class LinkFrames:
    """Joint transforms of one arm.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot.

    Attributes
    ----------
    links : list of str
        URDF link names, root first (``base_link``, ``link1`` .. ``link{n}``, ``ee_link``).
    parents, children : list of str
        Parent and child link of each moving joint, J0 first.
    """

    def __init__(self, model):
        self.n = model.n
        self.links = link_names(model)
        self.parents = self.links[:self.n]
        self.children = self.links[1:self.n + 1]
        self.prismatic = [bool(v) for v in model.prismatic]
        self._translation = []
        self._rotation = []
        self._axis = []
        for i in range(self.n):
            T = joint_origin(model, i)
            self._translation.append(tuple(float(v) for v in T[:3, 3]))
            self._rotation.append(_quaternion(T))
            self._axis.append(tuple(float(v) for v in T[:3, 2]))
        ee = ee_origin(model)
        #: ``(parent, child, translation, quaternion)`` of the fixed joint to ``ee_link``.
        self.fixed = (self.links[self.n], self.links[-1], tuple(float(v) for v in ee[:3, 3]), _quaternion(ee))

    def joint_transforms(self, q):
        """Parent -> child transform of every moving joint at ``q``.

        Parameters
        ----------
        q : sequence of float
            Joint vector, rad (m for prismatic joints).

        Returns
        -------
        list of tuple
            ``((tx, ty, tz), (qx, qy, qz, qw))`` per joint, J0 first: translation in m, unit quaternion.
        """
        out = []
        sin, cos = math.sin, math.cos
        for i in range(self.n):
            ax, ay, az, aw = self._rotation[i]
            if self.prismatic[i]:
                tx, ty, tz = self._translation[i]
                zx, zy, zz = self._axis[i]
                v = q[i]
                out.append(((tx + zx * v, ty + zy * v, tz + zz * v), (ax, ay, az, aw)))
                continue
            half = 0.5 * q[i]
            s, c = sin(half), cos(half)
            # origin quaternion times the rotation (0, 0, sin, cos) about the joint's z axis
            out.append((self._translation[i], (ax * c + ay * s, ay * c - ax * s, az * c + aw * s, aw * c - az * s)))
        return out

    def link_poses(self, q):
        """Pose of every link in ``base_link`` (4x4 each, same order as :attr:`links`), composed from the
        transforms above: the numpy form, for tests and tools."""
        poses = [np.eye(4)]
        for translation, quaternion in self.joint_transforms([float(v) for v in q]):
            poses.append(poses[-1] @ _matrix(translation, quaternion))
        poses.append(poses[-1] @ _matrix(self.fixed[2], self.fixed[3]))
        return poses


def _matrix(translation, quaternion):
    x, y, z, w = quaternion
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = translation
    return T
