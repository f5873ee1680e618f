"""/tf, /tf_static and robot_description of the driver (what robot_state_publisher would publish).

- ``/tf``: the URDF's moving joints, parent link -> child link, from the
  measured (encoder) joint positions, every ``every``-th state publication of
  the servo loop (``tf_rate_hz``, 50 Hz of sim time by default), stamped like
  the joint_states sample they come from;
- ``/tf_static`` (transient local): the mount ``world -> base_link`` and the
  fixed joint ``link8 -> ee_link``;
- ``robot_description`` (std_msgs/String, transient local, depth 1, in the
  arm's namespace): the URDF, for RViz's RobotModel display and
  robot_state_publisher users.

Frame names are the URDF's link names with a prefix: ``frame_prefix:=auto``
(the default) gives none in the default namespace ``/dexter`` and
``<namespace>/`` in any other (``/dexter_left`` -> ``dexter_left/base_link``),
so that several arms on one ``/tf`` never share a frame; the world frame is
never prefixed (every arm hangs from it).
"""

import math

from geometry_msgs.msg import TransformStamped
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from dexter_common import topics
from dexter_common.conversions import ns_to_stamp
from dexter_model.link_frames import LinkFrames

#: The value of ``frame_prefix`` that derives the prefix from the namespace.
AUTO_PREFIX = "auto"
#: The namespace whose frames carry no prefix under ``auto``.
DEFAULT_NAMESPACE = "/dexter"


def frame_prefix(setting, namespace):
    """The prefix of every link frame: ``setting`` itself, or under ``auto`` none in ``/dexter`` and
    ``<namespace>/`` elsewhere (leading slash removed, as tf2 frame names have none)."""
    if setting != AUTO_PREFIX:
        return setting
    if namespace in (DEFAULT_NAMESPACE, "/"):
        return ""
    return namespace.strip("/") + "/"


def _transform(parent, child, translation, quaternion):
    t = TransformStamped()
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = translation
    (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
     t.transform.rotation.w) = quaternion
    return t


class TfPublisher:
    """Publishes the arm's frames; :meth:`maybe_publish` is called from the servo loop at every state.

    Parameters
    ----------
    node : rclpy.node.Node
        The driver node.
    model : dexter_model.RobotModel
        Robot.
    urdf : str
        The URDF text published on ``robot_description``.
    prefix : str
        Prefix of every link frame name.
    world_frame : str
        Parent of ``base_link`` on /tf_static.
    mount : tuple
        ``(x, y, z, yaw)`` of ``base_link`` in the world frame: m and rad.
    every : int
        Publish /tf at every ``every``-th state.
    stamp_ns : int
        Stamp of the static transforms (the driver's start), ns.
    """

    def __init__(self, node, model, urdf, prefix, world_frame, mount, every, stamp_ns=0):
        self.frames = LinkFrames(model)
        self.prefix = prefix
        self.every = max(1, int(every))
        self._countdown = 0
        links = [prefix + name for name in self.frames.links]
        self.base_frame = links[0]
        self.tf_pub = node.create_publisher(TFMessage, topics.TF, topics.TF_QOS)
        self.static_pub = node.create_publisher(TFMessage, topics.TF_STATIC, topics.LATCHED)
        self.description_pub = node.create_publisher(String, topics.ROBOT_DESCRIPTION, topics.LATCHED)
        zero = [0.0] * model.n
        self._msg = TFMessage(transforms=[_transform(prefix + p, prefix + c, *transform) for p, c, transform
                                          in zip(self.frames.parents, self.frames.children,
                                                 self.frames.joint_transforms(zero))])
        x, y, z, yaw = mount
        mount_tf = _transform(world_frame, self.base_frame, (x, y, z),
                              (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)))
        parent, child, translation, quaternion = self.frames.fixed
        ee_tf = _transform(prefix + parent, prefix + child, translation, quaternion)
        for t in (mount_tf, ee_tf):
            ns_to_stamp(stamp_ns, t.header.stamp)
        self.static_pub.publish(TFMessage(transforms=[mount_tf, ee_tf]))
        self.description_pub.publish(String(data=urdf))

    def restart(self):
        """Simulated time starts again: the next state's transforms go out, as at start-up."""
        self._countdown = 0

    def maybe_publish(self, stamp, position):
        """Count one state; at every ``every``-th, publish the joint transforms of ``position`` (list, rad)
        stamped ``stamp`` (builtin_interfaces/Time)."""
        if self._countdown > 0:
            self._countdown -= 1
            return
        self._countdown = self.every - 1
        self.publish(stamp, position)

    def publish(self, stamp, position):
        """Publish the joint transforms of ``position`` at once."""
        sec, nanosec = stamp.sec, stamp.nanosec
        for t, moves_origin, (translation, quaternion) in zip(self._msg.transforms, self.frames.prismatic,
                                                              self.frames.joint_transforms(position)):
            header_stamp = t.header.stamp
            header_stamp.sec, header_stamp.nanosec = sec, nanosec
            if moves_origin:  # a revolute joint's translation is its fixed origin, set once
                tr = t.transform.translation
                tr.x, tr.y, tr.z = translation
            rot = t.transform.rotation
            rot.x, rot.y, rot.z, rot.w = quaternion
        self.tf_pub.publish(self._msg)
