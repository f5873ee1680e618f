"""The latest encoder reading, shared with the read-service process through an anonymous memory file.

The servo loop writes every step; the read server (another process, so its
service handling never competes with the servo loop for the GIL) reads a
consistent snapshot. Two slots take the writes in turn, each guarded by its
own sequence counter (odd while that slot is being written), and a header
names the slot written last. A reader copies the latest complete slot while
the writer works on the other one, so it never waits for a write in
progress; only a reader that is itself held up for two whole writes sees
its slot change under it, and then reads again. The layout is float64
throughout::

    [0] index of the latest complete slot (0 or 1; -1: the servo loop has stopped)
    slot k at 1 + k (2 + n):
      [0] sequence (even: consistent)
      [1] simulated time of the reading, s
      [2 : 2 + n] measured joint positions, rad

Linux only (``os.memfd_create``); the file has no name and disappears with
the last process that holds it, so nothing is left behind after a crash.
Writes and reads are plain stores and loads of aligned doubles; on x86-64
they are seen in program order, which is all the sequence counters need.
"""

import mmap
import os
import time

import numpy as np

STOPPED = -1.0
_SLOT_HEADER = 2


def supported():
    """True when this platform has anonymous memory files (Linux)."""
    return hasattr(os, "memfd_create")


def _slot_size(n):
    return _SLOT_HEADER + int(n)


def size_bytes(n):
    """Bytes of the shared block for ``n`` joints."""
    return 8 * (1 + 2 * _slot_size(n))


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
        size = _slot_size(self.n)
        self._slots = [self._view[1 + k * size: 1 + (k + 1) * size] for k in range(2)]
        self._view[0] = 0.0
        self._writes = 0

    def write(self, time_s, position):
        """Publish one reading: sim time (s) and joint positions (rad, length n)."""
        index = self._writes % 2
        slot = self._slots[index]
        sequence = slot[0]
        slot[0] = sequence + 1.0
        slot[1] = time_s
        slot[_SLOT_HEADER:] = position
        slot[0] = sequence + 2.0
        self._view[0] = float(index)
        self._writes += 1

    def mark_stopped(self):
        """Tell readers that no more readings will come (the servo loop ended)."""
        self._view[0] = STOPPED

    def close(self):
        """Release the mapping and the file descriptor."""
        if self._map is not None:
            del self._view, self._slots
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
        size = _slot_size(self.n)
        self._slots = [self._view[1 + k * size: 1 + (k + 1) * size] for k in range(2)]
        #: Reads that had to start again because the writer lapped them (diagnostics).
        self.retries = 0

    def read(self):
        """The latest complete reading ``(time_s, position)``, or None once the servo loop has stopped.

        It never gives up while the writer lives: a read overtaken by the writer starts again
        (yielding the processor after a few tries, so that a descheduled reader lets the writer on).
        """
        view, slots = self._view, self._slots
        tries = 0
        while True:
            index = view[0]
            if index == STOPPED:
                return None
            slot = slots[int(index)]
            before = slot[0]
            if not before % 2.0:
                time_s = float(slot[1])
                position = slot[_SLOT_HEADER:].copy()
                if slot[0] == before:
                    return time_s, position
            tries += 1
            self.retries += 1
            if tries % 64 == 0:
                time.sleep(0.0)

    def close(self):
        """Release the mapping."""
        if self._map is not None:
            del self._view, self._slots
            self._map.close()
            self._map = None
