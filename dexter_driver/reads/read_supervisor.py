"""Starts, watches and stops the read-service process (:mod:`dexter_driver.reads.read_server`).

Linux sends the helper its parent-death signal when the *thread* that started
it ends, so the driver starts and restarts it from the main thread (node
construction and the executor's timers, never the servo loop).
"""

import os
import subprocess
import sys

from .read_server import NODE_NAME


class ReadServerSupervisor:
    """One read-server process on the driver's shared encoder reading.

    Parameters
    ----------
    share : dexter_driver.reads.state_share.StateWriter
        The shared memory the process reads (its descriptor is inherited).
    namespace : str
        The driver's namespace: the services keep the driver's names.
    config_name : str
        The driver's ``config`` parameter.
    remaps : sequence of str
        Further ``--ros-args`` remapping rules of the driver (``from:=to``), passed on.
    log : rclpy logger
        Where restarts are reported.
    """

    def __init__(self, share, namespace, config_name, remaps, log):
        self.share = share
        self.namespace = namespace
        self.config_name = config_name
        self.remaps = list(remaps)
        self.log = log
        self.restarts = 0
        self.process = None

    @property
    def pid(self):
        """Pid of the running process, or None."""
        return None if self.process is None else self.process.pid

    def start(self):
        """Start the process."""
        args = [sys.executable, "-m", "dexter_driver.reads.read_server", "--state-fd", str(self.share.fd),
                "--parent-pid", str(os.getpid()), "--ros-args", "-r", f"__ns:={self.namespace}",
                "-r", f"__node:={NODE_NAME}", "-p", f"config:={self.config_name}"]
        for rule in self.remaps:
            args += ["-r", rule]
        self.process = subprocess.Popen(args, pass_fds=(self.share.fd,), stdin=subprocess.DEVNULL)

    def watch(self):
        """Restart the process if it died; returns True when it was restarted."""
        process = self.process
        if process is None or process.poll() is None:
            return False
        self.restarts += 1
        self.log.error(f"read server (pid {process.pid}) exited with code {process.returncode}; "
                       f"restarting it (restart {self.restarts})")
        self.start()
        return True

    def stop(self):
        """Terminate the process (kill it if it does not end within 2 s)."""
        process, self.process = self.process, None
        if process is None or process.poll() is not None:
            return
        process.terminate()
        try:
            process.wait(2.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(2.0)
