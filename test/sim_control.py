"""Whether the driver serves the simulation_interfaces services, for the tests that need them."""

from pathlib import Path

import pytest

DRIVER = Path(__file__).resolve().parents[1] / "dexter_driver"


def driver_serves_simulation_control():
    """True when the driver's source serves reset_simulation (the services came with the driver)."""
    return any("RESET_SIMULATION" in path.read_text() for path in DRIVER.rglob("*.py"))


#: Skips a test only while the driver does not serve the services; never once it does.
needs_driver_services = pytest.mark.skipif(not driver_serves_simulation_control(),
                                           reason="dexter_driver does not serve reset_simulation yet")
