"""Fused forward kinematics, Jacobian and elbow gradient of a DH chain, as generated straight-line code.

The same quantities as :class:`dexter_model.RobotModel`, built from its DH arrays
(the model stays the single source of truth and the tests compare the two),
but unrolled into plain-float code: for an 8-joint arm one call costs a few
microseconds where the vectorised numpy model costs tens, which matters in
the IK iterations and in the state publisher at 250 Hz.
"""

from __future__ import annotations

import math

import numpy as np

from .kernel_codegen import generate_frames, generate_jacobian

_VERTICAL_EPS = 1e-6  # as dexter_model.elbow: reference axis x when u is this close to vertical

# ---------------------------------------------------------------------------
# Fused kernel
# ---------------------------------------------------------------------------


def _affine(T):
    """(x, y, z, p) columns of a 4x4 transform as tuples of floats."""
    T = np.asarray(T, dtype=float)
    return tuple(tuple(float(v) for v in T[:3, c]) for c in range(4))


class FusedKernel:
    """Forward kinematics, geometric Jacobian and elbow gradient in one pass.

    Built from the DH arrays of a :class:`dexter_model.RobotModel` (``a``,
    ``d``, ``alpha``, ``theta_offset``, ``prismatic``, ``base``, ``tool``,
    ``elbow_frames``) and evaluated on plain Python floats, which for a
    chain of a few joints is several times faster than any sequence of numpy
    calls. The numpy-facing methods :meth:`fk`, :meth:`jacobian` and
    :meth:`elbow` mirror the model's and exist to test the kernel against it.
    """

    def __init__(self, model):
        self.n = model.n
        self.a = [float(v) for v in model.a]
        self.d = [float(v) for v in model.d]
        self.ca = [float(v) for v in np.cos(model.alpha)]
        self.sa = [float(v) for v in np.sin(model.alpha)]
        self.offset = [float(v) for v in model.theta_offset]
        self.prismatic = [bool(v) for v in model.prismatic]
        self.base = _affine(model.base)
        self.tool = _affine(model.tool)
        self.has_tool = not np.allclose(model.tool, np.eye(4), rtol=0.0, atol=0.0)
        self.elbow_frames = tuple(model.elbow_frames) if model.elbow_frames else None
        if self.elbow_frames:
            # points S, E, W with their frame index, farthest from the base first
            self._elbow_order = sorted(range(3), key=lambda i: -self.elbow_frames[i])
        self.source = generate_frames(self)
        namespace = {"cos": math.cos, "sin": math.sin}
        exec(compile(self.source, f"<FusedKernel {model.name} frames>", "exec"), namespace)
        self.frames = namespace["frames"]
        self.jacobian_source = generate_jacobian(self, False)
        exec(compile(self.jacobian_source, f"<FusedKernel {model.name} jacobian>", "exec"), namespace)
        self.jacobian_all = namespace["jacobian"]
        if self.elbow_frames:
            self.jacobian_elbow_source = generate_jacobian(self, True)
            exec(compile(self.jacobian_elbow_source, f"<FusedKernel {model.name} jacobian_elbow>", "exec"),
                 namespace)
            self.jacobian_elbow = namespace["jacobian"]

    # --- core (plain floats) -------------------------------------------

    def frames_generic(self, q):
        """Origins and z axes of DH frames 0..n and the end-effector pose.

        The loop over the DH rows that :meth:`frames` unrolls; kept as the
        reference the generated code is tested against.

        Parameters
        ----------
        q : sequence of float
            Joint vector (SI).

        Returns
        -------
        tuple
            ``(O, Z, R, p)``: ``O`` list of the n+1 frame origins, ``Z`` list of
            the n+1 frame z axes (3-tuples), ``R`` the end-effector rotation
            as a 9-tuple of its columns ``(x, y, z)`` and ``p`` its position
            (tool applied).
        """
        (xx, xy, xz), (yx, yy, yz), (zx, zy, zz), (px, py, pz) = self.base
        O = [(px, py, pz)]
        Z = [(zx, zy, zz)]
        cos, sin = math.cos, math.sin
        a, d, ca, sa, off, pri = self.a, self.d, self.ca, self.sa, self.offset, self.prismatic
        for i in range(self.n):
            if pri[i]:
                t = off[i]
                di = d[i] + q[i]
            else:
                t = q[i] + off[i]
                di = d[i]
            ct = cos(t)
            st = sin(t)
            c = ca[i]
            s = sa[i]
            ai = a[i]
            ux = ct * yx - st * xx
            uy = ct * yy - st * xy
            uz = ct * yz - st * xz
            xx, xy, xz = ct * xx + st * yx, ct * xy + st * yy, ct * xz + st * yz
            px += ai * xx + di * zx
            py += ai * xy + di * zy
            pz += ai * xz + di * zz
            yx, yy, yz, zx, zy, zz = (
                c * ux + s * zx, c * uy + s * zy, c * uz + s * zz,
                c * zx - s * ux, c * zy - s * uy, c * zz - s * uz,
            )
            O.append((px, py, pz))
            Z.append((zx, zy, zz))
        if self.has_tool:
            (txx, txy, txz), (tyx, tyy, tyz), (tzx, tzy, tzz), (tpx, tpy, tpz) = self.tool
            px, py, pz = (px + xx * tpx + yx * tpy + zx * tpz,
                          py + xy * tpx + yy * tpy + zy * tpz,
                          pz + xz * tpx + yz * tpy + zz * tpz)
            xx, xy, xz, yx, yy, yz, zx, zy, zz = (
                xx * txx + yx * txy + zx * txz, xy * txx + yy * txy + zy * txz, xz * txx + yz * txy + zz * txz,
                xx * tyx + yx * tyy + zx * tyz, xy * tyx + yy * tyy + zy * tyz, xz * tyx + yz * tyy + zz * tyz,
                xx * tzx + yx * tzy + zx * tzz, xy * tzx + yy * tzy + zy * tzz, xz * tzx + yz * tzy + zz * tzz,
            )
        return O, Z, (xx, xy, xz, yx, yy, yz, zx, zy, zz), (px, py, pz)

    def elbow_terms(self, O):
        """Elbow angle, offset ``|v_e|`` and the gradient of the angle w.r.t. S, E, W.

        Same definition and formulas as :func:`dexter_model.elbow.elbow_geometry`.

        Returns
        -------
        tuple
            ``(angle, offset, gS, gE, gW)`` with 3-tuples ``g*`` (rad per m).
        """
        s, e, w = self.elbow_frames
        Sx, Sy, Sz = O[s]
        Ex, Ey, Ez = O[e]
        Wx, Wy, Wz = O[w]
        rx, ry, rz = Ex - Sx, Ey - Sy, Ez - Sz
        wx, wy, wz = Wx - Sx, Wy - Sy, Wz - Sz
        length = math.sqrt(wx * wx + wy * wy + wz * wz)
        ux, uy, uz = wx / length, wy / length, wz / length
        if math.hypot(ux, uy) < _VERTICAL_EPS:
            cx, cy, cz = 1.0, 0.0, 0.0
        else:
            cx, cy, cz = 0.0, 0.0, 1.0
        uc = ux * cx + uy * cy + uz * cz
        ur = ux * rx + uy * ry + uz * rz
        # u x c
        kx, ky, kz = uy * cz - uz * cy, uz * cx - ux * cz, ux * cy - uy * cx
        y = rx * kx + ry * ky + rz * kz
        x = cx * rx + cy * ry + cz * rz - uc * ur
        vx, vy, vz = rx - ur * ux, ry - ur * uy, rz - ur * uz
        offset = math.sqrt(vx * vx + vy * vy + vz * vz)
        angle = math.atan2(y, x)
        denom = x * x + y * y
        if denom > 0.0:
            inv = 1.0 / denom
            # dx/dr = c - uc u ; dy/dr = u x c
            dxr = (cx - uc * ux, cy - uc * uy, cz - uc * uz)
            gex = (x * kx - y * dxr[0]) * inv
            gey = (x * ky - y * dxr[1]) * inv
            gez = (x * kz - y * dxr[2]) * inv
            # dy/du = c x r ; dx/du = -ur c - uc r
            dyu = (cy * rz - cz * ry, cz * rx - cx * rz, cx * ry - cy * rx)
            dux = (x * dyu[0] + y * (ur * cx + uc * rx)) * inv
            duy = (x * dyu[1] + y * (ur * cy + uc * ry)) * inv
            duz = (x * dyu[2] + y * (ur * cz + uc * rz)) * inv
            proj = ux * dux + uy * duy + uz * duz
            gwx, gwy, gwz = (dux - ux * proj) / length, (duy - uy * proj) / length, (duz - uz * proj) / length
        else:
            gex = gey = gez = gwx = gwy = gwz = 0.0
        return (angle, offset, (-gex - gwx, -gey - gwy, -gez - gwz), (gex, gey, gez), (gwx, gwy, gwz))

    def elbow_gradient(self, O, Z, gS, gE, gW):
        """Gradient of the elbow angle w.r.t. every joint (list of n floats).

        ``d angle / d q_j = sum_P gP . (z_j x (P - o_j)) = z_j . (M - o_j x G)``
        over the points P in {S, E, W} that joint j moves, with
        ``M = sum P x gP`` and ``G = sum gP``.
        """
        frames_idx = self.elbow_frames
        g = (gS, gE, gW)
        points = [(frames_idx[i], O[frames_idx[i]], g[i]) for i in self._elbow_order]
        n = self.n
        grad = [0.0] * n
        Mx = My = Mz = Gx = Gy = Gz = 0.0
        k = 0
        pri = self.prismatic
        for j in range(n - 1, -1, -1):
            while k < 3 and points[k][0] > j:
                (Px, Py, Pz), (gx, gy, gz) = points[k][1], points[k][2]
                Mx += Py * gz - Pz * gy
                My += Pz * gx - Px * gz
                Mz += Px * gy - Py * gx
                Gx += gx
                Gy += gy
                Gz += gz
                k += 1
            if k == 0:
                continue
            zx, zy, zz = Z[j]
            if pri[j]:
                grad[j] = zx * Gx + zy * Gy + zz * Gz
            else:
                ox, oy, oz = O[j]
                grad[j] = (zx * (Mx - (oy * Gz - oz * Gy))
                           + zy * (My - (oz * Gx - ox * Gz))
                           + zz * (Mz - (ox * Gy - oy * Gx)))
        return grad

    def jacobian_columns(self, O, Z, p, joints):
        """Geometric Jacobian columns ``(vx, vy, vz, wx, wy, wz)`` of the given joints."""
        px, py, pz = p
        cols = []
        pri = self.prismatic
        for j in joints:
            zx, zy, zz = Z[j]
            if pri[j]:
                cols.append([zx, zy, zz, 0.0, 0.0, 0.0])
            else:
                ox, oy, oz = O[j]
                dx, dy, dz = px - ox, py - oy, pz - oz
                cols.append([zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx, zx, zy, zz])
        return cols

    def frame1_local(self, q0):
        """DH transform ``A_1`` of J0 for the value ``q0``."""
        if self.prismatic[0]:
            t, d = self.offset[0], self.d[0] + q0
        else:
            t, d = q0 + self.offset[0], self.d[0]
        ct, st, c, s, a = math.cos(t), math.sin(t), self.ca[0], self.sa[0], self.a[0]
        return np.array([[ct, -st * c, st * s, a * ct],
                         [st, ct * c, -ct * s, a * st],
                         [0.0, s, c, d],
                         [0.0, 0.0, 0.0, 1.0]])

    # --- numpy mirrors of the model's API (for tests) --------------------

    def fk(self, q):
        """End-effector transform, as :meth:`RobotModel.fk`."""
        _, _, R, p = self.frames([float(v) for v in q])
        T = np.eye(4)
        T[:3, :3] = np.array(R).reshape(3, 3).T
        T[:3, 3] = p
        return T

    def jacobian(self, q):
        """Geometric Jacobian (6 x n), as :meth:`RobotModel.jacobian`."""
        O, Z, _, p = self.frames([float(v) for v in q])
        return np.array(self.jacobian_columns(O, Z, p, range(self.n))).T

    def elbow(self, q):
        """``(angle, gradient, offset)``, as :meth:`RobotModel.elbow`."""
        O, Z, _, _ = self.frames([float(v) for v in q])
        angle, offset, gS, gE, gW = self.elbow_terms(O)
        return angle, np.array(self.elbow_gradient(O, Z, gS, gE, gW)), offset
