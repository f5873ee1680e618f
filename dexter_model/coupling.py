"""Cable coupling of the Dexter transmissions: the matrix ``C`` of ``theta = k * (C q + delta)``.

The motors of J2..J7 sit on link 1; each of their cables runs over idler
pulleys on the axes of the proximal cable joints it crosses before it wraps
its own joint pulley. With the motors held still, turning a crossed joint
``j`` by ``dq`` winds the cable of joint ``i`` on the idler by ``r dq``, which
turns joint ``i`` by ``-c_ij dq`` (equal idler and joint pulley radii). So the
transmission angle of joint ``i`` (its motor angle over its reduction,
``phi_i = theta_i / k_i``) is ``phi_i = q_i + sum_j c_ij q_j + delta_i``,
``delta`` the stretch of the cables: ``phi = C q + delta`` with ``C`` unit lower
triangular, ``c_ij = +1`` for a cable that wraps the idler as an open loop
and ``-1`` for one crossed in a figure of eight.

Power balance gives the torques: ``tau_q = C^T tau_s`` on the links for cable
torques ``tau_s`` (N m at the joint side of each transmission), and a joint
torque ``tau`` asked of the servo is produced by the motor torques
``u = C^-T tau``.

The per-step products run on plain floats over the non-zero entries only
(nine for the Dexter), by forward and backward substitution: no inverse is
ever formed on the servo path.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Crossing:
    """One cable crossing: the cable of joint ``cable`` wraps the idler of joint ``joint`` with sign ``sign``."""

    cable: int
    joint: int
    sign: float


class Coupling:
    """Unit lower-triangular cable coupling ``C`` over ``n`` joints.

    Parameters
    ----------
    n : int
        Number of joints.
    crossings : sequence of Crossing
        The off-diagonal entries; ``joint < cable`` for each.
    """

    def __init__(self, n, crossings=()):
        self.n = int(n)
        crossings = tuple(crossings)
        seen = set()
        for c in crossings:
            if not 0 <= c.joint < c.cable < self.n:
                raise ValueError(f"crossing of cable {c.cable} over joint {c.joint}: a cable only crosses "
                                 f"proximal joints (0 <= joint < cable < {self.n})")
            if (c.cable, c.joint) in seen:
                raise ValueError(f"crossing of cable {c.cable} over joint {c.joint} given twice")
            seen.add((c.cable, c.joint))
        self.crossings = tuple(sorted(crossings, key=lambda c: (c.cable, c.joint)))
        # Per cable i: the (j, c_ij) it crosses, in increasing i (forward substitution order).
        rows = [[] for _ in range(self.n)]
        # Per joint j: the (i, c_ij) of the cables crossing it (columns, for C^T).
        cols = [[] for _ in range(self.n)]
        for c in self.crossings:
            rows[c.cable].append((c.joint, float(c.sign)))
            cols[c.joint].append((c.cable, float(c.sign)))
        self._rows = [tuple(r) for r in rows]
        self._cols = [tuple(c) for c in cols]
        self._coupled_rows = [(i, r) for i, r in enumerate(self._rows) if r]
        self._coupled_cols = [(j, c) for j, c in enumerate(self._cols) if c]

    @property
    def identity(self):
        """True when no cable crosses any joint (``C = I``)."""
        return not self.crossings

    def matrix(self):
        """``C`` as a dense (n, n) numpy array."""
        C = np.eye(self.n)
        for c in self.crossings:
            C[c.cable, c.joint] = c.sign
        return C

    # --- plain-float products (servo path) -----------------------------------

    def operations(self, kind):
        """The steps of one product as ``(target, source, c)``, in the order the method below takes them:
        ``out[target] += c * in[source]`` for ``apply`` and ``apply_transpose`` (the input unchanged),
        ``out[target] -= c * out[source]`` for ``solve`` and ``solve_transpose`` (the substitutions).
        A compiled servo path performs them in that order, to give the same bits."""
        if kind in ("apply", "solve"):
            return [(i, j, c) for i, row in self._coupled_rows for j, c in row]
        if kind == "apply_transpose":
            return [(j, i, c) for j, col in self._coupled_cols for i, c in col]
        if kind == "solve_transpose":
            return [(j, i, c) for j, col in reversed(self._coupled_cols) for i, c in col]
        raise ValueError(f"kind must be apply, solve, apply_transpose or solve_transpose, got {kind!r}")

    def apply(self, q):
        """``C q`` for a list of floats: transmission angles of the link angles (no stretch)."""
        out = list(q)
        for i, row in self._coupled_rows:
            acc = out[i]
            for j, c in row:
                acc += c * q[j]
            out[i] = acc
        return out

    def solve(self, phi):
        """``C^-1 phi`` by forward substitution: the joint angles a set of transmission angles means."""
        q = list(phi)
        for i, row in self._coupled_rows:
            acc = q[i]
            for j, c in row:
                acc -= c * q[j]
            q[i] = acc
        return q

    def apply_transpose(self, tau):
        """``C^T tau``: the link torques of the cable torques ``tau``."""
        out = list(tau)
        for j, col in self._coupled_cols:
            acc = out[j]
            for i, c in col:
                acc += c * tau[i]
            out[j] = acc
        return out

    def solve_transpose(self, tau):
        """``C^-T tau`` by backward substitution: the motor torques that produce the joint torques ``tau``."""
        u = list(tau)
        for j, col in reversed(self._coupled_cols):
            acc = u[j]
            for i, c in col:
                acc -= c * u[i]
            u[j] = acc
        return u

    @classmethod
    def from_routing(cls, routing, joint_names, cable_joints):
        """Coupling from the ``transmission.routing`` section of the configuration.

        Parameters
        ----------
        routing : dict or None
            ``{cable joint name: {crossed joint name: +1 or -1}}``.
        joint_names : sequence of str
            Joint names in chain order.
        cable_joints : collection of str
            Names of the cable-driven joints: only these carry or are crossed by cables.

        Raises
        ------
        ValueError
            Naming the offending entry and the rule it breaks.
        """
        index = {name: i for i, name in enumerate(joint_names)}
        crossings = []
        for cable, crossed in (routing or {}).items():
            where = f"transmission.routing.{cable}"
            if cable not in index:
                raise ValueError(f"{where}: unknown joint '{cable}' (joints: {', '.join(joint_names)})")
            if cable not in cable_joints:
                raise ValueError(f"{where}: {cable} is not cable-driven, it has no cable to route")
            if not isinstance(crossed, dict):
                raise ValueError(f"{where} must map crossed joint names to +1 or -1, got {crossed!r}")
            for joint, sign in crossed.items():
                entry = f"{where}.{joint}"
                if joint not in index:
                    raise ValueError(f"{entry}: unknown joint '{joint}' (joints: {', '.join(joint_names)})")
                if joint not in cable_joints:
                    raise ValueError(f"{entry}: {joint} is not cable-driven; cables cross only the cable joints "
                                     f"between the motors on link 1 and their own joint")
                if index[joint] >= index[cable]:
                    raise ValueError(f"{entry}: a cable crosses only proximal joints, {joint} is not before {cable}")
                if isinstance(sign, bool) or sign not in (1, -1):
                    raise ValueError(f"{entry} must be +1 (open loop over the idler) or -1 (figure of eight), "
                                     f"got {sign!r}")
                crossings.append(Crossing(index[cable], index[joint], float(sign)))
        return cls(len(joint_names), crossings)
