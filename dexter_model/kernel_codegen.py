"""Code generation of :class:`dexter_model.kernel.FusedKernel`: the unrolled, constant-folded DH chain.

The generated functions take plain floats and return tuples of floats; the
kernel compiles them once per model.
"""

from __future__ import annotations

import math

# --- code generation for the unrolled forward kinematics ------------------

_SNAP = 1e-12  # DH constants this close to 0 or +-1 are taken as exactly 0 or +-1


def _snap(value):
    for exact in (0.0, 1.0, -1.0):
        if abs(value - exact) < _SNAP:
            return exact
    return float(value)


class _Emitter:
    """Straight-line code with constant folding.

    A value is a float constant or a signed variable ``(sign, name)``; a term
    is ``(coefficient, names)``, a constant times a product of variables.
    :meth:`add` writes one line per sum (no line for a lone signed variable),
    so negations and multiplications by 0 or +-1 cost nothing.
    """

    def __init__(self):
        self.lines = []
        self.count = 0

    def name(self, expr):
        self.count += 1
        name = f"v{self.count}"
        self.lines.append(f"    {name} = {expr}")
        return (1.0, name)

    @staticmethod
    def mul(a, b):
        coef, names = 1.0, []
        for v in (a, b):
            if isinstance(v, float):
                coef *= v
            else:
                coef *= v[0]
                names.append(v[1])
        return (coef, tuple(names)) if coef != 0.0 else (0.0, ())

    @staticmethod
    def term(v):
        return (v, ()) if isinstance(v, float) else (v[0], (v[1],))

    def add(self, *terms):
        const = 0.0
        parts = []
        for coef, names in terms:
            if coef == 0.0:
                continue
            if not names:
                const += coef
            else:
                parts.append((coef, names))
        if not parts:
            return const
        if const == 0.0 and len(parts) == 1 and len(parts[0][1]) == 1 and abs(parts[0][0]) == 1.0:
            return (parts[0][0], parts[0][1][0])
        text = ""
        for coef, names in parts:
            product = " * ".join(names)
            if abs(coef) != 1.0:
                product = f"{abs(coef)!r} * {product}"
            sign = "-" if coef < 0 else "+"
            text += f" {sign} {product}" if text else (f"-{product}" if coef < 0 else product)
        if const != 0.0:
            text += f" + {const!r}" if const > 0 else f" - {-const!r}"
        return self.name(text)

    @staticmethod
    def neg(v):
        return -v if isinstance(v, float) else (-v[0], v[1])

    @staticmethod
    def text(v):
        if isinstance(v, float):
            return repr(v)
        return v[1] if v[0] > 0 else f"-{v[1]}"


def generate_frames(kernel):
    """Source of ``frames(q)``: the DH chain of ``kernel`` unrolled, constants folded."""
    em = _Emitter()
    n = kernel.n
    em.lines.append("def frames(q):")
    em.lines.append("    " + ", ".join(f"q{i}" for i in range(n)) + ", = q")
    x, y, z, p = [[_snap(v) if k < 3 else float(v) for v in col] for k, col in enumerate(kernel.base)]
    origins = [list(p)]
    axes = [list(z)]
    mul, add, neg = em.mul, em.add, em.neg
    for i in range(n):
        off = kernel.offset[i]
        if kernel.prismatic[i]:
            ct, st = _snap(math.cos(off)), _snap(math.sin(off))
            d = add((1.0, (f"q{i}",)), (kernel.d[i], ()))
        else:
            angle = f"q{i} + {off!r}" if off != 0.0 else f"q{i}"
            ct = em.name(f"cos({angle})")
            st = em.name(f"sin({angle})")
            d = kernel.d[i]
        ca, sa, a = _snap(kernel.ca[i]), _snap(kernel.sa[i]), kernel.a[i]
        u = [add(mul(ct, y[c]), neg_term(mul(st, x[c]))) for c in range(3)]
        x = [add(mul(ct, x[c]), mul(st, y[c])) for c in range(3)]
        p = [add(em.term(p[c]), mul(a, x[c]), mul(d, z[c])) for c in range(3)]
        y, z = ([add(mul(ca, u[c]), mul(sa, z[c])) for c in range(3)],
                [add(mul(ca, z[c]), mul(neg(sa), u[c])) for c in range(3)])
        origins.append(list(p))
        axes.append(list(z))
    if kernel.has_tool:
        tx, ty, tz, tp = [[_snap(v) if k < 3 else float(v) for v in col] for k, col in enumerate(kernel.tool)]
        p = [add(em.term(p[c]), mul(x[c], tp[0]), mul(y[c], tp[1]), mul(z[c], tp[2])) for c in range(3)]
        x, y, z = ([add(mul(x[c], t[0]), mul(y[c], t[1]), mul(z[c], t[2])) for c in range(3)]
                   for t in (tx, ty, tz))

    def tup(values):
        return "(" + ", ".join(em.text(v) for v in values) + ")"

    em.lines.append("    return ([" + ", ".join(tup(o) for o in origins) + "], ["
                    + ", ".join(tup(a) for a in axes) + "], "
                    + tup(x + y + z) + ", " + tup(p) + ")")
    return "\n".join(em.lines) + "\n"


def generate_jacobian(kernel, with_elbow):
    """Source of ``jacobian(O, Z, p[, gS, gE, gW, s])``: the geometric Jacobian columns
    ``(vx, vy, vz, wx, wy, wz)`` of every joint, unrolled; ``with_elbow`` appends to each
    column ``s`` times the elbow angle gradient (``s`` the elbow row scale)."""
    n = kernel.n
    args = "O, Z, p, gS, gE, gW, s" if with_elbow else "O, Z, p"
    lines = [f"def jacobian({args}):"]
    lines.append("    " + "".join(f"(o{i}x, o{i}y, o{i}z), " for i in range(n + 1)) + "= O")
    lines.append("    " + "".join(f"(z{i}x, z{i}y, z{i}z), " for i in range(n + 1)) + "= Z")
    lines.append("    px, py, pz = p")
    if with_elbow:
        lines.append("    gSx, gSy, gSz = gS")
        lines.append("    gEx, gEy, gEz = gE")
        lines.append("    gWx, gWy, gWz = gW")
        names = "SEW"
        frames_idx = kernel.elbow_frames
        order = kernel._elbow_order  # farthest point first
    cols = []
    active = []  # points moved by the current joint
    for j in range(n - 1, -1, -1):
        elbow_term = "0.0"
        if with_elbow:
            grew = False
            for i in order:
                if frames_idx[i] > j and names[i] not in active:
                    active.append(names[i])
                    grew = True
            if active:
                if grew:
                    # M = sum P x gP, G = sum gP over the moved points
                    mx = " + ".join(f"o{frames_idx[names.index(c)]}y * g{c}z - o{frames_idx[names.index(c)]}z * g{c}y" for c in active)
                    my = " + ".join(f"o{frames_idx[names.index(c)]}z * g{c}x - o{frames_idx[names.index(c)]}x * g{c}z" for c in active)
                    mz = " + ".join(f"o{frames_idx[names.index(c)]}x * g{c}y - o{frames_idx[names.index(c)]}y * g{c}x" for c in active)
                    lines.append(f"    Mx = {mx}")
                    lines.append(f"    My = {my}")
                    lines.append(f"    Mz = {mz}")
                    for axis in "xyz":
                        lines.append(f"    G{axis} = " + " + ".join(f"g{c}{axis}" for c in active))
                if kernel.prismatic[j]:
                    elbow_term = f"s * (z{j}x * Gx + z{j}y * Gy + z{j}z * Gz)"
                else:
                    elbow_term = (f"s * (z{j}x * (Mx - o{j}y * Gz + o{j}z * Gy)"
                                  f" + z{j}y * (My - o{j}z * Gx + o{j}x * Gz)"
                                  f" + z{j}z * (Mz - o{j}x * Gy + o{j}y * Gx))")
        if kernel.prismatic[j]:
            col = [f"z{j}x", f"z{j}y", f"z{j}z", "0.0", "0.0", "0.0"]
        else:
            lines.append(f"    dx, dy, dz = px - o{j}x, py - o{j}y, pz - o{j}z")
            col = [f"z{j}y * dz - z{j}z * dy", f"z{j}z * dx - z{j}x * dz", f"z{j}x * dy - z{j}y * dx",
                   f"z{j}x", f"z{j}y", f"z{j}z"]
        if with_elbow:
            col.append(elbow_term)
        lines.append(f"    c{j} = [" + ", ".join(col) + "]")
        cols.append(f"c{j}")
    lines.append("    return [" + ", ".join(f"c{j}" for j in range(n)) + "]")
    return "\n".join(lines) + "\n"


def neg_term(term):
    """The term with its coefficient negated."""
    return (-term[0], term[1])
