"""tf2_msgs and control_msgs on the wire: a TFMessage from another process, and a
FollowJointTrajectory goal through rclpy's action server and client.

The hash each endpoint advertises in discovery comes from the C type support, the one a real
peer compares with its own; it must be the Jazzy value (see test_interface_hashes.py).
"""

import subprocess
import sys
import textwrap
import threading

from dexter_testing.client import wait_until
from jazzy_type_hashes import EXPECTED

# A peer process: publishes one TFMessage (transient local, so a late subscriber still gets it)
# and stays until its stdin closes, or 120 s at most.
PEER = textwrap.dedent("""
    import select, sys
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage

    rclpy.init()
    node = rclpy.create_node("tf_peer")
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(TFMessage, sys.argv[1], qos)
    t = TransformStamped()
    t.header.frame_id = "world"
    t.header.stamp.sec = 12
    t.header.stamp.nanosec = 345
    t.child_frame_id = "base_link"
    t.transform.translation.x = 0.25
    t.transform.translation.z = 1.2
    t.transform.rotation.z = 0.6
    t.transform.rotation.w = 0.8
    pub.publish(TFMessage(transforms=[t]))
    print("published", flush=True)
    select.select([sys.stdin], [], [], 120.0)
    node.destroy_node()
    rclpy.shutdown()
""")

TOPIC = "/dexter_test/tf_static"


def test_tfmessage_from_another_process(client):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from tf2_msgs.msg import TFMessage

    peer = subprocess.Popen([sys.executable, "-c", PEER, TOPIC], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert peer.stdout.readline().strip() == "published", peer.stdout.read()
        received = []
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        client.node.create_subscription(TFMessage, TOPIC, received.append, qos)
        wait_until(lambda: received, 30.0, what=f"a TFMessage on {TOPIC} from the peer process")

        (t,) = received[0].transforms
        assert (t.header.frame_id, t.child_frame_id) == ("world", "base_link")
        assert (t.header.stamp.sec, t.header.stamp.nanosec) == (12, 345)
        assert (t.transform.translation.x, t.transform.translation.y,
                t.transform.translation.z) == (0.25, 0.0, 1.2)
        assert (t.transform.rotation.z, t.transform.rotation.w) == (0.6, 0.8)

        (info,) = client.node.get_publishers_info_by_topic(TOPIC)
        assert info.topic_type == "tf2_msgs/msg/TFMessage"
        assert str(info.topic_type_hash) == "RIHS01_" + EXPECTED["tf2_msgs/msg/TFMessage"]
    finally:
        peer.stdin.close()
        peer.wait(30)


def test_follow_joint_trajectory_goal_result_and_feedback(client):
    from builtin_interfaces.msg import Duration
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointComponentTolerance, JointTolerance
    from rclpy.action import ActionClient, ActionServer
    from trajectory_msgs.msg import JointTrajectoryPoint

    seen = {}

    def execute(goal_handle):
        goal = goal_handle.request
        seen["goal"] = goal
        feedback = FollowJointTrajectory.Feedback(joint_names=list(goal.trajectory.joint_names))
        feedback.desired.positions = [0.1, 0.2]
        feedback.actual.positions = [0.1, 0.15]
        feedback.error.positions = [0.0, 0.05]
        goal_handle.publish_feedback(feedback)
        goal_handle.abort()
        return FollowJointTrajectory.Result(
            error_code=FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED,
            error_string="J1 off by 0.05 rad (path tolerance 0.01 rad)")

    name = "/dexter_test/follow_joint_trajectory"
    server = ActionServer(client.node, FollowJointTrajectory, name, execute)
    action_client = ActionClient(client.node, FollowJointTrajectory, name)
    try:
        assert action_client.wait_for_server(timeout_sec=30.0), f"no action server {name}"
        goal = FollowJointTrajectory.Goal()
        goal.trajectory.joint_names = ["J0", "J1"]
        goal.trajectory.points = [JointTrajectoryPoint(
            positions=[0.1, 0.2], time_from_start=Duration(sec=1))]
        goal.path_tolerance = [JointTolerance(name="J1", position=0.01)]
        goal.component_goal_tolerance = [JointComponentTolerance(
            joint_name="base", component=JointComponentTolerance.ROTATION, position=0.02)]
        goal.goal_time_tolerance = Duration(nanosec=500_000_000)

        feedback = []
        done = threading.Event()
        outcome = {}

        def on_result(future):
            outcome["result"] = future.result().result
            done.set()

        def on_goal(future):
            handle = future.result()
            outcome["accepted"] = handle.accepted
            handle.get_result_async().add_done_callback(on_result)

        client.in_spin_thread(lambda: action_client.send_goal_async(goal, feedback_callback=feedback.append)) \
            .add_done_callback(on_goal)
        assert done.wait(30.0), "no result of the FollowJointTrajectory goal"

        assert outcome["accepted"]
        result = outcome["result"]
        assert result.error_code == FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED
        assert result.error_string == "J1 off by 0.05 rad (path tolerance 0.01 rad)"
        received = seen["goal"]
        assert received.path_tolerance[0].name == "J1"
        assert received.path_tolerance[0].position == 0.01
        assert received.component_goal_tolerance[0].component == JointComponentTolerance.ROTATION
        assert received.goal_time_tolerance.nanosec == 500_000_000
        assert list(received.trajectory.points[0].positions) == [0.1, 0.2]

        feedback_topic = name + "/_action/feedback"
        (info,) = client.node.get_publishers_info_by_topic(feedback_topic)
        assert str(info.topic_type_hash) == "RIHS01_" + EXPECTED[
            "control_msgs/action/FollowJointTrajectory_FeedbackMessage"]
        wait_until(lambda: feedback, 10.0, what="the goal's feedback")
        assert list(feedback[0].feedback.joint_names) == ["J0", "J1"]
        assert list(feedback[0].feedback.error.positions) == [0.0, 0.05]
    finally:
        action_client.destroy()
        server.destroy()
