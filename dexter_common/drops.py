"""Counting the messages a node drops, by reason, for ``/diagnostics``.

Anyone on the DDS domain can publish on the suite's topics. Every node checks
what it receives against what the genuine sender could have sent (the right
motion, a stamp in the right window, finite values of the right size) and
drops the rest; each drop is counted here under a reason, and the counts are
published with the node's diagnostics.
"""

import threading
from collections import Counter
from enum import Enum

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue


class DropReason(str, Enum):
    """Why a received message was not acted on."""

    #: Of a motion that is neither running nor the one that ended last (foreign, or long gone).
    NOT_THE_RUNNING_MOTION = "not_the_running_motion"
    DIRECT_COMMANDS_OFF = "direct_commands_off"
    STALE_STAMP = "stale_stamp"
    FUTURE_STAMP = "future_stamp"
    MALFORMED = "malformed"
    JUMP = "jump"
    UNKNOWN_STATE = "unknown_state"
    UNREQUESTED_MOTION = "unrequested_motion"
    START_MISMATCH = "start_mismatch"
    #: Of the motion that ended last: the genuine sender's messages in flight when the driver ended it (a
    #: stop, a watchdog trip) land here, so that ``not_the_running_motion`` counts only the other ones.
    OLD_MOTION = "old_motion"


class DropCounter:
    """Thread-safe counts of dropped messages per (topic, reason)."""

    def __init__(self):
        self._lock = threading.Lock()
        self._counts = Counter()
        self.last = ""

    def drop(self, topic, reason, detail=""):
        """Count one dropped message of ``topic`` for ``reason`` (a :class:`DropReason`)."""
        with self._lock:
            self._counts[(topic, reason)] += 1
            self.last = f"{topic}: {reason.value}" + (f" ({detail})" if detail else "")

    def count(self, topic=None, reason=None):
        """Drops of ``topic`` for ``reason`` (None: any)."""
        with self._lock:
            return sum(n for (t, r), n in self._counts.items()
                       if (topic is None or t == topic) and (reason is None or r == reason))

    def values(self):
        """``{"dropped <topic> <reason>": count}`` plus the total and the last drop, as strings."""
        with self._lock:
            values = {f"dropped {t} {r.value}": str(n) for (t, r), n in sorted(self._counts.items())}
            values["dropped_total"] = str(sum(self._counts.values()))
            values["last_drop"] = self.last
        return values


def drops_status(name, counter, stamp):
    """A DiagnosticArray with one status ``name`` holding the drop counts of ``counter``."""
    status = DiagnosticStatus(level=DiagnosticStatus.OK, name=name, message="received messages checked")
    if counter.count():
        status.level = DiagnosticStatus.WARN
        status.message = f"{counter.count()} received messages dropped"
    status.values = [KeyValue(key=k, value=v) for k, v in counter.values().items()]
    report = DiagnosticArray(status=[status])
    report.header.stamp = stamp
    return report
