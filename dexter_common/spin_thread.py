"""Calls that must run on the thread that spins an executor.

rclpy's ``ActionClient`` (Jazzy) sends a goal, result or cancel request first
and files the request's future afterwards, without a lock. When another
thread spins the executor, an answer taken between the two is discarded
("Ignoring unexpected goal response") and the future never completes: on a
loaded machine a goal then seems lost. A call made by the spinning thread
itself cannot interleave with the take of its answer.
"""

import threading


def call_in_spin_thread(executor, spin_thread, fn, timeout=30.0):
    """Run ``fn()`` on the thread spinning ``executor`` and return its result.

    Parameters
    ----------
    executor : rclpy.executors.Executor
        The executor that ``spin_thread`` spins.
    spin_thread : threading.Thread
        The spinning thread (``fn`` runs at once when called from it).
    fn : callable
        What to run; its exceptions are raised here.
    timeout : float
        Wall seconds to wait for the spinning thread to run it.

    Raises
    ------
    TimeoutError
        When the spinning thread did not run ``fn`` within ``timeout`` s (it is stuck, or not spinning).
    """
    if threading.current_thread() is spin_thread:
        return fn()
    done = threading.Event()
    box = {}

    def run():
        try:
            box["value"] = fn()
        except BaseException as error:  # noqa: BLE001 - handed to the caller
            box["error"] = error
        finally:
            done.set()

    executor.create_task(run)
    if not done.wait(timeout):
        raise TimeoutError(f"the executor's thread did not run the call within {timeout} s")
    if "error" in box:
        raise box["error"]
    return box["value"]
