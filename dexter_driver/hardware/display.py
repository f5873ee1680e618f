"""Whether a PyBullet GUI window can open here, asked before PyBullet is.

``pybullet.connect(pybullet.GUI)`` without a reachable X server prints "cannot
connect to X server" and ends the whole process from one of its threads, so
the driver could not even say what was wrong. This module opens (and closes)
a connection to the X server with libX11 first, the same library PyBullet
loads.
"""

import ctypes
import ctypes.util
import os

#: What to do instead of a window: rendering needs no display.
HEADLESS_HINT = ("run the driver headless (gui:=false, the default) and look at the arm with "
                 "`dexter snapshot -o arm.png` (offscreen rendering, no display needed)")


def display_problem(environ=None):
    """Why a GUI window cannot open, or "" when an X display answers.

    Parameters
    ----------
    environ : mapping, optional
        Environment to read ``DISPLAY`` from (default ``os.environ``).

    Returns
    -------
    str
        Empty when a connection to the X server succeeded; otherwise the reason.
    """
    environ = os.environ if environ is None else environ
    display = environ.get("DISPLAY", "")
    if not display:
        return "DISPLAY is not set (no X server to open a window on)"
    library = ctypes.util.find_library("X11")
    if library is None:
        return "libX11 is not installed (PyBullet's window needs it)"
    x11 = ctypes.CDLL(library)
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(display.encode())
    if not handle:
        return f"cannot connect to the X server of DISPLAY={display}"
    x11.XCloseDisplay(handle)
    return ""


def require_display(environ=None):
    """Raise RuntimeError with the reason and what to do instead when no display answers."""
    problem = display_problem(environ)
    if problem:
        raise RuntimeError(f"gui:=true needs a display: {problem}; {HEADLESS_HINT}")
