"""Static and modal consequences of the elastic transmissions (pure numpy, not on the servo path).

Statics. With the motors held at ``phi`` by the servo, the links rest where
``C^T K (phi - C q) = g(q) - J^T F`` (``F`` an external wrench on the end
effector; :mod:`dexter_driver.hardware.transmission` for the symbols). A small change ``dF`` of the
wrench moves them by ``dq = (C^T K C)^-1 J^T dF`` to first order, and the end
effector by::

    dx = J (C^T K C)^-1 J^T dF

which is the formula of the issue, with ``K = diag(K_i)`` the stiffness of
each transmission on its joint side (N m per rad of ``phi_i - (C q)_i``, the
motor-shaft stiffness being ``K_i / k_i^2``). ``(C^T K C)^-1 = C^-1 K^-1 C^-T``:
a joint torque is carried by the cables ``C^-T tau``, which stretch by
``K^-1 C^-T tau``, which the links follow through ``C^-1``. The first-order
formula leaves out the gravity stiffness ``dg/dq`` (the change of the load
with the sag itself); it vanishes for the pitch joints of an arm stretched
horizontally and :func:`equilibrium` solves the full nonlinear balance.

Modes. Linearised about rest, links of inertia ``M`` and motors of inertia
``B`` on the springs ``K`` vibrate at the generalised eigenvalues of
``[[C^T K C, -C^T K], [-K C, K]]`` against ``blockdiag(M, B)``; one
transmission alone, with the link inertia ``J`` it sees, rings at
``w = sqrt(K (1/J + 1/B))`` (motor free) or ``sqrt(K / J)`` (motor locked).
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg

GRAVITY_M_S2 = 9.81


def joint_compliance(stiffness, coupling):
    """``(C^T K C)^-1`` (rad / N m), shape (n, n).

    Parameters
    ----------
    stiffness : array_like
        ``K_i``, N m / rad on the joint side.
    coupling : numpy.ndarray
        ``C``, (n, n) unit lower triangular.
    """
    C = np.asarray(coupling, dtype=float)
    inverse = scipy.linalg.solve_triangular(C, np.eye(C.shape[0]), lower=True, unit_diagonal=True)
    return inverse @ np.diag(1.0 / np.asarray(stiffness, dtype=float)) @ inverse.T


def joint_deflection(torque, stiffness, coupling):
    """Link deflection ``(C^T K C)^-1 tau`` (rad) under joint torques ``tau`` (N m), motors held."""
    return joint_compliance(stiffness, coupling) @ np.asarray(torque, dtype=float)


def static_deflection(jacobian, wrench, stiffness, coupling):
    """End-effector displacement ``J (C^T K C)^-1 J^T F`` under a wrench ``F``, motors held.

    Parameters
    ----------
    jacobian : array_like
        (6, n) geometric Jacobian (m/rad and rad/rad), or its first 3 rows with a force-only ``wrench``.
    wrench : array_like
        Force (N) and moment (N m) about the end-effector origin, base frame; (6,) or (3,).
    stiffness, coupling
        As :func:`joint_compliance`.

    Returns
    -------
    numpy.ndarray
        Displacement of the end effector: metres (and rad for the angular rows).
    """
    J = np.asarray(jacobian, dtype=float)
    return J @ joint_compliance(stiffness, coupling) @ (J.T @ np.asarray(wrench, dtype=float))


def pre_deflected_reference(q_goal, load, stiffness, coupling):
    """Encoder reference (rad) that rests the links at ``q_goal`` under the joint torques ``load`` (N m).

    At rest ``C^T K C (q_enc - q) = load(q)``; with ``q = q_goal`` this gives the
    reference in closed form, ``q_goal + (C^T K C)^-1 load(q_goal)``: the servo holds
    the motors that much beyond the goal and the cables' stretch brings the links
    back onto it (friction aside, which leaves them within its band).
    """
    q_goal = np.asarray(q_goal, dtype=float)
    return q_goal + joint_deflection(load(q_goal), stiffness, coupling)


def point_mass_wrench(mass, point, origin, gravity=GRAVITY_M_S2):
    """Wrench (N, N m) about ``origin`` of the weight of ``mass`` (kg) at ``point`` (m, base frame, z up)."""
    force = np.array([0.0, 0.0, -float(mass) * gravity])
    return np.concatenate([force, np.cross(np.asarray(point, dtype=float) - np.asarray(origin, dtype=float), force)])


def ringing_frequency(stiffness, link_inertia, motor_inertia=None):
    """Per-transmission natural frequency, rad/s: ``sqrt(K (1/J + 1/B))``, or ``sqrt(K/J)`` without ``B``."""
    inverse = 1.0 / np.asarray(link_inertia, dtype=float)
    if motor_inertia is not None:
        inverse = inverse + 1.0 / np.asarray(motor_inertia, dtype=float)
    return np.sqrt(np.asarray(stiffness, dtype=float) * inverse)


def modal_frequencies(mass_matrix, stiffness, coupling, motor_inertia=None, link_stiffness=None):
    """Undamped natural frequencies (rad/s, ascending) of links and motors on the springs.

    Parameters
    ----------
    mass_matrix : array_like
        Link inertia ``M(q)``, (n, n).
    stiffness, coupling
        As :func:`joint_compliance`.
    motor_inertia : array_like, optional
        Reflected motor inertia ``B`` (kg m^2); without it the motors are locked (n modes, not 2n).
    link_stiffness : array_like, optional
        (n, n) extra stiffness on the links (e.g. a servo or friction's rest stiffness), N m / rad.
    """
    M = np.asarray(mass_matrix, dtype=float)
    C = np.asarray(coupling, dtype=float)
    K = np.diag(np.asarray(stiffness, dtype=float))
    links = C.T @ K @ C + (0.0 if link_stiffness is None else np.asarray(link_stiffness, dtype=float))
    if motor_inertia is None:
        values = scipy.linalg.eigh(links, M, eigvals_only=True)
    else:
        n = M.shape[0]
        stiff = np.block([[links, -C.T @ K], [-K @ C, K]])
        mass = np.zeros((2 * n, 2 * n))
        mass[:n, :n] = M
        mass[n:, n:] = np.diag(np.asarray(motor_inertia, dtype=float))
        values = scipy.linalg.eigh(stiff, mass, eigvals_only=True)
    return np.sqrt(np.clip(values, 0.0, None))


@dataclass(frozen=True)
class Equilibrium:
    """Outcome of :func:`equilibrium`.

    Attributes
    ----------
    success : bool
    q : numpy.ndarray
        Link angles at rest, rad.
    iterations : int
    residual : float
        Largest joint-torque imbalance left, N m.
    reason : str
        Why it failed, "" on success.
    """

    success: bool
    q: np.ndarray
    iterations: int
    residual: float
    reason: str = ""


def equilibrium(q_encoder, load, stiffness, coupling, tolerance=1e-9, max_iterations=50):
    """Links at rest under ``load(q)`` with the motors at ``phi = C q_encoder`` (no stretch at ``q_encoder``).

    Solves ``C^T K C (q_encoder - q) = load(q)`` by fixed-point iteration
    ``q <- q_encoder - (C^T K C)^-1 load(q)``, which converges while the load
    changes with ``q`` much less than the transmissions resist (``|dload/dq| << K``).

    Parameters
    ----------
    q_encoder : array_like
        The joint angles the encoders read, rad.
    load : callable
        ``load(q) -> joint torques`` the links need at rest (e.g. gravity), N m.
    tolerance : float
        Step size (rad) at which to stop.
    max_iterations : int

    Returns
    -------
    Equilibrium
    """
    q_encoder = np.asarray(q_encoder, dtype=float)
    compliance = joint_compliance(stiffness, coupling)
    C = np.asarray(coupling, dtype=float)
    stiff = C.T @ np.diag(np.asarray(stiffness, dtype=float)) @ C
    q = q_encoder.copy()
    for iteration in range(1, max_iterations + 1):
        new = q_encoder - compliance @ np.asarray(load(q), dtype=float)
        if not np.all(np.isfinite(new)):
            return Equilibrium(False, q, iteration, float("inf"), "load returned a non-finite torque")
        step = float(np.max(np.abs(new - q)))
        q = new
        if step <= tolerance:
            residual = float(np.max(np.abs(stiff @ (q_encoder - q) - np.asarray(load(q), dtype=float))))
            return Equilibrium(True, q, iteration, residual)
    residual = float(np.max(np.abs(stiff @ (q_encoder - q) - np.asarray(load(q), dtype=float))))
    return Equilibrium(False, q, max_iterations, residual,
                       f"no rest position within {max_iterations} iterations (last step {step:.3g} rad): the load "
                       f"changes with the sag as fast as the transmissions resist it")


class StaticCompensation:
    """Static compensation of the elastic joints: encoder references that rest the links on their goal.

    The controller's side of :func:`pre_deflected_reference`, with the compliance
    formed once: a reference ``q`` of the links becomes the encoder reference
    ``q + (C^T K C)^-1 load(q)``, and an encoder reading ``q_enc`` stands for
    the links at ``q`` solving ``q = q_enc - (C^T K C)^-1 load(q)``.

    Parameters
    ----------
    stiffness, coupling
        As :func:`joint_compliance`.
    load : callable
        ``load(q) -> joint torques`` (N m) the links need at rest, e.g. gravity with the known payload.
    """

    def __init__(self, stiffness, coupling, load):
        self.compliance = joint_compliance(stiffness, coupling)
        self.load = load

    @classmethod
    def from_config(cls, config, load):
        """The compensation of a robot configuration's transmissions (stiffness and routing)."""
        from .transmission_params import parameters_from_config

        params, coupling = parameters_from_config(config)
        return cls(params.stiffness, coupling.matrix(), load)

    def deflection(self, q):
        """``(C^T K C)^-1 load(q)``: how far the links rest short of the encoder reading, rad."""
        return self.compliance @ np.asarray(self.load(q), dtype=float)

    def encoder_reference(self, q):
        """Encoder reference (rad) that rests the links at ``q`` (rad)."""
        q = np.asarray(q, dtype=float)
        return q + self.deflection(q)

    def links(self, q_encoder, iterations=4):
        """The links (rad) an encoder reading ``q_encoder`` (rad) stands for at rest.

        Fixed-point steps of :func:`equilibrium`; each shrinks the error by about ``|dload/dq| / K``
        (3 % on the Dexter stretched horizontally with its payload, where the first step is 3.5e-4 rad
        off), so four leave it below 1e-8 rad, far under an encoder count (3e-6 rad).
        """
        q_encoder = np.asarray(q_encoder, dtype=float)
        q = q_encoder
        for _ in range(iterations):
            q = q_encoder - self.deflection(q)
        return q
