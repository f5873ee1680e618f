"""The live progress line of a move (pure formatting, no ROS)."""

import math

BAR_WIDTH = 20


def progress_line(label, progress, time_remaining_s, tracking_error_deg, max_tracking_error_deg, width=BAR_WIDTH):
    """One line: bar, percent, simulated seconds left, tracking error now and at most.

    Parameters
    ----------
    label : str
        What moves (e.g. ``move-q``).
    progress : float
        Fraction of the planned duration, 0..1 (clipped).
    time_remaining_s : float
        Planned simulated time left, s.
    tracking_error_deg : sequence of float
        Reference minus measured per joint, deg (the largest magnitude is shown).
    max_tracking_error_deg : float
        Largest tracking error so far in the motion, deg.
    """
    progress = min(max(float(progress), 0.0), 1.0) if math.isfinite(progress) else 0.0
    filled = int(round(progress * width))
    now = max((abs(float(e)) for e in tracking_error_deg), default=0.0)
    return (f"{label} [{'#' * filled}{'-' * (width - filled)}] {100.0 * progress:5.1f}%  "
            f"{max(time_remaining_s, 0.0):6.2f} s left (sim)  "
            f"tracking error {now:.3f} deg (max {max_tracking_error_deg:.3f})")


class ProgressLine:
    """Rewrites one terminal line in place; does nothing when the stream is not a terminal."""

    def __init__(self, stream):
        self.stream = stream
        self.enabled = bool(getattr(stream, "isatty", lambda: False)())
        self._shown = False

    def show(self, text):
        if not self.enabled:
            return
        self.stream.write("\r\x1b[K" + text)
        self.stream.flush()
        self._shown = True

    def clear(self):
        """Erase the line (before the final result is printed)."""
        if self.enabled and self._shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self._shown = False
