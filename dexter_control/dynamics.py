"""The controller's own dynamics model: a PyBullet DIRECT world of the arm's URDF.

It is a separate instance from the driver's simulator (the "hardware"): the
controller knows the robot only through the configuration, as a real
controller would know it through its identified model.
"""

import numpy as np
import pybullet

from dexter_model.urdf import build_urdf, load_into_pybullet


def _floats(values):
    """``values`` as a list of Python floats (PyBullet's argument), without a Python loop."""
    return np.asarray(values, dtype=float).tolist()


class DynamicsModel:
    """Gravity, inverse dynamics and inertia of the arm.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Robot with mass properties in its configuration.
    payload : bool
        Include the configured payload in the model.
    """

    def __init__(self, model, payload=False):
        self.n = model.n
        self.client = pybullet.connect(pybullet.DIRECT)
        pybullet.setGravity(0.0, 0.0, -model.gravity, physicsClientId=self.client)
        self.body = load_into_pybullet(pybullet, self.client, build_urdf(model, payload=payload), [0.0, 0.0, 0.0])
        self._zeros = [0.0] * self.n

    def inverse_dynamics(self, q, qd, qdd):
        """``B(q) qdd + C(q, qd) qd + g(q)``, N m."""
        return pybullet.calculateInverseDynamics(self.body, _floats(q), _floats(qd), _floats(qdd),
                                                 physicsClientId=self.client)

    def gravity(self, q):
        """``g(q)``, N m."""
        return pybullet.calculateInverseDynamics(self.body, _floats(q), self._zeros, self._zeros,
                                                 physicsClientId=self.client)

    def close(self):
        """Disconnect the PyBullet world."""
        if self.client is not None and pybullet.isConnected(self.client):
            pybullet.disconnect(self.client)
        self.client = None
