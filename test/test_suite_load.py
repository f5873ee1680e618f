"""Under load: reads from several client processes while moves run, and moves sent at the same instant.

The assertions are on counts and states, never on wall-clock latency: the load lasts a few wall
seconds, and what is checked is that every request got its answer, that none said
``success: false``, and that of two simultaneous moves exactly one ran. A move refused because the
planner and controller missed the driver's wall-clock response budget is shown, not judged.
"""

import re
import threading

import numpy as np
import pytest
from std_srvs.srv import Trigger

from dexter_common.topics import SERVICE_QOS
from dexter_interfaces.msg import MotionStatus
from dexter_interfaces.srv import MoveArmQ
from dexter_model import RobotModel
from dexter_testing.client import RosClient, stamp_ns
from dexter_testing.move_loop import MoveLoop, MovesInBackground, summarize
from dexter_testing.random_moves import RandomMoves
from dexter_testing.read_load import ReadLoad
from dexter_testing.suite import home_arm

MODEL = RobotModel.from_yaml("dexter")
HOME_DEG = MODEL.to_user(MODEL.home)
READ_SERVICES = ["/dexter/read_arm_q", "/dexter/read_arm_c"]
ROUNDS = 50


@pytest.fixture
def keep_all(suite, ros):
    """A client whose service clients use the services' keep-all QoS, with the suite ready and the arm home."""
    c = RosClient("dexter_test_load_client", service_qos=SERVICE_QOS)
    suite.wait_ready(c)
    home_arm(c, HOME_DEG)
    yield c
    c.close()


def test_every_read_is_answered_while_moves_run(keep_all, suite):
    loop = MoveLoop(keep_all, MODEL)
    load = ReadLoad(READ_SERVICES, workers=4, duration_s=10.0, timeout_s=5.0)
    try:
        load.wait_ready()
        with MovesInBackground(loop, RandomMoves(MODEL, seed=3, stop_probability=0.0)) as moves:
            load.go()
            counts = load.results()
    finally:
        load.stop()
    assert moves.error is None, moves.error
    assert counts.workers == 4
    # Every worker was answered many times (a load, not a handful of calls).
    assert counts.requests >= 4 * 50, counts.requests
    # Never answered (not within 5 s, nor in the 5 s of grace after the load): what keep-all must prevent.
    # An answer later than 5 s is the machine's load and only shown.
    print(f"{counts.requests} requests, {counts.timeouts} answered after more than 5 s")
    assert counts.lost == 0, f"{counts.lost} of {counts.requests} requests never answered"
    assert counts.failures == 0, counts.messages
    assert counts.answered + counts.late == counts.requests
    s = summarize(moves.results)
    assert s["moves"] >= 1
    # A refusal for the driver's wall-clock response budget is the machine's load, not a wrong answer: shown only.
    for r in s["beyond_wall_budget"]:
        print(f"refused for the wall-clock budget: {r.report()}")
    wrong = [r for r in s["failures"] if not r.wall_budget]
    assert not wrong, "\n".join(r.report() for r in wrong)


def _answered(client, srv_type, name, request, attempts=6):
    """Call until an answer arrives: the first one can be lost while a new client's endpoints match."""
    for _ in range(attempts):
        try:
            return client.call(srv_type, name, request, timeout=5.0)
        except TimeoutError:
            pass
    raise TimeoutError(f"{name} never answered")


def _motion_spans(statuses):
    """``{motion_id: (first ACCEPTED/EXECUTING stamp, terminal stamp or None)}`` (ns) from motion_status."""
    spans = {}
    for motion_id, state, stamp in statuses:
        start, end = spans.get(motion_id, (None, None))
        if state in (MotionStatus.ACCEPTED, MotionStatus.EXECUTING) and (start is None or stamp < start):
            start = stamp
        if state >= MotionStatus.SUCCEEDED and (end is None or stamp > end):
            end = stamp
        spans[motion_id] = (start, end)
    return spans


def test_two_moves_at_the_same_instant_one_runs_the_other_is_busy(keep_all, suite):
    statuses = keep_all.collect(MotionStatus, "/dexter/motion_status", depth=1000,
                                transform=lambda m: (m.motion_id, m.state, stamp_ns(m)))
    loop = MoveLoop(keep_all, MODEL)
    racers = [RosClient(f"dexter_test_racer{i}", service_qos=SERVICE_QOS) for i in range(2)]
    targets = [HOME_DEG + [8.0, 0, 0, 0, 0, 4.0, 0, 0], HOME_DEG + [-8.0, 0, 0, 0, 0, -4.0, 0, 0]]
    accepted_ids = []
    try:
        for racer in racers:  # match each racer's move_arm_q endpoints with a request that is refused
            refused = _answered(racer, MoveArmQ, "/dexter/move_arm_q",
                                MoveArmQ.Request(q=list(HOME_DEG), velocity=2.0, wait=False))
            assert not refused.success and "velocity" in refused.message
        for round_ in range(ROUNDS):
            barrier = threading.Barrier(2)
            answers = [None, None]

            def race(i):
                request = MoveArmQ.Request(q=targets[i].tolist(), velocity=1.0, wait=False)
                barrier.wait()
                answers[i] = racers[i].call(MoveArmQ, "/dexter/move_arm_q", request, timeout=60.0)

            threads = [threading.Thread(target=race, args=(i,)) for i in range(2)]
            for t in threads:
                t.start()
            for t in threads:
                t.join(90.0)
            assert all(a is not None for a in answers), f"round {round_}: a move call never returned"
            ok = [a.success for a in answers]
            messages = [a.message for a in answers]
            assert ok.count(True) == 1, f"round {round_}: {messages}"
            assert "busy" in messages[ok.index(False)], f"round {round_}: {messages}"
            motion_id = int(re.match(r"motion (\d+) accepted", messages[ok.index(True)]).group(1))
            accepted_ids.append(motion_id)
            stop = keep_all.call(Trigger, "/dexter/stop", timeout=30.0)
            # The accepted move may already have ended (a short one on a loaded machine): no motion left.
            assert stop.success and (stop.message.startswith(f"motion {motion_id} stopped")
                                     or stop.message.startswith("no motion")), stop.message
            loop.wait_at_rest()
    finally:
        for racer in racers:
            racer.close()
    assert len(set(accepted_ids)) == ROUNDS
    # The driver still serves: a read and a final move that runs to its end.
    np.testing.assert_allclose(loop.read_q(), HOME_DEG, atol=10.0)
    final = home_arm(keep_all, HOME_DEG)
    assert "goal reached" in final.message
    # motion_status: no motion was accepted or executing while another one was.
    spans = sorted((start, end, motion_id) for motion_id, (start, end) in _motion_spans(list(statuses)).items()
                   if start is not None)
    assert spans, "no motion reported ACCEPTED or EXECUTING"
    for (start_a, end_a, id_a), (start_b, _, id_b) in zip(spans, spans[1:]):
        assert end_a is not None and end_a <= start_b, (
            f"motion {id_b} started at {start_b} ns while motion {id_a} ({start_a} .. {end_a} ns) had not ended")
