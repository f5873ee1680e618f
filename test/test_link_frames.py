"""The /tf link frames without ROS: URDF link names and joint origins, chain composition equal to the DH frames."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dexter_driver.servo.tf_publisher import frame_prefix
from dexter_model import RobotModel
from dexter_model.link_frames import LinkFrames
from dexter_model.urdf import build_urdf, dh_fixed_transform

MODEL = RobotModel.from_yaml("dexter")


def urdf_joints():
    """{child link: (parent link, 4x4 origin)} of every URDF joint."""
    root = ET.fromstring(build_urdf(MODEL))
    out = {}
    for joint in root.iter("joint"):
        origin = joint.find("origin")
        T = np.eye(4)
        T[:3, :3] = Rotation.from_euler("xyz", [float(v) for v in origin.get("rpy").split()]).as_matrix()
        T[:3, 3] = [float(v) for v in origin.get("xyz").split()]
        out[joint.find("child").get("link")] = (joint.find("parent").get("link"), T)
    return [link.get("name") for link in root.iter("link")], out


def matrix(translation, quaternion):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(quaternion).as_matrix()
    T[:3, 3] = translation
    return T


def test_frame_names_and_tree_are_the_urdf_links():
    frames = LinkFrames(MODEL)
    links, joints = urdf_joints()
    assert frames.links == links == ["base_link"] + [f"link{i}" for i in range(1, 9)] + ["ee_link"]
    for parent, child in zip(frames.parents, frames.children):
        assert joints[child][0] == parent
    assert joints[frames.fixed[1]][0] == frames.fixed[0] == "link8"


def test_each_joint_transform_is_the_urdf_origin_turned_by_the_joint():
    frames = LinkFrames(MODEL)
    _, joints = urdf_joints()
    q = np.radians([30.0, -20.0, 45.0, 10.0, -60.0, 25.0, 80.0, -100.0])
    for i, (translation, quaternion) in enumerate(frames.joint_transforms(q.tolist())):
        Rz = np.eye(4)
        Rz[:3, :3] = Rotation.from_euler("z", q[i]).as_matrix()
        # The URDF's rpy is written to 9 significant digits.
        np.testing.assert_allclose(matrix(translation, quaternion), joints[frames.children[i]][1] @ Rz, atol=1e-8)
    np.testing.assert_allclose(matrix(frames.fixed[2], frames.fixed[3]), joints["ee_link"][1], atol=1e-8)


def test_the_composed_frames_equal_the_model_frames():
    frames = LinkFrames(MODEL)
    rng = np.random.default_rng(7)
    for _ in range(100):
        q = rng.uniform(MODEL.limits.lower, MODEL.limits.upper)
        poses = frames.link_poses(q)
        dh = MODEL.frames(q)
        for i in range(MODEL.n):
            # link{i+1} is DH frame i turned by the joint; DH frame i+1 is fixed on it.
            np.testing.assert_allclose(poses[i + 1] @ dh_fixed_transform(MODEL, i), dh[i + 1], atol=1e-12)
        np.testing.assert_allclose(poses[-1], MODEL.fk(q), atol=1e-12)


@pytest.mark.parametrize("setting, namespace, prefix", [
    ("auto", "/dexter", ""),
    ("auto", "/dexter_left", "dexter_left/"),
    ("auto", "/lab/arm2", "lab/arm2/"),
    ("", "/dexter_left", ""),
    ("right_", "/dexter_right", "right_"),
])
def test_frame_prefix(setting, namespace, prefix):
    assert frame_prefix(setting, namespace) == prefix
