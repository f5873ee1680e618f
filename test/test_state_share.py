"""The shared encoder reading between the servo loop and the read server (two guarded slots in a memory file)."""

import numpy as np
import pytest

from dexter_driver.reads import state_share
from dexter_driver.reads.readings import fill_read_arm_c, fill_read_arm_q, fill_unavailable
from dexter_interfaces.srv import ReadArmC, ReadArmQ
from dexter_model import RobotModel

pytestmark = pytest.mark.skipif(not state_share.supported(), reason="needs os.memfd_create (Linux)")

MODEL = RobotModel.from_yaml("dexter")


@pytest.fixture
def pair():
    writer = state_share.StateWriter(MODEL.n)
    reader = state_share.StateReader(writer.fd, MODEL.n)
    yield writer, reader
    reader.close()
    writer.close()


def test_a_written_reading_is_read_back_exactly(pair):
    writer, reader = pair
    q = np.random.default_rng(3).uniform(MODEL.limits.lower, MODEL.limits.upper)
    writer.write(12.345, q)
    time_s, position = reader.read()
    assert time_s == 12.345
    np.testing.assert_array_equal(position, q)
    writer.write(12.346, q + 1e-3)
    assert reader.read()[0] == 12.346


def test_the_snapshot_is_a_copy_not_a_view(pair):
    writer, reader = pair
    writer.write(1.0, np.zeros(MODEL.n))
    _, position = reader.read()
    writer.write(2.0, np.ones(MODEL.n))
    np.testing.assert_array_equal(position, np.zeros(MODEL.n))


def test_a_write_in_progress_is_never_returned_the_previous_reading_is(pair):
    writer, reader = pair
    writer.write(1.0, np.zeros(MODEL.n))
    writer.write(2.0, np.ones(MODEL.n))
    # A writer stopped in the middle of its third write (slot 0): the header still names slot 1.
    slot = writer._slots[0]
    slot[0] += 1.0
    slot[1] = 3.0
    slot[2:] = 7.0
    time_s, position = reader.read()
    assert time_s == 2.0
    np.testing.assert_array_equal(position, np.ones(MODEL.n))


def test_a_reader_overtaken_by_the_writer_reads_again_and_never_gives_up(pair):
    """A writer process hammering the block while this one reads: every reading is one whole write."""
    import multiprocessing

    writer, reader = pair
    writer.write(0.0, np.zeros(MODEL.n))
    stop = multiprocessing.Event()

    def hammer():
        k = 1
        while not stop.is_set():
            writer.write(float(k), np.full(MODEL.n, float(k)))
            k += 1

    process = multiprocessing.get_context("fork").Process(target=hammer, daemon=True)
    process.start()
    try:
        for _ in range(20000):
            time_s, position = reader.read()
            assert np.all(position == time_s)  # time and positions come from the same write
    finally:
        stop.set()
        process.join(5.0)


def test_a_stopped_servo_loop_reads_as_none(pair):
    writer, reader = pair
    writer.write(1.0, np.zeros(MODEL.n))
    writer.mark_stopped()
    assert reader.read() is None


def test_a_reader_refuses_a_block_of_the_wrong_size(pair):
    writer, _ = pair
    with pytest.raises(ValueError, match="expected"):
        state_share.StateReader(writer.fd, MODEL.n + 1)


def test_both_read_paths_answer_alike():
    q = MODEL.home + 0.01
    a = fill_read_arm_q(MODEL, 2.5, q, ReadArmQ.Response())
    assert a.success and "t = 2.500 s" in a.message
    np.testing.assert_allclose(a.q, MODEL.to_user(q))
    c = fill_read_arm_c(MODEL, 2.5, q, ReadArmC.Response())
    np.testing.assert_allclose(c.p, MODEL.pose(q))
    assert c.elbow == pytest.approx(np.degrees(MODEL.elbow_angle(q)))
    refused = fill_unavailable(ReadArmQ.Response(), "servo loop stopped")
    assert not refused.success and refused.message == "servo loop stopped"
    assert np.isnan(refused.q).all()  # no value that could pass for a pose
    refused_c = fill_unavailable(ReadArmC.Response(), "servo loop stopped")
    assert np.isnan(refused_c.p).all() and np.isnan(refused_c.elbow)
