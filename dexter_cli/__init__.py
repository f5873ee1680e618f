"""The ``dexter`` command line: offline kinematics and, later, arm commands."""
