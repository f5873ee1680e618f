"""The ``dexter`` command line: start the suite, read and move the arm, watch, record and plot it, offline kinematics."""
