"""Two network namespaces joined by a veth pair: the test's own two "hosts".

Each namespace holds only its loopback and one end of the veth, with an
IPv4 address from a private /30 (10.213.x.1 and 10.213.x.2) that exists
nowhere else; IPv6 is switched off in both, so nothing but the traffic of the
processes started in them crosses the link, and nothing can leave it: the
namespaces have no other interface and no route. Removing a namespace
removes its end of the veth, and with it the pair.
"""

import json
import os
import random
import shutil
import subprocess
import time

IP = shutil.which("ip") or "/usr/sbin/ip"


def _run(*args, check=True):
    return subprocess.run([IP, *args], capture_output=True, text=True, timeout=30, check=check)


def unavailable_reason():
    """Why two network namespaces cannot be made here ("" when they can)."""
    if os.geteuid() != 0:
        return "creating network namespaces needs root (run the test as root to exercise two hosts)"
    if not shutil.which("ip"):
        return "iproute2's ip command is not installed (apt-get install iproute2)"
    probe = f"dxprobe{os.getpid()}"
    result = _run("netns", "add", probe, check=False)
    if result.returncode != 0:
        return f"ip netns add failed: {result.stderr.strip() or result.returncode}"
    _run("netns", "del", probe, check=False)
    return ""


class NetnsPair:
    """Namespaces ``a`` and ``b`` with addresses ``address_a`` / ``address_b`` on one veth pair."""

    def __init__(self):
        tag = f"{os.getpid() % 10000:04d}{random.SystemRandom().randint(0, 99):02d}"
        self.a, self.b = f"dxhostA{tag}", f"dxhostB{tag}"
        self.veth_a, self.veth_b = f"dxva{tag}", f"dxvb{tag}"
        third = random.SystemRandom().randint(0, 255)
        self.address_a, self.address_b = f"10.213.{third}.1", f"10.213.{third}.2"
        self.created = []

    def __enter__(self):
        try:
            for ns in (self.a, self.b):
                _run("netns", "add", ns)
                self.created.append(ns)
                self.exec_checked(ns, "sh", "-c", "echo 1 > /proc/sys/net/ipv6/conf/all/disable_ipv6 && "
                                                  "echo 1 > /proc/sys/net/ipv6/conf/default/disable_ipv6")
            # Made inside namespace a, so that not even for a moment does an end sit in the caller's namespace.
            _run("-n", self.a, "link", "add", self.veth_a, "type", "veth", "peer", "name", self.veth_b,
                 "netns", self.b)
            for ns, dev, address in ((self.a, self.veth_a, self.address_a), (self.b, self.veth_b, self.address_b)):
                _run("-n", ns, "addr", "add", f"{address}/30", "dev", dev)
                _run("-n", ns, "link", "set", "lo", "up")
                _run("-n", ns, "link", "set", dev, "up")
            self._wait_until_running()
        except BaseException:
            self.remove()
            raise
        return self

    def _wait_until_running(self, timeout=10.0):
        """Wait for both veth ends to be operationally up. The kernel reports a carrier change up to a
        second late (link watch); a DDS participant created before that sees only loopback and announces
        127.0.0.1, which the other host cannot reach."""
        deadline = time.monotonic() + timeout
        while True:
            states = [json.loads(_run("-n", ns, "-j", "link", "show", "dev", dev).stdout)[0]["operstate"]
                      for ns, dev in ((self.a, self.veth_a), (self.b, self.veth_b))]
            if states == ["UP", "UP"]:
                return
            if time.monotonic() > deadline:
                raise TimeoutError(f"veth pair not up after {timeout} s (operstate {states})")
            time.sleep(0.05)

    def exec_checked(self, ns, *command):
        return subprocess.run([IP, "netns", "exec", ns, *command], capture_output=True, text=True, timeout=30,
                              check=True)

    def command(self, ns, env, *command):
        """The argument list running ``command`` in namespace ``ns`` with exactly the environment ``env``."""
        return [IP, "netns", "exec", ns, "env", "-i", *(f"{k}={v}" for k, v in env.items()), *command]

    def interfaces(self, ns):
        """Names of the interfaces in ``ns``."""
        return [link["ifname"] for link in json.loads(_run("-n", ns, "-j", "link", "show").stdout)]

    def addresses(self, ns):
        """``(interface, address/prefix)`` of every address in ``ns``."""
        out = []
        for link in json.loads(_run("-n", ns, "-j", "addr", "show").stdout):
            out += [(link["ifname"], f"{a['local']}/{a['prefixlen']}") for a in link.get("addr_info", [])]
        return out

    def packets(self, ns, dev):
        """``(tx, rx)`` packet counters of ``dev`` in ``ns``."""
        stats = json.loads(_run("-n", ns, "-s", "-j", "link", "show", "dev", dev).stdout)[0]["stats64"]
        return stats["tx"]["packets"], stats["rx"]["packets"]

    def remove(self):
        """Delete the namespaces (and with them the veth pair); safe to call twice."""
        for ns in reversed(self.created):
            _run("netns", "del", ns, check=False)
        self.created = []

    def __exit__(self, *exc):
        self.remove()
        return False
