"""What the servo core can be asked to do next, handed from any thread to the servo loop.

One request waits in the core's pending slot; a newer one replaces it (the
latest word counts), and the servo loop takes it at the start of a step.
:class:`LoopStatistics` counts what came of them.
"""

from dataclasses import dataclass

from .reference import Horizon


@dataclass(frozen=True)
class Track:
    """Follow a validated command horizon."""

    horizon: Horizon


@dataclass(frozen=True)
class Stop:
    """Controlled stop: every joint decelerates at its acceleration limit, then holds."""


@dataclass(frozen=True)
class Hold:
    """Hold ``position`` (rad, validated), or the measured position when it is None."""

    position: tuple = None


@dataclass
class LoopStatistics:
    """Diagnostics of the servo loop: watchdog trips and refused commands (with the last reason)."""

    watchdog_trips: int = 0
    refused_commands: int = 0
    last_refusal: str = ""


#: Any of the requests above.
Request = Track | Stop | Hold
