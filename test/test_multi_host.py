"""The suite across two hosts: the driver in one network namespace, planner + controller + client in another,
joined only by a veth pair the test creates (addresses on that veth only, nothing else reachable).

DDS is told what a user on two machines would tell it: ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` and
``ROS_STATIC_PEERS`` = the other host's address, set only for the processes inside the namespaces.
``FASTDDS_BUILTIN_TRANSPORTS=UDPv4`` keeps Fast DDS off its shared-memory transport (both "hosts" share
this machine's /dev/shm), so that every byte between them crosses the veth. Skipped where network
namespaces cannot be made (not root, no iproute2).
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from netns_pair import NetnsPair, unavailable_reason
from dexter_testing.processes import BIN

HERE = Path(__file__).parent
#: Wall-clock bound of the client (discovery across the link, one move, the reads).
CLIENT_TIMEOUT_S = 240.0

_REASON = unavailable_reason()


def host_env(peer):
    """The whole environment of a process on one of the two hosts."""
    return {
        "PATH": f"{BIN}:/usr/local/bin:/usr/bin:/bin",
        "HOME": os.environ.get("HOME", "/root"),
        "ROS_DOMAIN_ID": os.environ["ROS_DOMAIN_ID"],
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
        "ROS_STATIC_PEERS": peer,
        "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4",
        "PYTHONUNBUFFERED": "1",
    }


class Host:
    """Processes started in one namespace, each with a log file; stopped with SIGINT, then killed."""

    def __init__(self, pair, ns, peer):
        self.pair, self.ns, self.env = pair, ns, host_env(peer)
        self.processes = {}

    def start(self, name, *command):
        log = tempfile.NamedTemporaryFile("w+", prefix=f"{self.ns}-{name}-", suffix=".log", delete=False)
        process = subprocess.Popen(self.pair.command(self.ns, self.env, *command), stdout=log,
                                   stderr=subprocess.STDOUT, start_new_session=True)
        self.processes[name] = (process, log)
        return process

    def run(self, *command, timeout):
        return subprocess.run(self.pair.command(self.ns, self.env, *command), capture_output=True, text=True,
                              timeout=timeout)

    def output(self):
        parts = []
        for name, (_, log) in self.processes.items():
            log.flush()
            parts.append(f"--- {self.ns} {name}\n{Path(log.name).read_text(errors='replace')[-3000:]}")
        return "\n".join(parts)

    def stop(self):
        codes = {}
        for name, (process, _) in self.processes.items():
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
        for name, (process, _) in self.processes.items():
            try:
                process.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(10)
            codes[name] = process.returncode
        return codes


def node_command(executable, *params):
    args = [str(BIN / executable), "--ros-args", "--log-level", "warn"]
    for p in params:
        args += ["-p", p]
    return args


def test_without_root_or_iproute2_the_reason_is_given(monkeypatch):
    import netns_pair

    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    assert "needs root" in netns_pair.unavailable_reason()
    monkeypatch.setattr(os, "geteuid", lambda: 0)
    monkeypatch.setattr(netns_pair.shutil, "which", lambda name: None)
    assert "iproute2" in netns_pair.unavailable_reason()


@pytest.mark.skipif(bool(_REASON), reason=_REASON or "network namespaces available")
def test_a_move_across_two_hosts():
    with NetnsPair() as pair:
        host_a = Host(pair, pair.a, pair.address_b)
        host_b = Host(pair, pair.b, pair.address_a)
        try:
            for ns, veth, address in ((pair.a, pair.veth_a, pair.address_a), (pair.b, pair.veth_b, pair.address_b)):
                assert sorted(pair.interfaces(ns)) == sorted(["lo", veth])
                assert sorted(pair.addresses(ns)) == sorted([("lo", "127.0.0.1/8"), (veth, f"{address}/30")])
            host_a.start("driver", *node_command("dexter_driver", "mode:=fast", "fast_idle_rtf:=2.0"))
            host_b.start("planner", *node_command("dexter_planner"))
            host_b.start("controller", *node_command("dexter_controller"))
            result = host_b.run(sys.executable, str(HERE / "multi_host_client.py"), timeout=CLIENT_TIMEOUT_S)
            lines = [line for line in result.stdout.splitlines() if line.startswith("{")]
            assert lines, result.stdout + result.stderr + host_a.output() + host_b.output()
            out = json.loads(lines[-1])
            assert "error" not in out, (out, host_a.output() + host_b.output())
            assert out["move_success"], (out["move_message"], host_a.output() + host_b.output())
            assert out["position_error_mm"] < 0.05
            tx, rx = pair.packets(pair.a, pair.veth_a)
            # Everything between driver and planner/controller/client went over the veth.
            assert tx > 1000 and rx > 1000, (tx, rx)
            reads = out["read_ms"]
            print(f"\ntwo hosts ({pair.address_a} driver | {pair.address_b} planner, controller, client): "
                  f"discovery {out['discovery_s']:.1f} s, move_arm_c ok ({out['move_message']}); "
                  f"cross-host read_arm_q round trip p50 {reads['p50']:.2f} ms, p90 {reads['p90']:.2f} ms, "
                  f"max {reads['max']:.2f} ms over {reads['count']} calls; veth {tx} packets out, {rx} in")
        finally:
            codes = {**host_a.stop(), **host_b.stop()}
        assert set(codes.values()) == {0}, (codes, host_a.output() + host_b.output())
    assert pair.created == []
