"""The compiled servo kernel (``_servo_kernel``, C), or None: the Python loops then run.

The servo step's per-joint loops (encoders, the cable coupling, the PID, the motor
friction compensation, the transmissions, the Dahl friction) exist twice: as Python
loops over lists of floats, the reference, and in C, where they cost a few per cent of
that. Both perform the same IEEE double operations in the same order and give the same
bits (``test/test_servo_kernel.py``); the components call the C ones when the extension
is built (``pip install -e .`` compiles it) and ``DEXTER_SERVO_KERNEL`` is not
``python``. ``/diagnostics`` names the path that runs (``servo_kernel``).
"""

import array
import os

#: Environment variable choosing the servo path: ``c`` (default, when built) or ``python``.
ENVIRONMENT = "DEXTER_SERVO_KERNEL"

KERNEL = None
if os.environ.get(ENVIRONMENT, "c").strip().lower() != "python":
    try:
        from . import _servo_kernel as KERNEL
    except ImportError:  # not built (a source checkout without a compiler): the Python loops run
        KERNEL = None


def kernel_name():
    """``c`` or ``python``: the servo path in use."""
    return "c" if KERNEL is not None else "python"


def doubles(rows):
    """A flat ``array('d')`` of a sequence of tuples of numbers (the kernel's constant tables)."""
    return array.array("d", [float(v) for row in rows for v in row])


def coupling_ops(coupling, kind):
    """The kernel's op table of one coupling product (``apply``, ``solve``, ``apply_transpose`` or
    ``solve_transpose``): its ``(target, source, c)`` steps in the order the Python method takes them."""
    return doubles(coupling.operations(kind))


def decoupling(coupling):
    """``phi -> C^-1 phi`` on lists of floats: the kernel's substitution, or the coupling's own."""
    if KERNEL is None:
        return coupling.solve
    ops = coupling_ops(coupling, "solve")
    return lambda phi: KERNEL.coupling(ops, phi, False)
