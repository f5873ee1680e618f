"""Exit codes of a node's ``main()`` (dexter_common.runner.run_node): a failure is 1, a stop is 0.

Each case runs in its own process (``run_node`` owns ``rclpy.init`` and shutdown) with a stand-in executor
whose ``spin`` does what the case needs.
"""

import subprocess
import sys
import textwrap

PROGRAM = textwrap.dedent("""
    import sys

    import rclpy

    from dexter_common.runner import run_node

    class Executor:
        def add_node(self, node):
            self.node = node

        def spin(self):
            if sys.argv[1] == "thread-failed":
                self.node.failure = "joint_states intake stopped: ValueError: bad bytes"
                rclpy.shutdown()  # what the failing thread does, so that the node does not linger
                return
            if sys.argv[1] == "shut-down-first":
                rclpy.shutdown()  # what rclpy's SIGINT / SIGTERM handler does to the context
            raise RuntimeError("Unable to convert call argument '0' to Python object")

    sys.exit(run_node(lambda: rclpy.create_node("runner_exit_case"), ["runner"], Executor))
""")


def run(case):
    return subprocess.run([sys.executable, "-c", PROGRAM, case], capture_output=True, text=True, timeout=60)


def test_an_error_while_the_node_runs_exits_1_and_says_what_it_was():
    result = run("running")
    assert result.returncode == 1, result.stderr
    assert "error: Unable to convert call argument '0' to Python object" in result.stderr


def test_an_error_raised_after_a_signal_shut_the_context_down_is_a_clean_stop():
    # Seen under load on Ctrl-C of `dexter up`: rclpy raised from the executor after the signal had shut
    # the context down, and the node exited 1 although it had stopped as asked.
    result = run("shut-down-first")
    assert result.returncode == 0, result.stderr
    assert "error:" not in result.stderr
    assert "note: RuntimeError raised while shutting down, ignored: Unable to convert call argument" in result.stderr


def test_a_thread_that_shut_the_node_down_on_an_error_exits_1_and_names_it():
    # The controller's joint_states intake thread shuts the context down when it fails: the executor then
    # returns as on a stop, and the node's failure says it was not one.
    result = run("thread-failed")
    assert result.returncode == 1, result.stderr
    assert "error: joint_states intake stopped: ValueError: bad bytes" in result.stderr
