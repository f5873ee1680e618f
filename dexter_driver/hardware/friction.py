"""Link-side friction with hysteresis: Dahl's model, per joint, on plain floats.

Dahl (1968) with exponent 1, written in the joint displacement ``x``::

    dF/dx = sigma * (1 - F / Fc * sgn(dx))

``Fc`` is the Coulomb torque and ``sigma`` the rest (presliding) stiffness. A
long motion in one direction drives ``F`` to ``Fc sgn(dx)``, Coulomb's
friction; a reversal first unloads ``F`` along a spring of slope ``2 sigma``,
then slides again: the hysteresis loop that makes a joint stop at a point
that depends on the way it came. At rest ``F`` keeps its last value, which is
what holds the link off the spring's equilibrium.

Over one step of displacement ``dx`` the equation has the exact solution
``F' = s Fc + (F - s Fc) exp(-sigma |dx| / Fc)``, ``s = sgn(dx)``: the update
is a function of the displacement alone (rate-independent, like the model),
cannot overshoot ``+-Fc`` and is stable for any step.
"""

import math

import numpy as np

from .servo_kernel import KERNEL, doubles


class DahlFriction:
    """Dahl friction torques of ``n`` joints driven by their positions.

    Parameters
    ----------
    coulomb : array_like
        Coulomb torque ``Fc`` per joint, N m (>= 0; 0 switches the joint's friction off).
    stiffness : array_like
        Rest stiffness ``sigma`` per joint, N m / rad (> 0 where ``Fc`` > 0).
    """

    def __init__(self, coulomb, stiffness):
        coulomb = np.asarray(coulomb, dtype=float)
        stiffness = np.asarray(stiffness, dtype=float)
        if coulomb.shape != stiffness.shape or coulomb.ndim != 1:
            raise ValueError(f"Dahl friction needs one Coulomb torque and one stiffness per joint, got shapes "
                             f"{coulomb.shape} and {stiffness.shape}")
        if not (np.all(np.isfinite(coulomb)) and np.all(coulomb >= 0.0)):
            raise ValueError(f"Dahl Coulomb torques must be finite and >= 0 N m, got {coulomb.tolist()}")
        active = coulomb > 0.0
        if not (np.all(np.isfinite(stiffness)) and np.all(stiffness[active] > 0.0)):
            raise ValueError(f"Dahl rest stiffness must be finite and > 0 N m/rad where the Coulomb torque is "
                             f"> 0, got {stiffness.tolist()}")
        self.n = coulomb.size
        self.coulomb = coulomb
        self.stiffness = stiffness
        # Per active joint: (index, Fc, sigma / Fc).
        self._active = [(j, float(coulomb[j]), float(stiffness[j] / coulomb[j])) for j in np.flatnonzero(active)]
        self._kernel_active = doubles(self._active)
        self._torque = [0.0] * self.n
        self._last = None

    def reset(self, q, torque=None):
        """Start at positions ``q`` (rad) with friction torques ``torque`` (N m, default 0)."""
        self._last = [float(v) for v in q]
        self._torque = [0.0] * self.n if torque is None else [float(v) for v in torque]

    @property
    def torque(self):
        """Current friction torque per joint, N m, in the sense of the motion it resists (a copy)."""
        return list(self._torque)

    def update(self, q):
        """Advance to positions ``q`` (rad, sequence of floats); returns the friction torques (N m).

        The returned list is the model's own state: read it, do not change it.
        The torque acts against the motion: apply ``-F`` to the joint.
        """
        last, torque = self._last, self._torque
        if KERNEL is not None:
            KERNEL.dahl_update(q, last, torque, self._kernel_active)
            self._last = list(q)
            return torque
        exp = math.exp
        for j, fc, rate in self._active:
            dx = q[j] - last[j]
            if dx > 0.0:
                torque[j] = fc + (torque[j] - fc) * exp(-rate * dx)
            elif dx < 0.0:
                torque[j] = -fc + (torque[j] + fc) * exp(rate * dx)
        self._last = list(q)
        return torque

    @staticmethod
    def loop_peak(coulomb, stiffness, amplitude):
        """Peak torque of the steady hysteresis loop under ``x = A sin(w t)``: ``Fc tanh(A sigma / Fc)``, N m."""
        return coulomb * math.tanh(amplitude * stiffness / coulomb)

    @staticmethod
    def loop_energy(coulomb, stiffness, amplitude):
        """Energy dissipated per cycle of the steady loop of amplitude ``A`` (rad), J: the loop's area.

        Twice the area under the rising branch ``F(x) = Fc - (F_top + Fc) exp(-(x + A) sigma / Fc)``
        from ``-A`` to ``A``: ``4 A Fc - 2 (Fc / sigma) (Fc + F_top) (1 - exp(-2 A sigma / Fc))``.
        """
        x0 = coulomb / stiffness
        top = DahlFriction.loop_peak(coulomb, stiffness, amplitude)
        return 4.0 * amplitude * coulomb - 2.0 * x0 * (coulomb + top) * (1.0 - math.exp(-2.0 * amplitude / x0))
