"""The prototype cable servo loop (bench/cable_prototype.py) in PyBullet: sag, ringing and repeatability.

Sim time only: each check runs a few thousand 1 kHz steps of the loop the
driver's ``cable`` mode will run (motor encoders through C^-1, PID on them,
transmissions between the PID and PyBullet's links).
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import cable_prototype as proto  # noqa: E402

from dexter_model import RobotModel  # noqa: E402


@pytest.fixture(scope="module")
def config():
    return RobotModel.from_yaml("dexter").config


def test_payload_sag_of_the_stretched_arm_matches_the_static_model(config):
    model = RobotModel(config)
    predicted = proto.sag_model(config)  # J (C^T K C)^-1 J^T F
    runs = {payload: proto.sag(config, payload, friction=True, seconds=4.0) for payload in (False, True)}
    # true tip minus encoder tip, with the payload minus without: the payload's share of the sag
    simulated = (runs[True][0] - runs[True][1]) - (runs[False][0] - runs[False][1])
    assert np.linalg.norm(simulated - predicted) <= 0.05 * np.linalg.norm(predicted)
    assert 1.5e-3 <= np.linalg.norm(simulated) <= 2.5e-3  # the range the configuration states
    target = proto.tip(model, np.radians(proto.STRETCHED_DEG))
    for _, encoder_tip, _, _ in runs.values():
        assert np.linalg.norm(encoder_tip - target) <= 0.05e-3  # what the driver would report stays on target


def test_the_tip_rings_at_a_locked_motor_mode_after_a_stop_and_decays(config):
    frequency, decay, amplitude, modes, _ = proto.elastic_ring(config, 4)
    nearest = modes[np.argmin(np.abs(modes - frequency))]
    assert abs(frequency / nearest - 1.0) <= 0.10
    assert nearest == pytest.approx(modes[0])  # the lowest coupled mode
    assert decay > 0.0
    assert 10e-6 < amplitude < 1e-3


def test_repeatability_of_twenty_approaches(config):
    true_spread, encoder_spread, encoder_to_target = proto.repeatability(config, approaches=20)
    assert 0.2e-3 <= true_spread <= 1.0e-3
    assert encoder_spread <= 0.02e-3
    assert encoder_to_target <= 0.05e-3


def test_pre_deflected_references_put_the_true_stretched_arm_on_its_goal(config):
    for payload in (False, True):
        assert proto.compensated_error(config, payload, friction=True) <= 0.2e-3
