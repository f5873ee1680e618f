"""Integration tests of your own against the emulated Dexter, with the ``dexter_arm`` fixture.

The ``dexter`` pytest plugin comes with the package: run ``.venv/bin/python -m pytest examples/test_dexter_arm.py``
(no conftest.py needed). It starts the suite once per session, in fast mode on a private loopback domain, and
resets the arm before each test, so every test starts at home at simulated time 0, whatever the test before
it did. A test fails when any joint_states message leaves the arm's limits during it.
"""

import numpy as np

HOME = [0, 0, 60, 0, 60, 0, 45, 0]          # the driver's initial_q (the config's home pose), deg
TARGET = [20, 10, 50, 10, 40, 0, 30, 0]     # deg


def test_a_joint_move_reaches_its_target(dexter_arm):
    answer = dexter_arm.move_q(TARGET, velocity=1.0)
    assert answer.success, answer.message
    np.testing.assert_allclose(dexter_arm.read_q(), TARGET, atol=0.01)


def test_every_test_starts_at_home(dexter_arm):
    np.testing.assert_allclose(dexter_arm.read_q(), HOME, atol=0.01)
    assert dexter_arm.namespace == "/dexter"


def test_a_straight_line_up_keeps_the_orientation_and_the_elbow(dexter_arm):
    p, elbow = dexter_arm.read_c()                  # mm and Z-Y-Z deg; deg
    goal = p + [0, 0, 100, 0, 0, 0]
    answer = dexter_arm.move_c(goal, elbow, velocity=0.5)
    assert answer.success, answer.message
    p_now, elbow_now = dexter_arm.read_c()
    np.testing.assert_allclose(p_now, goal, atol=0.1)
    assert abs(elbow_now - elbow) < 0.1


def test_a_paused_arm_moves_only_as_far_as_it_is_stepped(dexter_arm):
    assert dexter_arm.pause().ok
    answer = dexter_arm.move_q(TARGET, velocity=1.0, wait=False)   # accepted; it waits for the steps
    assert answer.success, answer.message
    np.testing.assert_allclose(dexter_arm.read_q(), HOME, atol=0.01)
    assert dexter_arm.step(500).ok                 # 500 servo periods: 0.5 s of simulated time
    halfway = dexter_arm.read_q()
    assert np.abs(halfway - HOME).max() > 0.1      # on its way ...
    assert np.abs(halfway - TARGET).max() > 0.1    # ... not there yet
    assert dexter_arm.play().ok


def test_stop_holds_the_arm_short_of_its_target(dexter_arm):
    assert dexter_arm.move_q(TARGET, velocity=0.2, wait=False).success
    assert dexter_arm.stop().success
    stopped = dexter_arm.read_q()
    assert np.abs(stopped - TARGET).max() > 1.0
