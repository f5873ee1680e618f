"""ground_truth/joint_states and ground_truth/ee_pose through ROS, for transmission:=cable (default) and rigid."""

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from dexter_model import RobotModel, transmission_statics
from dexter_model.transmission_params import parameters_from_config
from dexter_testing.client import stamp_ns, wait_until

MODEL = RobotModel.from_yaml("dexter")
COUNT_RAD = 2 * np.pi / (np.asarray(MODEL.config["encoders"]["resolution_counts_per_turn"], dtype=float)
                         * np.asarray(MODEL.config["encoders"]["reduction_ratio"], dtype=float))


@pytest.fixture(scope="module", params=[None, "rigid"], ids=["default", "rigid"])
def truth_driver(ros, request):
    from dexter_testing.processes import NodeProcess

    params = {"mode": "fast", "fast_idle_rtf": 2.0}
    if request.param is not None:
        params["transmission"] = request.param
    node = NodeProcess("dexter_driver", params)
    yield request.param or "cable", node
    assert node.stop() == 0, node.output()


def test_ground_truth_topics_carry_the_true_links_at_the_state_rate(truth_driver, client):
    transmission, _ = truth_driver
    states = client.collect(JointState, "/dexter/joint_states")
    truth = client.collect(JointState, "/dexter/ground_truth/joint_states")
    poses = client.collect(PoseStamped, "/dexter/ground_truth/ee_pose")
    wait_until(lambda: len(truth) > 30 and len(states) > 30 and len(poses) > 30, 60, what="ground truth")
    by_stamp = {stamp_ns(m): m for m in states}
    paired = [(by_stamp[stamp_ns(t)], t) for t in truth[5:] if stamp_ns(t) in by_stamp]
    assert len(paired) > 10  # one true state per published state, same stamps
    stamps = np.array([stamp_ns(t) for t in truth])
    assert np.all(np.diff(stamps) == 4_000_000)  # 250 Hz of sim time, as joint_states
    encoder, true = (np.array(paired[-1][i].position) for i in (0, 1))
    assert np.max(np.abs(np.array(paired[-1][1].velocity))) < 1e-3
    if transmission == "rigid":
        assert np.all(np.abs(encoder - true) <= COUNT_RAD + 1e-12)
    else:
        params, coupling = parameters_from_config(MODEL.config)
        from dexter_driver.hardware.sim import ArmSimulation

        sim = ArmSimulation(MODEL, 0.001)
        try:
            sag = transmission_statics.joint_deflection(sim.gravity_torque(true), params.stiffness, coupling.matrix())
        finally:
            sim.close()
        np.testing.assert_allclose(encoder - true, sag, atol=2e-4)
        assert np.max(np.abs(sag)) > 5e-4  # the cables visibly give under the arm's weight
    by_pose = {stamp_ns(p): p for p in poses}
    t = [m for m in truth if stamp_ns(m) in by_pose][-1]  # separate topics: the latest pair that has arrived
    pose = by_pose[stamp_ns(t)].pose.position
    np.testing.assert_allclose([pose.x, pose.y, pose.z], MODEL.fk(np.array(t.position))[:3, 3], atol=1e-9)


def test_ee_pose_true_pose_and_tf_are_published_only_while_someone_listens(truth_driver, client):
    from diagnostic_msgs.msg import DiagnosticArray
    from tf2_msgs.msg import TFMessage

    from dexter_testing.client import newest_diagnostic_values

    diagnostics = client.collect(DiagnosticArray, "/diagnostics")

    def streams():
        values = newest_diagnostic_values(diagnostics)
        return None if values is None else values["optional_streams"]

    optional = ("/dexter/ee_pose", "/dexter/ground_truth/ee_pose", "/tf")
    # Nobody listens to these (this session's invariants watch ground_truth/joint_states only).
    wait_until(lambda: streams() is not None and not any(t in streams().split(", ") for t in optional), 30,
               what="a driver publishing none of the optional streams")
    poses = client.collect(PoseStamped, "/dexter/ee_pose")
    wait_until(lambda: len(poses) > 30, 60, what="ee_pose once subscribed")
    stamps = np.array([stamp_ns(m) for m in poses])
    assert np.all(np.diff(stamps) == 4_000_000)  # every state from the first one published
    wait_until(lambda: "/dexter/ee_pose" in streams().split(", "), 30, what="the driver's report of ee_pose")
    assert "/dexter/ground_truth/ee_pose" not in streams() and "/tf" not in streams().split(", ")
    frames = client.collect(TFMessage, "/tf")
    wait_until(lambda: len(frames) > 3, 60, what="/tf once subscribed")
