"""Elastic, coupled transmissions of the Dexter: motors, reducers, cables or gears, friction.

Spong's elastic-joint model with the cable coupling ``C`` (see :mod:`dexter_model.coupling`).
Per transmission ``i`` the state is the *transmission angle* ``phi_i``: the
motor shaft angle ``theta_i`` divided by the reduction ``k_i`` (rad, joint
side), and its rate ``omega_i``. Everything below is expressed on the joint
side of the reducer (N m, rad, kg m^2), the motor-shaft data of the
configuration being reflected through it: inertia ``B = k^2 J_m``, viscous
friction ``Fv = k^2 b_m``, Coulomb friction ``fc = k tau_cm``.

Equations (``q`` the true link angles, PyBullet's state)::

    stretch      delta   = phi - C q                                rad
    cable torque tau_s   = K delta + D (omega - C qd)                N m
    links        M(q) qdd + c(q, qd) + g(q) = C^T tau_s - F_dahl    (PyBullet)
    motors       B omegad = u - tau_s - Fv omega - fc sgn(omega)
    servo        u = C^-T tau_pid, |u_i| <= effort limit_i          (motor torques for the joint torques)
    encoders     theta = k phi, read as q_enc = C^-1 phi            (what the driver reports)

Signs: ``phi``, ``q``, ``tau`` positive about each joint's z axis; a positive
stretch pulls the link forward (positive link torque) and the motor back.

Integration at the control period ``h`` is symplectic (semi-implicit) Euler of
the whole motor + link system: the cable torque is evaluated once per step at
the positions and velocities of the step's start and applied over the step to
both sides; PyBullet advances the links by semi-implicit Euler and this model
the motors, velocity first and position with the new velocity::

    omega' = (B omega + h (u - tau_s)) / (B + h Fv)      viscous friction implicit
    omega' -> 0 if |omega'| <= h fc / (B + h Fv), else omega' - sgn(omega') h fc / (B + h Fv)
    phi'   = phi + h omega'

Coulomb friction enters as an impulse bounded by what would stop the motor
(stick without chatter). Undamped, the scheme keeps a modified energy exactly
and the true energy within ``O(h w)`` of it (no drift), for ``h w < 2`` on the
highest mode ``w``; it rings at ``(2/h) asin(h w / 2)``, 0.7 % fast at
``h w = 0.4`` and 13 % at ``h w = 1.5``, the largest :func:`check_step` accepts
(a margin of 25 % to the stability limit).
"""

import enum
import math

import numpy as np

from dexter_model.transmission_params import (  # noqa: F401 - the model's data, re-exported
    DriveKind, TransmissionConfigError, TransmissionParameters, parameters_from_config)

from .friction import DahlFriction
from .servo_kernel import KERNEL, coupling_ops, doubles

MAX_STEP_OMEGA = 1.5  # largest h * w accepted; symplectic Euler is stable below 2


class Transmission(str, enum.Enum):
    """What the driver simulates between the motors and the links (its ``transmission`` parameter)."""

    CABLE = "cable"  # the Dexter: elastic, coupled cables (J2..J7) and gears (J0, J1), motor-side encoders
    RIGID = "rigid"  # an ideal arm: the encoders read the links, the torques act on them


def stop_taper_s(config, transmission):
    """Seconds over which a controlled stop's deceleration fades out on ``transmission``: the cable
    arm's ``transmission.stop_taper_s`` (against its ringing); the rigid arm stops at full deceleration."""
    if Transmission(transmission) is Transmission.RIGID:
        return 0.0
    return float(config["transmission"].get("stop_taper_s", 0.0))


def check_step(params, period, link_inertia=None, names=None):
    """Refuse a control period too long for the stiffest transmission.

    Per transmission the estimate ``w = sqrt(K (1/B + 1/J))`` (motor against
    link, ``J`` the link inertia seen by the transmission; motor alone when
    ``link_inertia`` is not given) must satisfy ``h w <= 1.5``. The coupled
    modes of the whole arm can lie higher than these per-transmission
    estimates: :func:`dexter_model.transmission_statics.modal_frequencies` gives them for a pose.

    Raises
    ------
    TransmissionConfigError
        Naming the joint, its ``h w`` and the limit.
    """
    inverse = 1.0 / params.reflected_inertia
    if link_inertia is not None:
        inverse = inverse + 1.0 / np.asarray(link_inertia, dtype=float)
    omega = np.sqrt(params.stiffness * inverse)
    worst = int(np.argmax(omega))
    if period * omega[worst] > MAX_STEP_OMEGA:
        name = names[worst] if names is not None else f"joint {worst}"
        raise TransmissionConfigError(
            f"transmission.joints.{name}.stiffness_nm_per_rad = {params.stiffness[worst]:g}: its mode at "
            f"{omega[worst]:.0f} rad/s needs a control period <= {MAX_STEP_OMEGA / omega[worst] * 1e3:.3f} ms "
            f"(h w <= {MAX_STEP_OMEGA}), the period is {period * 1e3:.3f} ms")
    return omega


class TransmissionModel:
    """Motor-side state of all transmissions, advanced one control period per :meth:`step`.

    The per-step path works on lists of floats (eight joints: several times
    cheaper than numpy).

    Parameters
    ----------
    params : TransmissionParameters
    coupling : Coupling
    period : float
        Control period ``h``, s.
    """

    def __init__(self, params, coupling, period):
        self.params = params
        self.coupling = coupling
        self.n = coupling.n
        self.period = h = float(period)
        B, Fv, fc = params.reflected_inertia, params.reflected_viscous, params.reflected_coulomb
        denominator = B + h * Fv
        # Per transmission: (K, D, B, u limit, 1 / (B + h Fv), Coulomb impulse in velocity).
        self._constants = list(zip(params.stiffness.tolist(), params.damping.tolist(), B.tolist(),
                                   params.torque_limit.tolist(), (1.0 / denominator).tolist(),
                                   (h * fc / denominator).tolist()))
        self.friction = DahlFriction(params.link_coulomb, params.dahl_stiffness)
        self._coupled = not coupling.identity
        self._kernel_constants = doubles(self._constants)
        self._kernel_ops = tuple(coupling_ops(coupling, kind) for kind in ("solve_transpose", "apply", "apply_transpose")
                                 ) if self._coupled else None
        self.reset([0.0] * self.n)

    @classmethod
    def from_config(cls, config, period, link_inertia=None):
        """The model of a robot configuration at control period ``period`` (s).

        Parameters
        ----------
        config : dict
            Full robot configuration (``transmission``, ``encoders``, ``limits``, ``joints``).
        period : float
            Control period, s.
        link_inertia : array_like, optional
            Smallest link inertia seen by each transmission, kg m^2, for the step check
            (see :func:`check_step`); the motors alone are checked without it.

        Raises
        ------
        TransmissionConfigError
            A missing key, a value out of its range or a period too long (named, with the limit).
        """
        if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0.0):
            raise TransmissionConfigError(f"control period must be a finite number > 0 s, got {period!r}")
        params, coupling = parameters_from_config(config)
        check_step(params, period, link_inertia, [j["name"] for j in config["joints"]])
        return cls(params, coupling, period)

    # --- state -------------------------------------------------------------------

    def reset(self, q, qd=None, link_load=None):
        """Place the transmissions on links at ``q`` (rad) moving at ``qd`` (rad/s, default 0).

        ``link_load`` (N m per joint, e.g. the gravity torque at ``q``) is held by
        stretched cables, ``delta = K^-1 C^-T load``, so that the links start in
        equilibrium; the friction starts unloaded.
        """
        q = [float(v) for v in q]
        qd = [0.0] * self.n if qd is None else [float(v) for v in qd]
        phi = self.coupling.apply(q)
        if link_load is not None:
            tension = self.coupling.solve_transpose([float(v) for v in link_load])
            phi = [p + t / k for p, t, k in zip(phi, tension, self.params.stiffness.tolist())]
        self._phi = phi
        self._omega = self.coupling.apply(qd)
        self._cable = [0.0] * self.n
        self._motor_torque = [0.0] * self.n
        self.friction.reset(q)

    @property
    def phi(self):
        """Transmission angles ``theta / k``, rad (a copy)."""
        return list(self._phi)

    @property
    def omega(self):
        """Transmission angle rates, rad/s (a copy)."""
        return list(self._omega)

    @property
    def motor_angle(self):
        """Motor shaft angles ``theta = k phi``, rad."""
        return (np.asarray(self._phi) * self.params.reduction).tolist()

    @property
    def cable_torque(self):
        """Cable (or gear) torques ``tau_s`` of the last step, N m (a copy)."""
        return list(self._cable)

    @property
    def motor_torque(self):
        """Motor torques ``u`` of the last step after saturation, N m on the joint side (a copy)."""
        return list(self._motor_torque)

    def joint_reading(self, phi=None):
        """Joint angles ``C^-1 phi`` the encoders stand for (default: the current ``phi``), rad."""
        return self.coupling.solve(self._phi if phi is None else phi)

    def stretch(self, q):
        """Cable stretch ``phi - C q`` at link angles ``q``, rad."""
        return [p - s for p, s in zip(self._phi, self.coupling.apply(q))]

    def stored_energy(self, q):
        """Motor kinetic plus cable potential energy at link angles ``q``, J (the link side is PyBullet's)."""
        B = self.params.reflected_inertia
        K = self.params.stiffness
        delta = np.asarray(self.stretch(q))
        return float(0.5 * np.sum(B * np.square(self._omega)) + 0.5 * np.sum(K * delta * delta))

    # --- servo path --------------------------------------------------------------------

    def step(self, torque, q, qd):
        """Advance the motors by one period under the servo's joint torques.

        Parameters
        ----------
        torque : sequence of float
            Joint torques asked by the servo (PID output), N m.
        q, qd : sequence of float
            True link angles (rad) and rates (rad/s) at the start of the step.

        Returns
        -------
        list of float
            Link torques to apply over the step, N m: ``C^T tau_s - F_dahl``.
        """
        if KERNEL is not None:
            friction = self.friction.update(q)
            link, self._cable, self._motor_torque = KERNEL.transmission_step(
                torque, q, qd, self._phi, self._omega, self._kernel_constants, self.period, self._kernel_ops, friction)
            return link
        coupling = self.coupling
        if self._coupled:
            u = coupling.solve_transpose(torque)
            s = coupling.apply(q)
            sd = coupling.apply(qd)
        else:
            u, s, sd = torque, q, qd
        h = self.period
        phi, omega = self._phi, self._omega
        cable, applied = [], []
        for i, (ui, si, sdi, p, w, (K, D, B, limit, inverse, impulse)) in enumerate(
                zip(u, s, sd, phi, omega, self._constants)):
            ui = limit if ui > limit else (-limit if ui < -limit else ui)
            ts = K * (p - si) + D * (w - sdi)
            w = (B * w + h * (ui - ts)) * inverse
            if w > impulse:
                w -= impulse
            elif w < -impulse:
                w += impulse
            else:
                w = 0.0
            omega[i] = w
            phi[i] = p + h * w
            cable.append(ts)
            applied.append(ui)
        self._cable, self._motor_torque = cable, applied
        friction = self.friction.update(q)
        link = coupling.apply_transpose(cable) if self._coupled else cable
        return [t - f for t, f in zip(link, friction)]
