"""Data of the Dexter's transmissions read from the configuration: drive kinds, stiffness, motors, friction, routing.

Pure data and checks (no simulation): the driver's transmission model
(:mod:`dexter_driver.hardware.transmission`) and the controller's elasticity
compensation (:mod:`dexter_model.transmission_statics`) read the same values.
Motor data are at the motor shaft as configured; the properties reflect them
to the joint side of the reducer.
"""

import enum
import math
from dataclasses import dataclass

import numpy as np

from .coupling import Coupling


class DriveKind(enum.Enum):
    """How a joint is driven (seed 001)."""

    GEAR = "gear"    # motor and gearbox on the joint axis (J0, J1)
    CABLE = "cable"  # DC motor on link 1, steel cables over pulleys (J2..J7)


class TransmissionConfigError(ValueError):
    """The ``transmission`` section of the configuration is missing a key or holds a bad value."""


@dataclass(frozen=True)
class TransmissionParameters:
    """Per-joint transmission data, shape (n,) arrays; motor data at the motor shaft as configured.

    Attributes
    ----------
    kind : tuple of DriveKind
    reduction : numpy.ndarray
        ``k``, motor turns per joint turn.
    stiffness : numpy.ndarray
        ``K``, N m / rad on the joint side of the transmission (per rad of ``phi - C q``).
    damping : numpy.ndarray
        ``D``, N m s / rad, joint side.
    motor_inertia : numpy.ndarray
        ``J_m``, rotor and reducer input inertia, kg m^2 at the motor shaft.
    motor_viscous : numpy.ndarray
        ``b_m``, N m s / rad at the motor shaft.
    motor_coulomb : numpy.ndarray
        ``tau_cm``, N m at the motor shaft.
    link_coulomb : numpy.ndarray
        Dahl ``Fc`` of the joint bearings and pulleys, N m on the link.
    dahl_stiffness : numpy.ndarray
        Dahl rest stiffness ``sigma``, N m / rad on the link.
    torque_limit : numpy.ndarray
        Largest motor torque, N m reflected to the joint side.
    """

    kind: tuple
    reduction: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    motor_inertia: np.ndarray
    motor_viscous: np.ndarray
    motor_coulomb: np.ndarray
    link_coulomb: np.ndarray
    dahl_stiffness: np.ndarray
    torque_limit: np.ndarray

    @property
    def reflected_inertia(self):
        """``B = k^2 J_m``, kg m^2 on the joint side."""
        return self.reduction ** 2 * self.motor_inertia

    @property
    def reflected_viscous(self):
        """``Fv = k^2 b_m``, N m s / rad on the joint side."""
        return self.reduction ** 2 * self.motor_viscous

    @property
    def reflected_coulomb(self):
        """``fc = k tau_cm``, N m on the joint side."""
        return self.reduction * self.motor_coulomb


# key in the configuration -> (attribute, unit, strictly positive)
_KEYS = (
    ("stiffness_nm_per_rad", "stiffness", "N m/rad", True),
    ("damping_nm_s_per_rad", "damping", "N m s/rad", False),
    ("motor_inertia_kgm2", "motor_inertia", "kg m^2", True),
    ("motor_viscous_nm_s_per_rad", "motor_viscous", "N m s/rad", False),
    ("motor_coulomb_nm", "motor_coulomb", "N m", False),
    ("link_coulomb_nm", "link_coulomb", "N m", False),
    ("dahl_stiffness_nm_per_rad", "dahl_stiffness", "N m/rad", True),
)


def _joint_value(entry, name, key, unit, positive):
    where = f"transmission.joints.{name}.{key}"
    if key not in entry:
        raise TransmissionConfigError(f"{where} is missing ({unit})")
    value = entry[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TransmissionConfigError(f"{where} must be a finite number in {unit}, got {value!r}")
    if positive and not value > 0.0:
        raise TransmissionConfigError(f"{where} must be > 0 {unit}, got {value}")
    if not positive and value < 0.0:
        raise TransmissionConfigError(f"{where} must be >= 0 {unit}, got {value}")
    return float(value)


def parameters_from_config(config):
    """Transmission parameters and coupling from a full robot configuration.

    Reads ``transmission`` (per-joint data, routing), ``encoders.reduction_ratio``
    (``k``) and ``limits.max_effort_nm`` (motor torque limit at the joint).

    Returns
    -------
    tuple
        ``(TransmissionParameters, Coupling)``.

    Raises
    ------
    TransmissionConfigError
        Naming the key, the value and the limit it breaks.
    """
    names = [j["name"] for j in config["joints"]]
    n = len(names)
    section = config.get("transmission")
    if not isinstance(section, dict):
        raise TransmissionConfigError("configuration lacks the 'transmission' section")
    joints = section.get("joints")
    if not isinstance(joints, dict):
        raise TransmissionConfigError("transmission.joints must map every joint name to its data")
    unknown = sorted(set(joints) - set(names))
    if unknown:
        raise TransmissionConfigError(f"transmission.joints: unknown joints {unknown} (joints: {', '.join(names)})")
    values = {attr: [] for _, attr, _, _ in _KEYS}
    kinds = []
    for name in names:
        if name not in joints:
            raise TransmissionConfigError(f"transmission.joints.{name} is missing")
        entry = joints[name]
        drive = entry.get("drive")
        try:
            kinds.append(DriveKind(drive))
        except ValueError:
            raise TransmissionConfigError(f"transmission.joints.{name}.drive must be one of "
                                          f"{[k.value for k in DriveKind]}, got {drive!r}") from None
        for key, attr, unit, positive in _KEYS:
            values[attr].append(_joint_value(entry, name, key, unit, positive))
    reduction = np.asarray(config["encoders"]["reduction_ratio"], dtype=float)
    effort = np.asarray(config["limits"]["max_effort_nm"], dtype=float)
    if reduction.shape != (n,) or not np.all(reduction > 0):
        raise TransmissionConfigError(f"encoders.reduction_ratio needs {n} values > 0, got {reduction.tolist()}")
    if effort.shape != (n,) or not np.all(effort > 0):
        raise TransmissionConfigError(f"limits.max_effort_nm needs {n} values > 0 N m, got {effort.tolist()}")
    params = TransmissionParameters(kind=tuple(kinds), reduction=reduction, torque_limit=effort,
                                    **{attr: np.array(v) for attr, v in values.items()})
    cables = {name for name, kind in zip(names, kinds) if kind is DriveKind.CABLE}
    try:
        coupling = Coupling.from_routing(section.get("routing"), names, cables)
    except ValueError as error:
        raise TransmissionConfigError(str(error)) from None
    return params, coupling
