"""Calls handed to the thread that spins an executor (the ActionClient request race)."""

import threading

import pytest

from dexter_common.spin_thread import call_in_spin_thread


def test_a_call_runs_on_the_spinning_thread_and_returns_its_value(ros):
    from dexter_testing.client import RosClient

    client = RosClient("spin_thread_client")
    try:
        ran_on = client.in_spin_thread(threading.current_thread)
        assert ran_on is client._thread
        assert client.in_spin_thread(lambda: 6 * 7) == 42
        with pytest.raises(ValueError, match="bad"):
            client.in_spin_thread(lambda: (_ for _ in ()).throw(ValueError("bad")))
    finally:
        client.close()


def test_a_call_that_no_thread_runs_times_out_naming_the_wait():
    class Idle:
        def create_task(self, fn):
            pass  # nothing spins

    with pytest.raises(TimeoutError, match="did not run the call within 0.1 s"):
        call_in_spin_thread(Idle(), threading.Thread(target=lambda: None), lambda: 1, timeout=0.1)


def test_a_call_from_the_spinning_thread_itself_runs_at_once():
    assert call_in_spin_thread(None, threading.current_thread(), lambda: "here") == "here"
