"""Two complete suites on one ROS domain, in /dexter_left and /dexter_right (``--ros-args -r __ns:=...``):
they move at the same time without disturbing each other, and their /tf frames do not collide."""

import threading
import time

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from dexter_interfaces.srv import MoveArmQ, ReadArmC, ReadArmQ
from dexter_model import RobotModel
from fjt_client import TrajectoryClient, moveit_style_trajectory
from dexter_testing.client import wait_until
from dexter_testing.processes import NodeProcess

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
# As tf2's static listener: depth 100. Two drivers' latched samples reach one keep-last reader; with depth 1
# the second overwrote the first whenever it came before the executor took the first (on a loaded machine).
STATIC_LISTENER = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)


class Arm:
    """Driver, planner and controller of one arm in its own namespace (fast mode)."""

    def __init__(self, namespace, mount_y_m, driver_remaps=()):
        self.ns = namespace
        # Each fast-mode driver publishes a clock of its own: keep it in the arm's namespace.
        common = ["--ros-args", "-r", f"__ns:={namespace}"]
        driver_args = common + ["-r", "/clock:=clock"] + [a for rule in driver_remaps for a in ("-r", rule)]
        self.nodes = {
            "driver": NodeProcess("dexter_driver", {"mode": "fast", "fast_idle_rtf": 2.0, "mount_y_m": mount_y_m},
                                  extra_args=driver_args),
            "planner": NodeProcess("dexter_planner", extra_args=common),
            "controller": NodeProcess("dexter_controller", extra_args=common),
        }

    def wait_ready(self, client, read_service="read_arm_q"):
        client.call_until_answered(ReadArmQ, f"{self.ns}/{read_service}")
        wait_until(lambda: client.node.count_subscribers(f"{self.ns}/motion_request") > 0, 30, what="planner")
        wait_until(lambda: client.node.count_subscribers(f"{self.ns}/planned_trajectory") > 0, 30,
                   what="controller")

    def output(self):
        return "\n".join(f"--- {self.ns} {name}\n{node.output()}" for name, node in self.nodes.items())

    def stop(self):
        return {name: node.stop() for name, node in self.nodes.items()}


@pytest.fixture(scope="module")
def arms(ros):
    left = Arm("/dexter_left", 0.8, driver_remaps=["read_arm_c:=read_pose"])
    right = Arm("/dexter_right", -0.8)
    yield left, right
    codes = {**{f"left {k}": v for k, v in left.stop().items()}, **{f"right {k}": v for k, v in right.stop().items()}}
    assert set(codes.values()) == {0}, left.output() + right.output()


def test_two_namespaced_arms_move_at_once_without_disturbing_each_other(arms, client):
    left, right = arms
    left.wait_ready(client)
    right.wait_ready(client)
    left_states = client.collect(JointState, "/dexter_left/joint_states")
    right_states = client.collect(JointState, "/dexter_right/joint_states")
    q_right = np.radians(client.call(ReadArmQ, "/dexter_right/read_arm_q").q)
    right_goal = q_right + np.radians([-20.0, 0, 0, 0, 0, 0, 0, 0])
    fjt = TrajectoryClient(client, "/dexter_right/arm_controller/follow_joint_trajectory")
    left_goal = HOME_DEG + [20.0, 0, 0, 0, 0, 0, 0, 0]
    answers = {}

    def move_left():
        answers["left_start"] = time.monotonic()
        answers["left"] = client.call(MoveArmQ, "/dexter_left/move_arm_q",
                                      MoveArmQ.Request(q=left_goal.tolist(), velocity=1.0, wait=True), timeout=120)
        answers["left_end"] = time.monotonic()

    mover = threading.Thread(target=move_left)
    mover.start()
    right_run = fjt.send(fjt.goal(moveit_style_trajectory(MODEL.joint_names, q_right, right_goal, 2.0)))
    mover.join(120)
    right_run.wait()
    assert answers["left"].success, answers["left"].message
    assert right_run.status == GoalStatus.STATUS_SUCCEEDED, right_run.result.error_string
    np.testing.assert_allclose(client.call(ReadArmQ, "/dexter_left/read_arm_q").q, left_goal, atol=0.01)
    np.testing.assert_allclose(client.call(ReadArmQ, "/dexter_right/read_arm_q").q, np.degrees(right_goal),
                               atol=0.01)
    # The recorded states may lag the answers on a loaded machine: wait for both records to reach the goals.
    wait_until(lambda: abs(np.degrees(left_states[-1].position[0]) - left_goal[0]) < 0.01
               and abs(right_states[-1].position[0] - right_goal[0]) < np.radians(0.01), 30,
               what="the recorded joint_states reaching both goals")
    # Each arm only ever moved its own way: J0 up on the left, down on the right, the others still.
    left_q = np.degrees([m.position for m in left_states])
    right_q = np.degrees([m.position for m in right_states])
    assert left_q[:, 0].min() > HOME_DEG[0] - 0.05 and left_q[:, 0].max() > HOME_DEG[0] + 19.9
    assert right_q[:, 0].max() < HOME_DEG[0] + 0.05 and right_q[:, 0].min() < HOME_DEG[0] - 19.9
    for q in (left_q, right_q):
        assert np.abs(q[:, 1:] - HOME_DEG[1:]).max() < 0.5
    # The two motions ran at the same time (wall clock; each arm has its own sim time).
    assert len(left_states) > 100 and len(right_states) > 100
    assert right_run.sent_at < answers["left_end"] and answers["left_start"] < right_run.result_at


def test_each_arm_has_its_own_frames_and_the_read_server_takes_the_driver_remaps(arms, client):
    left, right = arms
    left.wait_ready(client)
    right.wait_ready(client)
    tf = client.collect(TFMessage, "/tf")
    static = []
    client.node.create_subscription(TFMessage, "/tf_static", static.append, STATIC_LISTENER)
    wait_until(lambda: len(static) >= 2 and len({m.transforms[0].child_frame_id for m in tf}) >= 2, 30,
               what="/tf and /tf_static of both arms")
    children = {t.child_frame_id for m in tf for t in m.transforms}
    assert {"dexter_left/link1", "dexter_right/link1", "dexter_left/link8", "dexter_right/link8"} <= children
    assert not any(c.startswith("link") for c in children)  # no unprefixed frame to collide
    mounts = {m.transforms[0].child_frame_id: m.transforms[0] for m in static}
    assert mounts["dexter_left/base_link"].header.frame_id == "world"
    assert mounts["dexter_left/base_link"].transform.translation.y == 0.8
    assert mounts["dexter_right/base_link"].transform.translation.y == -0.8
    # The left driver was started with -r read_arm_c:=read_pose: its read server serves that name.
    response = client.call_until_answered(ReadArmC, "/dexter_left/read_pose")
    assert response.success and len(response.p) == 6
    services = {name for name, _ in client.node.get_service_names_and_types()}
    assert "/dexter_left/read_pose" in services and "/dexter_left/read_arm_c" not in services
    assert "/dexter_right/read_arm_c" in services
