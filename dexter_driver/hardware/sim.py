"""PyBullet simulation of the arm under joint-torque control.

The simulated arm is the "hardware": only :class:`~dexter_driver.hardware.encoder.Encoders`
readings of it leave the driver. Frame 0 of the DH model is mounted
``mount_height_mm`` above the floor; every pose this class returns is
expressed in DH frame 0 (base frame).
"""

import math

import numpy as np
import pybullet

from dexter_model.urdf import build_urdf, dh_fixed_transform, load_into_pybullet

from .display import require_display


class ArmSimulation:
    """One PyBullet world holding the arm.

    Parameters
    ----------
    model : dexter_model.RobotModel
        Kinematic model with mass properties in its configuration.
    time_step : float
        Physics step, s (one control period).
    payload : bool
        Attach the configured payload to the end effector.
    gui : bool
        Open a PyBullet window instead of the headless DIRECT mode.
    q0 : array_like, optional
        Initial joint positions, rad (default: the model's home pose).
    """

    def __init__(self, model, time_step, payload=False, gui=False, q0=None):
        self.model = model
        self.n = model.n
        self.time_step = float(time_step)
        self.urdf = build_urdf(model, payload=payload)
        if gui:
            require_display()
        self.client = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        pybullet.resetSimulation(physicsClientId=self.client)
        pybullet.setGravity(0.0, 0.0, -model.gravity, physicsClientId=self.client)
        pybullet.setTimeStep(self.time_step, physicsClientId=self.client)
        pybullet.setPhysicsEngineParameter(numSubSteps=0, deterministicOverlappingPairs=1, physicsClientId=self.client)
        mount = np.array([0.0, 0.0, float(model.config.get("mount_height_mm", 0.0)) / 1000.0])
        self.mount = mount
        self.body = load_into_pybullet(pybullet, self.client, self.urdf, mount)
        self.joint_indices = list(range(self.n))
        self.ee_index = self.n
        for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            pybullet.changeDynamics(self.body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                                    physicsClientId=self.client)
        # Default velocity motors would fight the torque commands: switch them off.
        pybullet.setJointMotorControlArray(
            self.body, self.joint_indices, pybullet.VELOCITY_CONTROL, forces=[0.0] * self.n,
            physicsClientId=self.client,
        )
        self._fixed = [dh_fixed_transform(model, i) for i in range(self.n)]
        self.reset(model.home if q0 is None else q0)

    def reset(self, q, qd=None):
        """Place the arm at ``q`` (rad) with velocity ``qd`` (rad/s, default 0)."""
        qd = np.zeros(self.n) if qd is None else qd
        for j in range(self.n):
            pybullet.resetJointState(self.body, j, float(q[j]), float(qd[j]), physicsClientId=self.client)

    def state(self):
        """Exact joint positions (rad) and velocities (rad/s) of the simulation."""
        states = pybullet.getJointStates(self.body, self.joint_indices, physicsClientId=self.client)
        q, qd = np.array([(s[0], s[1]) for s in states]).T
        return q, qd

    def positions(self):
        """Exact joint positions (rad), a list of floats: the servo loop's fast path."""
        return [s[0] for s in pybullet.getJointStates(self.body, self.joint_indices, physicsClientId=self.client)]

    def link_state(self):
        """Exact joint positions (rad) and velocities (rad/s) as two lists of floats: the servo loop's path."""
        states = pybullet.getJointStates(self.body, self.joint_indices, physicsClientId=self.client)
        return [s[0] for s in states], [s[1] for s in states]

    def step(self, torque):
        """Apply joint torques (N m, a list or an array) for one time step and advance the physics.

        The caller guarantees finite, saturated torques; this is checked
        again here because a NaN inside PyBullet corrupts the whole world.
        """
        forces = torque.tolist() if hasattr(torque, "tolist") else list(torque)
        if not math.isfinite(math.fsum(forces)):
            raise ValueError("non-finite joint torque refused before reaching the simulation")
        pybullet.setJointMotorControlArray(
            self.body, self.joint_indices, pybullet.TORQUE_CONTROL, forces=forces, physicsClientId=self.client,
        )
        pybullet.stepSimulation(physicsClientId=self.client)

    def gravity_torque(self, q):
        """Joint torques (N m) that hold the arm still at ``q`` against gravity."""
        zeros = [0.0] * self.n
        return np.array(pybullet.calculateInverseDynamics(self.body, list(map(float, q)), zeros, zeros,
                                                          physicsClientId=self.client))

    def inverse_dynamics(self, q, qd, qdd):
        """Joint torques (N m) for positions ``q``, velocities ``qd`` and accelerations ``qdd`` (rad, /s, /s^2)."""
        return np.array(pybullet.calculateInverseDynamics(self.body, list(map(float, q)), list(map(float, qd)),
                                                          list(map(float, qdd)), physicsClientId=self.client))

    def frame_poses(self):
        """Poses of DH frames 1..n and of the end effector in the base frame.

        Returns
        -------
        numpy.ndarray
            Shape (n + 1, 4, 4): DH frames 1..n, then the end-effector link.
        """
        out = np.empty((self.n + 1, 4, 4))
        for j in range(self.n + 1):
            state = pybullet.getLinkState(self.body, j, computeForwardKinematics=True, physicsClientId=self.client)
            T = np.eye(4)
            T[:3, :3] = np.reshape(pybullet.getMatrixFromQuaternion(state[5]), (3, 3))
            T[:3, 3] = np.asarray(state[4]) - self.mount
            out[j] = T @ self._fixed[j] if j < self.n else T
        return out

    def render(self, width=640, height=480):
        """RGB image (height, width, 3) of the arm from a fixed viewpoint."""
        target = (self.mount + [0.3, -0.4, 0.0]).tolist()
        view = pybullet.computeViewMatrixFromYawPitchRoll(target, 1.5, 50.0, -25.0, 0.0, 2, physicsClientId=self.client)
        projection = pybullet.computeProjectionMatrixFOV(60.0, width / height, 0.05, 10.0, physicsClientId=self.client)
        _, _, rgba, _, _ = pybullet.getCameraImage(width, height, view, projection,
                                                  renderer=pybullet.ER_TINY_RENDERER, physicsClientId=self.client)
        return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]

    def close(self):
        """Disconnect from PyBullet."""
        if self.client is not None and pybullet.isConnected(self.client):
            pybullet.disconnect(self.client)
        self.client = None
