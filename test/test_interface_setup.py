"""`make setup` builds the interface copies (interfaces/) only where the prefix lacks them.

Each case lays out a throw-away prefix and asks make what it would run (`make -n`, nothing is
built): the copy is built into an empty prefix or over its own earlier install, and left alone
where the prefix has a package of that name from elsewhere. dexter_interfaces is always built.
"""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
COPIES = ("tf2_msgs", "control_msgs", "simulation_interfaces")
MARK = '<maintainer email="maintainers@dexter-robotics.org">'
FOREIGN_XML = '<package format="3"><name>{0}</name><maintainer email="x@ros.org">ROS</maintainer></package>'

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="needs GNU make")


def planned(prefix):
    """{package: True if `make -n setup` with VENV=prefix would configure it with CMake}."""
    # Run from `make test` too: the outer make's flags (jobserver) are not for this one.
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    out = subprocess.run(["make", "-n", "setup", f"VENV={prefix}"], cwd=REPO, env=env, text=True,
                         capture_output=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.splitlines()
    plan = {}
    for package in (*COPIES, "dexter_interfaces"):
        builds = any("cmake -S" in line and f"-B build/{package} " in line for line in lines)
        skips = any(f"{package}: {prefix} already provides it" in line for line in lines)
        assert builds != skips, f"{package}: expected either a build or a skip in:\n{out.stdout}"
        plan[package] = builds
    return plan


def add_package(prefix, package, xml, index=True):
    share = prefix / "share" / package
    share.mkdir(parents=True)
    (share / "package.xml").write_text(xml)
    if index:
        entry = prefix / "share" / "ament_index" / "resource_index" / "packages" / package
        entry.parent.mkdir(parents=True, exist_ok=True)
        entry.write_text("")


def test_empty_prefix_builds_everything(tmp_path):
    assert planned(tmp_path) == {"tf2_msgs": True, "control_msgs": True,
                                 "simulation_interfaces": True, "dexter_interfaces": True}


def test_package_from_elsewhere_is_not_built(tmp_path):
    add_package(tmp_path, "control_msgs", FOREIGN_XML.format("control_msgs"))
    assert planned(tmp_path) == {"tf2_msgs": True, "control_msgs": False,
                                 "simulation_interfaces": True, "dexter_interfaces": True}


def test_simulation_interfaces_from_elsewhere_is_not_built(tmp_path):
    add_package(tmp_path, "simulation_interfaces", FOREIGN_XML.format("simulation_interfaces"))
    assert planned(tmp_path) == {"tf2_msgs": True, "control_msgs": True,
                                 "simulation_interfaces": False, "dexter_interfaces": True}


def test_package_xml_without_index_entry_counts_as_provided(tmp_path):
    add_package(tmp_path, "tf2_msgs", FOREIGN_XML.format("tf2_msgs"), index=False)
    assert planned(tmp_path)["tf2_msgs"] is False


def test_own_earlier_install_is_rebuilt(tmp_path):
    for package in COPIES:
        xml = (REPO / "interfaces" / package / "package.xml").read_text()
        assert MARK in xml, f"interfaces/{package}/package.xml lost the marker the Makefile looks for"
        add_package(tmp_path, package, xml)
    assert planned(tmp_path) == {"tf2_msgs": True, "control_msgs": True,
                                 "simulation_interfaces": True, "dexter_interfaces": True}


def test_importable_python_package_counts_as_provided(tmp_path):
    # A prefix whose Python finds tf2_msgs (here: a stand-in interpreter that reports it found).
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    python = bin_dir / "python"
    python.write_text("#!/bin/sh\nexit 0\n")
    python.chmod(0o755)
    assert planned(tmp_path) == {"tf2_msgs": False, "control_msgs": False,
                                 "simulation_interfaces": False, "dexter_interfaces": True}


def test_dexter_interfaces_is_never_skipped(tmp_path):
    add_package(tmp_path, "dexter_interfaces", FOREIGN_XML.format("dexter_interfaces"))
    assert planned(tmp_path)["dexter_interfaces"] is True
