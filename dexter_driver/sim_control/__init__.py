"""Simulation control of the driver: the standard ``simulation_interfaces`` (reset, pause, step)."""
