"""/tf, /tf_static and robot_description of the driver, received through ROS while the arm moves."""

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from dexter_model import RobotModel
from dexter_model.link_frames import LinkFrames
from dexter_model.urdf import build_urdf
from dexter_testing.client import stamp_ns, stamp_s, wait_until
from dexter_testing.suite import home_arm, wait_ready
from dexter_testing.suite import move_arm_q as move_q


def go_home(client):
    home_arm(client, HOME_DEG)

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture
def ready(suite, client):
    wait_ready(client)
    return client


def as_matrix(transform):
    t, r = transform.translation, transform.rotation
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat([r.x, r.y, r.z, r.w]).as_matrix()
    T[:3, 3] = [t.x, t.y, t.z]
    return T


def z_rotation(angle):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("z", angle).as_matrix()
    return T


def compose(transforms, root="base_link"):
    """Pose of every child frame in ``root`` from parent -> child transforms."""
    by_child = {t.child_frame_id: t for t in transforms}
    poses = {root: np.eye(4)}

    def pose(frame):
        if frame not in poses:
            t = by_child[frame]
            poses[frame] = pose(t.header.frame_id) @ as_matrix(t.transform)
        return poses[frame]

    return {frame: pose(frame) for frame in by_child}


def test_tf_frames_equal_the_model_fk_of_the_joint_states(ready):
    states = ready.collect(JointState, "/dexter/joint_states")
    tf = ready.collect(TFMessage, "/tf")
    static = []
    ready.node.create_subscription(TFMessage, "/tf_static", static.append, LATCHED)
    assert move_q(ready, HOME_DEG + [25.0, -15.0, 20.0, 10.0, -25.0, 20.0, -30.0, 40.0], wait=False).success

    def pairs():
        """(tf message, joint_states positions of the same stamp), for every /tf message received so far."""
        by_stamp = {stamp_ns(m): np.array(m.position) for m in list(states)}
        found = [(m, by_stamp.get(stamp_ns(m.transforms[0]))) for m in list(tf)]
        return [(m, q) for m, q in found if q is not None]

    def enough(found):
        return len(found) > 50 and sum(not np.allclose(q, MODEL.home, atol=1e-3) for _, q in found) > 20

    # Waited for in matched pairs, not in /tf messages: on a loaded machine this client takes joint_states
    # (250 Hz) later than /tf and can miss some of them (the publisher keeps the newest 10, topics.STREAM_DEPTH).
    wait_until(lambda: static and enough(pairs()), 60, what="/tf with joint_states of the same stamps, and /tf_static")
    received = list(tf)
    found = pairs()
    frames = LinkFrames(MODEL)
    ee = static[0].transforms[1]
    assert (ee.header.frame_id, ee.child_frame_id) == ("link8", "ee_link")
    for message in received:
        assert [t.child_frame_id for t in message.transforms] == frames.children
    for message, q in found:
        poses = compose(list(message.transforms) + [ee])
        dh = MODEL.frames(q)
        # link{i+1} has the origin of DH frame i (the joint axis) and the orientation turned by the joint.
        for i in range(MODEL.n):
            turned = dh[i] @ z_rotation(MODEL.theta_offset[i] + q[i])
            np.testing.assert_allclose(poses[f"link{i + 1}"][:3, 3], turned[:3, 3], atol=1e-9)
            np.testing.assert_allclose(poses[f"link{i + 1}"][:3, :3], turned[:3, :3], atol=1e-9)
        np.testing.assert_allclose(poses["ee_link"][:3, 3], MODEL.fk(q)[:3, 3], atol=1e-9)
        np.testing.assert_allclose(poses["ee_link"][:3, :3], MODEL.fk(q)[:3, :3], atol=1e-9)
    assert enough(found)
    stamps = np.array([stamp_s(m.transforms[0].header) for m in received])
    # 50 Hz of sim time (every 5th joint_states sample).
    np.testing.assert_allclose(np.diff(stamps), 0.02, atol=1e-9)
    wait_until(lambda: not move_q(ready, HOME_DEG).message.startswith("busy"), 60, what="the move to end")
    go_home(ready)


def test_late_subscribers_get_the_mount_and_the_robot_description(ready):
    received, description = [], []
    ready.node.create_subscription(TFMessage, "/tf_static", received.append, LATCHED)
    ready.node.create_subscription(String, "/dexter/robot_description", description.append, LATCHED)
    wait_until(lambda: received and description, 30, what="/tf_static and robot_description")
    mount, ee = received[0].transforms
    assert (mount.header.frame_id, mount.child_frame_id) == ("world", "base_link")
    t = mount.transform.translation
    assert (t.x, t.y, t.z) == (0.0, 0.0, MODEL.config["mount_height_mm"] / 1000.0)
    assert mount.transform.rotation.w == 1.0
    assert description[0].data == build_urdf(MODEL)
    (info,) = ready.node.get_publishers_info_by_topic("/dexter/robot_description")
    # (discovery reports durability and reliability; a writer's history depth is not sent)
    assert info.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
