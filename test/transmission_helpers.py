"""Shared pieces of the transmission tests: a one-joint model and links integrated like PyBullet."""

import copy

import numpy as np

from dexter_model.coupling import Coupling
from dexter_driver.hardware.transmission import DriveKind, TransmissionModel, TransmissionParameters

H = 1e-3  # control period of the driver, s


def one_joint(K, B, D=0.0, fv=0.0, fc=0.0, link_fc=0.0, sigma=1.0, limit=1e9):
    """A single transmission (reduction 1, so the motor data are already joint-side)."""
    a = lambda v: np.array([float(v)])  # noqa: E731
    params = TransmissionParameters(kind=(DriveKind.GEAR,), reduction=a(1.0), stiffness=a(K), damping=a(D),
                                    motor_inertia=a(B), motor_viscous=a(fv), motor_coulomb=a(fc),
                                    link_coulomb=a(link_fc), dahl_stiffness=a(sigma), torque_limit=a(limit))
    return TransmissionModel(params, Coupling(1), H)


class RigidLinks:
    """Links with a constant diagonal inertia, integrated like PyBullet (semi-implicit Euler)."""

    def __init__(self, inertia, q=None):
        self.inertia = np.asarray(inertia, dtype=float)
        self.q = np.zeros(self.inertia.size) if q is None else np.asarray(q, dtype=float)
        self.qd = np.zeros(self.inertia.size)

    def step(self, torque, external=0.0):
        self.qd = self.qd + H * (np.asarray(torque) + external) / self.inertia
        self.q = self.q + H * self.qd

    def energy(self):
        return 0.5 * float(np.sum(self.inertia * self.qd ** 2))


def run(model, links, steps, torque=None, external=0.0):
    """Advance model and links together; returns the total energy after each step."""
    torque = [0.0] * model.n if torque is None else torque
    energy = []
    for _ in range(steps):
        links.step(model.step(torque, links.q.tolist(), links.qd.tolist()), external)
        energy.append(links.energy() + model.stored_energy(links.q.tolist()))
    return np.array(energy)


def without_link_friction(config, motor_coulomb=None):
    """A copy of ``config`` without link (Dahl) friction; ``motor_coulomb`` (N m) replaces every motor's if given."""
    config = copy.deepcopy(config)
    for entry in config["transmission"]["joints"].values():
        entry["link_coulomb_nm"] = 0.0
        if motor_coulomb is not None:
            entry["motor_coulomb_nm"] = motor_coulomb
    return config
