"""Coulomb friction compensation of the cable arm's motors, in the servo (no simulation, no ROS).

The cable arm's PID closes on the motor encoders, and each motor holds
Coulomb friction ``fc`` (``k tau_cm`` on the joint side). Against it a PID
has a dead band: at rest the P term moves a motor only when the error exceeds
``fc / Kp`` (0.023 deg on J7), so inside it the integral alone brings the
motor home, and after every reversal it first has to cross the whole band
``2 fc`` at the rate ``Ki |e|``: about a second for an error of 0.003 deg on
the wrist, where the gains cannot rise (the step-overshoot spec and the
derivative limit of the period). The wrist then stalls a few encoder counts
off its goal, and the coupling makes it worse (J7's joint torque also acts on
J6's motor, ``u = C^-T tau``, and J6's slips move J7's reading,
``q7 = phi7 - phi6``).

The compensation adds, per motor ``i``, a torque towards the motor's own
reference ``phi_ref = C q_ref``::

    c_i = f_i * clip((phi_ref_i - phi_i) / e_i, -1, 1)        N m, joint side of the reducer
    tau += C^T c                                              (so that the motors feel u += c)

``f_i`` is the servo's estimate of the motor's Coulomb friction, kept below
the friction itself (``f_i < fc_i``): then the added torque can never move a
motor by itself, only make up most of the friction while the PID drives it,
and the motor stays passive (a force towards its reference bounded below the
friction that opposes every motion). ``e_i`` (a couple of encoder counts)
fades it out at the reference, so that it does not chatter on the last count.
"""

import numpy as np

from .servo_kernel import KERNEL, coupling_ops, doubles


class MotorFrictionCompensation:
    """Friction compensation torques of the motors, as joint torques.

    Parameters
    ----------
    coulomb : array_like
        Estimated Coulomb friction ``f`` of each motor, N m on the joint side of its reducer (>= 0).
    full_at : array_like
        Motor position error ``e`` (rad of ``phi``) from which the whole ``f`` is applied (> 0).
    coupling : dexter_model.coupling.Coupling
        The cable coupling ``phi = C q``.
    """

    def __init__(self, coulomb, full_at, coupling):
        coulomb = np.asarray(coulomb, dtype=float)
        full_at = np.asarray(full_at, dtype=float)
        if coulomb.shape != (coupling.n,) or full_at.shape != (coupling.n,):
            raise ValueError(f"friction compensation needs {coupling.n} friction torques and {coupling.n} error "
                             f"scales, got shapes {coulomb.shape} and {full_at.shape}")
        if not (np.all(np.isfinite(coulomb)) and np.all(coulomb >= 0.0)):
            raise ValueError(f"compensated motor friction must be finite and >= 0 N m, got {coulomb.tolist()}")
        if not (np.all(np.isfinite(full_at)) and np.all(full_at > 0.0)):
            raise ValueError(f"friction compensation error scales must be finite and > 0 rad, got {full_at.tolist()}")
        self.coupling = coupling
        self.coulomb = coulomb
        self.full_at = full_at
        self._constants = list(zip(coulomb.tolist(), (1.0 / full_at).tolist()))
        self._kernel_tables = (doubles(self._constants), coupling_ops(coupling, "apply"),
                               coupling_ops(coupling, "apply_transpose"))
        self.active = bool(np.any(coulomb > 0.0))

    @classmethod
    def from_config(cls, section, motor_coulomb, rad_per_count, coupling):
        """The compensation of the ``transmission.friction_compensation`` section.

        Parameters
        ----------
        section : dict
            ``motor_coulomb_fraction`` (the estimate ``f`` as a fraction of each motor's Coulomb friction, in
            [0, 1): at 1 or more the compensation alone could drive a motor) and ``full_at_counts`` (``e`` in
            encoder counts, > 0).
        motor_coulomb : array_like
            Coulomb friction of the motors, N m on the joint side of the reducers (``k tau_cm``).
        rad_per_count : array_like
            Encoder resolution on the joint side of the reducers, rad of ``phi`` per count.
        coupling : dexter_model.coupling.Coupling

        Raises
        ------
        ValueError
            A missing key or a value out of its range, named with the range.
        """
        try:
            fraction = float(section["motor_coulomb_fraction"])
            counts = float(section["full_at_counts"])
        except KeyError as missing:
            raise ValueError(f"transmission.friction_compensation lacks {missing} "
                             f"(needs motor_coulomb_fraction and full_at_counts)") from None
        if not 0.0 <= fraction < 1.0:
            raise ValueError(f"transmission.friction_compensation.motor_coulomb_fraction must be in [0, 1) (at 1 "
                             f"the compensation alone could drive a motor), got {fraction}")
        if not (np.isfinite(counts) and counts > 0.0):
            raise ValueError(f"transmission.friction_compensation.full_at_counts must be > 0, got {counts}")
        return cls(fraction * np.asarray(motor_coulomb, dtype=float),
                   counts * np.asarray(rad_per_count, dtype=float), coupling)

    def torque(self, reference, phi):
        """Joint torques ``C^T c`` (N m) for the joint reference ``reference`` (rad) and motor angles ``phi`` (rad).

        Lists of floats in and out (the servo's fast path).
        """
        target = self.coupling.apply(reference)
        motor = []
        for r, p, (f, inverse) in zip(target, phi, self._constants):
            x = (r - p) * inverse
            motor.append(f if x >= 1.0 else (-f if x <= -1.0 else f * x))
        return self.coupling.apply_transpose(motor)

    def added_to(self, torque, reference, phi, limits):
        """``torque + torque(reference, phi)`` clamped to ``+-limits`` (N m, lists of floats): the cable servo's
        output, within the joints' effort limits as the PID's own."""
        if KERNEL is not None:
            constants, apply_ops, transpose_ops = self._kernel_tables
            return KERNEL.friction_compensated(torque, reference, phi, constants, apply_ops, transpose_ops, limits)
        return [max(-m, min(m, a + b)) for a, b, m in zip(torque, self.torque(reference, phi), limits)]
