"""Helpers for tests of the ``dexter`` command: a suite started with ``dexter up``, commands run as processes."""

import json
import os
import pty
import re
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEXTER = str(Path(sys.executable).parent / "dexter")


def dexter(*args, timeout=120, stdin=None):
    """Run ``dexter ARGS`` with stdout piped; returns the CompletedProcess (text)."""
    return subprocess.run([DEXTER, *map(str, args)], capture_output=True, text=True, timeout=timeout, input=stdin)


def dexter_json(*args, timeout=120):
    """(exit code, parsed JSON of stdout's last line, stderr) of ``dexter ARGS --json``."""
    result = dexter(*args, "--json", timeout=timeout)
    lines = result.stdout.strip().splitlines()
    assert lines, f"dexter {' '.join(map(str, args))} --json printed nothing (exit {result.returncode}): {result.stderr}"
    return result.returncode, json.loads(lines[-1]), result.stderr


def dexter_on_terminal(*args, timeout=120):
    """Run ``dexter ARGS`` with stdout on a pseudo-terminal; returns (exit code, everything written)."""
    master, slave = pty.openpty()
    process = subprocess.Popen([DEXTER, *map(str, args)], stdout=slave, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
    os.close(slave)
    chunks = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                data = os.read(master, 65536)
            except OSError:  # the terminal closed with the process
                break
            if not data:
                break
            chunks.append(data)
        elif process.poll() is not None:
            break
    os.close(master)
    process.wait(timeout=30)
    return process.returncode, b"".join(chunks).decode(errors="replace")


class UpProcess:
    """``dexter up`` in the background, its output in a file."""

    def __init__(self, *args):
        self.log = tempfile.NamedTemporaryFile("w+", prefix="dexter-up-", suffix=".log", delete=False)
        self.process = subprocess.Popen([DEXTER, "up", *args], stdout=self.log, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True)

    def output(self):
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def wait_ready(self, timeout=120):
        """Wait for the ready line; returns {script: pid}."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            text = self.output()
            if "suite ready" in text:
                return {name: int(pid) for name, pid in re.findall(r"(dexter_\w+) \(pid (\d+)\)", text)}
            if self.process.poll() is not None:
                raise RuntimeError(f"dexter up exited with {self.process.returncode}:\n{text}")
            time.sleep(0.2)
        raise TimeoutError(f"dexter up not ready after {timeout} s:\n{self.output()}")

    def interrupt(self, timeout=60):
        """Ctrl-C; returns the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(10)
            raise


def alive(pid):
    """True if a process with this pid exists (and is not a zombie)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(") ")[-1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def png_pixels(path):
    """(width, height, RGB numpy array) of a PNG file; raises if it is not a valid PNG."""
    import numpy as np
    from PIL import Image

    with Image.open(path) as image:
        assert image.format == "PNG", image.format
        rgb = np.asarray(image.convert("RGB"), dtype=float)
        return image.width, image.height, rgb
