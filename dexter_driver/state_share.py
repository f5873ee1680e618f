"""The latest encoder reading, shared with the read-service process through an anonymous memory file.

The servo loop writes every step; the read server (another process, so its
service handling never competes with the servo loop for the GIL) reads a
consistent snapshot. A sequence counter guards each write (a seqlock): it is
odd while a write is in progress, and a reader that sees it odd or changed
across its copy reads again. The layout is float64 throughout::

    [0] sequence (even: consistent; -1: the servo loop has stopped)
    [1] simulated time of the reading, s
    [2 : 2 + n] measured joint positions, rad

Linux only (``os.memfd_create``); the file has no name and disappears with
the last process that holds it, so nothing is left behind after a crash.
Writes and reads are plain stores and loads of aligned doubles; on x86-64
they are seen in program order, which is all the seqlock needs.
"""

import mmap
import os

import numpy as np

HEADER = 2
STOPPED = -1.0


def supported():
    """True when this platform has anonymous memory files (Linux)."""
    return hasattr(os, "memfd_create")


def size_bytes(n):
    """Bytes of the shared block for ``n`` joints."""
    return 8 * (HEADER + int(n))


class StateWriter:
    """The servo loop's end: owns the memory file.

    Parameters
    ----------
    n : int
        Number of joints.
    """

    def __init__(self, n):
        self.n = int(n)
        self.fd = os.memfd_create("dexter-driver-state", 0)
        os.ftruncate(self.fd, size_bytes(self.n))
        self._map = mmap.mmap(self.fd, size_bytes(self.n))
        self._view = np.frombuffer(self._map, dtype=np.float64)
        self._sequence = 0.0

    def write(self, time_s, position):
        """Publish one reading: sim time (s) and joint positions (rad, length n)."""
        view = self._view
        sequence = self._sequence
        view[0] = sequence + 1.0
        view[1] = time_s
        view[HEADER:] = position
        self._sequence = sequence + 2.0
        view[0] = self._sequence

    def mark_stopped(self):
        """Tell readers that no more readings will come (the servo loop ended)."""
        self._view[0] = STOPPED

    def close(self):
        """Release the mapping and the file descriptor."""
        if self._map is not None:
            del self._view
            self._map.close()
            self._map = None
            os.close(self.fd)


class StateReader:
    """The read server's end: maps the file descriptor it was given, read-only.

    Parameters
    ----------
    fd : int
        File descriptor of the writer's memory file (inherited).
    n : int
        Number of joints; must match the size of the file.
    """

    def __init__(self, fd, n):
        self.n = int(n)
        actual = os.fstat(fd).st_size
        if actual != size_bytes(self.n):
            raise ValueError(f"shared state has {actual} bytes, expected {size_bytes(self.n)} for {self.n} joints")
        self._map = mmap.mmap(fd, size_bytes(self.n), prot=mmap.PROT_READ)
        self._view = np.frombuffer(self._map, dtype=np.float64)

    def read(self, attempts=1000):
        """A consistent snapshot ``(time_s, position)``, or None once the servo loop has stopped.

        Raises
        ------
        TimeoutError
            No consistent snapshot in ``attempts`` tries (a writer stuck mid-write).
        """
        view = self._view
        for _ in range(attempts):
            before = view[0]
            if before == STOPPED:
                return None
            if before % 2.0:
                continue
            time_s = float(view[1])
            position = view[HEADER:].copy()
            if view[0] == before:
                return time_s, position
        raise TimeoutError(f"no consistent encoder reading in {attempts} attempts (writer stuck mid-write)")

    def close(self):
        """Release the mapping."""
        if self._map is not None:
            del self._view
            self._map.close()
            self._map = None
