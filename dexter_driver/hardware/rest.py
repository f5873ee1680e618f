"""The cable arm placed at rest: links, cables and motor encoders consistent with a reading, before the servo runs.

The servo core calls it at start-up and at every reset; it is a function of its own so that the core keeps
to the servo loop.
"""

import numpy as np

from dexter_model import transmission_statics


def rest_on_cables(drive, sim, encoders, q, settled=True):
    """Place the cable arm so that its encoders read ``q`` (rad); returns the decoupled reading q_meas (rad).

    Parameters
    ----------
    drive : dexter_driver.hardware.transmission.TransmissionModel
        The cables and motors (reset to the links' rest, carrying their load).
    sim : dexter_driver.hardware.sim.ArmSimulation
        The links (reset to their rest angles).
    encoders : dexter_driver.hardware.encoder.Encoders
        The motor encoders (reset to the motors' angles).
    q : numpy.ndarray
        Joint angles the encoders are to read, rad.
    settled : bool
        True: the links rest under gravity on the stretched cables (found by the transmission statics);
        False: the links at ``q`` on unstretched cables, from where they sag once the servo runs.

    Raises
    ------
    RuntimeError
        When no rest position of the links under gravity exists near ``q``.
    """
    if settled:
        C = drive.coupling.matrix()
        rest = transmission_statics.equilibrium(q, sim.gravity_torque, drive.params.stiffness, C)
        if not rest.success:
            raise RuntimeError(f"no rest position of the links under gravity at {q.tolist()} rad: {rest.reason}")
        links, load = rest.q, sim.gravity_torque(rest.q).tolist()
    else:
        links, load = q, None
    sim.reset(links)
    drive.reset(links.tolist(), link_load=load)
    encoders.reset(drive.phi)
    return np.array(drive.coupling.solve(encoders.position.tolist()))
