"""Figures and printing helpers shared by the benchmarks."""

import os
import platform

import numpy as np


def pct(values, q):
    """The ``q``-th percentile of ``values`` (NaN when there are none)."""
    values = np.asarray(values, dtype=float)
    return float(np.percentile(values, q)) if values.size else float("nan")


def machine_line():
    """Host, processor, CPUs, Python and load: the first line of a benchmark's report."""
    return (f"{platform.node()} | {platform.processor() or platform.machine()} | {os.cpu_count()} CPUs | "
            f"Python {platform.python_version()} | load {os.getloadavg()[0]:.2f}")


def table(headers, rows, aligns=None):
    """Plain-text table; ``aligns`` is one 'l' or 'r' per column (default: first left, the others right)."""
    aligns = aligns or "l" + "r" * (len(headers) - 1)
    cells = [[str(h) for h in headers]] + [[str(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]

    def line(r):
        return "  ".join(c.ljust(w) if a == "l" else c.rjust(w) for c, w, a in zip(r, widths, aligns))

    return "\n".join([line(cells[0]), "  ".join("-" * w for w in widths)] + [line(r) for r in cells[1:]])


def segment_distance(points, a, b):
    """Distance of each point (k, 3) from the segment a-b."""
    d = b - a
    length2 = float(d @ d)
    if length2 == 0.0:
        return np.linalg.norm(points - a, axis=1)
    s = np.clip((points - a) @ d / length2, 0.0, 1.0)
    return np.linalg.norm(points - (a + s[:, None] * d), axis=1)
