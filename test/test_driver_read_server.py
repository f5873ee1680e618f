"""The read services are answered by the driver's helper process, from the encoder reading in shared memory."""

import os
import signal
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import JointState

from dexter_interfaces.srv import ReadArmC, ReadArmQ
from dexter_model import RobotModel
from dexter_testing.client import diagnostic_values, stamp_s, wait_until
from dexter_testing.processes import NodeProcess
from dexter_testing.suite import servo_command

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)


def diagnostics_value(diagnostics, key, node="/dexter/dexter_driver"):
    """The latest value of ``key`` in the servo-loop diagnostics of the driver ``node``."""
    for array in reversed(diagnostics):
        values = diagnostic_values(array, f"{node}:")
        if values is not None and key in values:
            return values[key]
    return None


def read_server_pid(client, diagnostics, node="/dexter/dexter_driver"):
    """pid of the read server from the driver's diagnostics (waits for the first report)."""
    wait_until(lambda: diagnostics_value(diagnostics, "read_server", node) is not None, 30, what="diagnostics")
    kind, _, pid = diagnostics_value(diagnostics, "read_server", node).partition(" ")
    assert kind == "process"
    return int(pid)


def running(pid):
    """True while ``pid`` exists and is not a zombie."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    return "\nState:\tZ" not in status


def test_reads_come_from_a_helper_process_in_the_driver_namespace(driver, client):
    diagnostics = client.collect(DiagnosticArray, "/diagnostics")
    response = client.call_until_answered(ReadArmQ, "/dexter/read_arm_q")
    assert response.success
    np.testing.assert_allclose(response.q, HOME_DEG, atol=0.01)
    pid = read_server_pid(client, diagnostics)
    assert "dexter_driver.reads.read_server" in Path(f"/proc/{pid}/cmdline").read_bytes().decode()
    assert ("dexter_driver_read", "/dexter") in client.node.get_node_names_and_namespaces()


def test_read_arm_q_follows_the_arm(driver, client):
    states = client.collect(JointState, "/dexter/joint_states")
    wait_until(lambda: len(states) > 5, 30, what="joint_states")
    target = np.array(states[-1].position)
    target[3] += np.radians(3.0)
    servo_command(client, states, target)
    start = stamp_s(states[-1])
    wait_until(lambda: stamp_s(states[-1]) > start + 1.5, 60, what="1.5 s of sim time")
    q = MODEL.from_user(client.call(ReadArmQ, "/dexter/read_arm_q").q)
    np.testing.assert_allclose(q, target, atol=np.radians(0.01))
    c = client.call(ReadArmC, "/dexter/read_arm_c")
    np.testing.assert_allclose(c.p, MODEL.pose(target), atol=0.05)


def test_a_killed_read_server_is_restarted(driver, client):
    diagnostics = client.collect(DiagnosticArray, "/diagnostics")
    pid = read_server_pid(client, diagnostics)
    os.kill(pid, signal.SIGKILL)
    wait_until(lambda: diagnostics_value(diagnostics, "read_server_restarts") not in (None, "0"), 30,
               what="a restart in the diagnostics")
    new_pid = read_server_pid(client, diagnostics)
    assert new_pid != pid and running(new_pid)
    assert client.call_until_answered(ReadArmQ, "/dexter/read_arm_q").success
    assert "read server" in driver.output() and "restarting" in driver.output()
    levels = [status.level for array in diagnostics[-3:] for status in array.status
              if status.name.startswith("/dexter/dexter_driver:")]
    assert levels and all(level == DiagnosticStatus.WARN for level in levels)


def second_driver(namespace, **params):
    """Another driver beside the module's, in its own namespace."""
    return NodeProcess("dexter_driver", {"mode": "fast", "fast_idle_rtf": 2.0, **params},
                       extra_args=("--ros-args", "-r", f"__ns:={namespace}"))


def test_the_read_server_ends_with_a_crashed_driver(ros, client):
    diagnostics = client.collect(DiagnosticArray, "/diagnostics")
    driver = second_driver("/crashing")
    try:
        pid = read_server_pid(client, diagnostics, node="/crashing/dexter_driver")
        assert client.call_until_answered(ReadArmQ, "/crashing/read_arm_q").success  # namespace passed on
        os.kill(driver.process.pid, signal.SIGKILL)  # the driver alone, as a crash: no clean-up runs
        wait_until(lambda: not running(pid), 15, what="the read server to exit")
    finally:
        driver.kill()


def test_a_stopped_driver_stops_its_read_server(ros, client):
    diagnostics = client.collect(DiagnosticArray, "/diagnostics")
    driver = second_driver("/stopping")
    pid = read_server_pid(client, diagnostics, node="/stopping/dexter_driver")
    assert driver.stop() == 0, driver.output()
    assert not running(pid)


def test_read_server_node_serves_the_reads_from_the_driver_itself(ros, client):
    diagnostics = client.collect(DiagnosticArray, "/diagnostics")
    driver = second_driver("/inline", read_server="node")
    try:
        response = client.call_until_answered(ReadArmQ, "/inline/read_arm_q")
        assert response.success
        np.testing.assert_allclose(response.q, HOME_DEG, atol=0.01)
        wait_until(lambda: diagnostics_value(diagnostics, "read_server", "/inline/dexter_driver") == "node", 30,
                   what="diagnostics")
        assert ("dexter_driver_read", "/inline") not in client.node.get_node_names_and_namespaces()
    finally:
        assert driver.stop() == 0, driver.output()


def test_the_read_server_loop_answers_and_reports_a_stopped_servo_loop(ros, client):
    """The helper's wait loop in this process, on a shared state written here."""
    import threading

    from rclpy.context import Context

    from dexter_driver.reads.read_server import ReadServer
    from dexter_driver.reads.state_share import StateReader, StateWriter

    context = Context()
    ros.init(context=context)
    writer = StateWriter(MODEL.n)
    q = MODEL.home + np.radians(1.0)
    writer.write(7.25, q)
    node = ros.create_node("read_server_under_test", namespace="/loop_test", context=context,
                           start_parameter_services=False)
    server = ReadServer(node, StateReader(writer.fd, MODEL.n), MODEL)
    thread = threading.Thread(target=server.spin, daemon=True)
    thread.start()
    try:
        answer = client.call(ReadArmQ, "/loop_test/read_arm_q")
        assert answer.success and "t = 7.250 s" in answer.message
        np.testing.assert_allclose(answer.q, MODEL.to_user(q), atol=1e-9)
        c = client.call(ReadArmC, "/loop_test/read_arm_c")
        np.testing.assert_allclose(c.p, MODEL.pose(q), atol=1e-9)
        writer.mark_stopped()
        stopped = client.call(ReadArmQ, "/loop_test/read_arm_q")
        assert not stopped.success and "servo loop stopped" in stopped.message
        assert np.isnan(stopped.q).all()
        assert server.answered == 3
    finally:
        context.try_shutdown()
        thread.join(timeout=2.0)
        node.destroy_node()
        writer.close()
    assert not thread.is_alive()  # the loop ends with its context
