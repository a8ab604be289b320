"""A Clearpath Husky in the Bullet physics engine (PyPI `pybullet`, Clearpath's URDF from
`pybullet_data`), driven by a skid-steer velocity controller, one 20 ms control period at a
time. No ROS here: `husky_sim.py` serves it over DDS, and the step test runs it alone.

The controller is the simplest a skid-steer base has (as ROS's `diff_drive_controller`
on a Husky): a body velocity command (v, w) becomes one wheel speed per side,

    wheel_left  = (v - w * B / 2) / r        wheel_right = (v + w * B / 2) / r,

with r the wheel radius and B the wheel separation times a multiplier (a skid-steer base
slips in a turn, so it needs a wider wheel speed difference than a differential drive;
Clearpath's husky_control sets such a multiplier too). Each wheel joint then runs
Bullet's VELOCITY_CONTROL motor (a stiff velocity servo) with a maximum torque, so the
torque limit, the wheels' grip and the mass are what shape the response. The command is
held for the whole period, as a robot's firmware holds it between messages.

Odometry is the true velocity of the chassis origin (`base_link`) in the body frame, as
a motion-capture system would measure it, optionally with Gaussian noise from the seed.
Readings under the deadband (1 mm/s, 1 mrad/s by default) read exactly 0, as an encoder
of a standing wheel does: a tuner in lockstep waits for exact rest between episodes.

Everything is deterministic: Bullet in DIRECT mode gives the same state for the same calls,
and the noise comes from `random.Random(seed)`.
"""

import contextlib
import math
import os
import random
from dataclasses import dataclass

import pybullet
import pybullet_data

PERIOD_S = 0.02
SOLVER_ITERATIONS = 10

# From Clearpath's URDF (pybullet_data/husky/husky.urdf): wheel collision cylinders of
# radius 0.17775 m, wheel joints at y = +-0.2854 m.
WHEEL_RADIUS_M = 0.17775
WHEEL_SEPARATION_M = 2 * 0.2854
LEFT_WHEELS = ("front_left_wheel", "rear_left_wheel")
RIGHT_WHEELS = ("front_right_wheel", "rear_right_wheel")

# Clearpath's published top speed of the Husky (1.0 m/s) and husky_control's angular
# limit (2 rad/s): commands beyond these are clamped, as the robot's controller does.
MAX_LINEAR_M_S = 1.0
MAX_ANGULAR_RAD_S = 2.0


@dataclass
class HuskyParams:
    """The simulated robot's physical parameters (all options of husky_sim.py)."""

    physics_hz: int = 500
    """Bullet steps per second (500 or 1000): 10 or 20 steps per control period."""
    payload_kg: float = 0.0
    """Mass added to the chassis (at its centre of mass)."""
    friction: float = 0.8
    """Coulomb friction coefficient of the wheels on the ground (rolling direction)."""
    lateral_friction_ratio: float = 0.3
    """Sideways friction of a wheel as a fraction of `friction` (a tyre slides sideways
    more easily than it slips in its rolling direction; Bullet's anisotropic friction)."""
    motor_torque_nm: float = 30.0
    """Largest torque of each wheel motor, N m (the URDF gives none; see docs/sim.md)."""
    separation_multiplier: float = 1.5
    """The skid-steer wheel separation multiplier of the controller."""
    noise_linear: float = 0.0
    """Standard deviation of the linear odometry noise, m/s."""
    noise_angular: float = 0.0
    """Standard deviation of the angular odometry noise, rad/s."""
    deadband: float = 1e-3
    """Readings with |value| under this read 0 (m/s and rad/s)."""
    seed: int = 1

    def check(self):
        """A one-line error for the first bad parameter, or None."""
        if self.physics_hz not in (500, 1000):
            return f"--physics-hz must be 500 or 1000, not {self.physics_hz}"
        for name in ("payload_kg", "noise_linear", "noise_angular", "deadband"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                return f"--{name.replace('_', '-')} must be a number >= 0, not {value}"
        positive = ("friction", "lateral_friction_ratio", "motor_torque_nm",
                    "separation_multiplier")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                return f"--{name.replace('_', '-')} must be a number > 0, not {value}"
        return None


@contextlib.contextmanager
def _quiet():
    """Bullet's C code prints its URDF import (warnings, merged links) on the process's
    stdout and stderr: silenced, so that the sim's own output is readable."""
    saved = [os.dup(1), os.dup(2)]
    with open(os.devnull, "wb") as null:
        os.dup2(null.fileno(), 1)
        os.dup2(null.fileno(), 2)
    try:
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved:
            os.close(fd)


def _clamp(value, bound):
    if not math.isfinite(value):
        return 0.0
    return max(-bound, min(bound, value))


def _rotate_to_body(orientation, vector):
    """`vector` (world frame) in the body frame of `orientation` (a quaternion)."""
    m = pybullet.getMatrixFromQuaternion(orientation)  # row-major 3x3, body -> world
    return tuple(m[i] * vector[0] + m[i + 3] * vector[1] + m[i + 6] * vector[2]
                 for i in range(3))


class HuskyPhysics:
    """One simulated Husky on a flat plane, at rest at t = 0."""

    def __init__(self, params: HuskyParams):
        self.params = params
        self.noise = random.Random(params.seed)
        self.steps = 0
        with _quiet():
            self.client = pybullet.connect(pybullet.DIRECT)
            self._load()
        # Let it settle on its wheels (1 s of zero commands) so that t = 0 is at rest.
        for _ in range(50):
            self.step(0.0, 0.0)
        self.steps = 0
        self.initial = pybullet.saveState(physicsClientId=self.client)

    def _load(self):
        c, p = self.client, self.params
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        pybullet.setGravity(0, 0, -9.81, physicsClientId=c)
        pybullet.setTimeStep(1.0 / p.physics_hz, physicsClientId=c)
        pybullet.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS, physicsClientId=c)
        plane = pybullet.loadURDF("plane.urdf", physicsClientId=c)
        # Fixed links merged into the chassis: the same mass, fewer bodies, faster.
        self.body = pybullet.loadURDF("husky/husky.urdf", [0, 0, 0.01],
                                      flags=pybullet.URDF_MERGE_FIXED_LINKS,
                                      physicsClientId=c)
        joints = {pybullet.getJointInfo(self.body, j, physicsClientId=c)[1].decode(): j
                  for j in range(pybullet.getNumJoints(self.body, physicsClientId=c))}
        self.left = [joints[n] for n in LEFT_WHEELS]
        self.right = [joints[n] for n in RIGHT_WHEELS]
        pybullet.changeDynamics(plane, -1, lateralFriction=1.0, physicsClientId=c)
        for j in self.left + self.right:
            # Friction is the product of both bodies' coefficients (plane 1.0). The wheel's
            # axis is its local y: anisotropic friction scales the sideways direction.
            pybullet.changeDynamics(self.body, j, lateralFriction=p.friction,
                                    anisotropicFriction=[1.0, p.lateral_friction_ratio, 1.0],
                                    physicsClientId=c)
        base_mass = pybullet.getDynamicsInfo(self.body, -1, physicsClientId=c)[0]
        pybullet.changeDynamics(self.body, -1, mass=base_mass + p.payload_kg,
                                physicsClientId=c)
        # The base's frame in Bullet is its centre of mass; odometry is of base_link's
        # origin, this far from it (in the body frame).
        local_com = pybullet.getDynamicsInfo(self.body, -1, physicsClientId=c)[3]
        self.origin_from_com = tuple(-x for x in local_com)

    def step(self, linear, angular):
        """Holds the command (m/s, rad/s) for one period; returns the odometry after it."""
        p, c = self.params, self.client
        v = _clamp(linear, MAX_LINEAR_M_S)
        w = _clamp(angular, MAX_ANGULAR_RAD_S)
        half_track = WHEEL_SEPARATION_M * p.separation_multiplier / 2.0
        left = (v - w * half_track) / WHEEL_RADIUS_M
        right = (v + w * half_track) / WHEEL_RADIUS_M
        wheels = self.left + self.right
        pybullet.setJointMotorControlArray(
            self.body, wheels, pybullet.VELOCITY_CONTROL,
            targetVelocities=[left, left, right, right],
            forces=[p.motor_torque_nm] * 4, physicsClientId=c)
        for _ in range(p.physics_hz // 50):
            pybullet.stepSimulation(physicsClientId=c)
        self.steps += 1
        return self.odometry()

    def at_rest(self):
        """Both true speeds read 0 (under the deadband, before any noise)."""
        linear, angular = self._true_velocity()
        return abs(linear) < self.params.deadband and abs(angular) < self.params.deadband

    def reset(self):
        """Back to the state at t = 0 (at rest at the origin), exactly."""
        pybullet.restoreState(self.initial, physicsClientId=self.client)

    def odometry(self):
        """(linear m/s, angular rad/s) of base_link in its own frame, as measured."""
        linear, angular = self._true_velocity()
        return self._measured(linear, self.params.noise_linear), \
            self._measured(angular, self.params.noise_angular)

    def _true_velocity(self):
        c = self.client
        _, orientation = pybullet.getBasePositionAndOrientation(self.body, physicsClientId=c)
        v_com, w_world = pybullet.getBaseVelocity(self.body, physicsClientId=c)
        # v_origin = v_com + w x r, r from the centre of mass to the origin (world frame).
        m = pybullet.getMatrixFromQuaternion(orientation)
        r = [sum(m[3 * i + k] * self.origin_from_com[k] for k in range(3)) for i in range(3)]
        v_world = (v_com[0] + w_world[1] * r[2] - w_world[2] * r[1],
                   v_com[1] + w_world[2] * r[0] - w_world[0] * r[2],
                   v_com[2] + w_world[0] * r[1] - w_world[1] * r[0])
        return _rotate_to_body(orientation, v_world)[0], _rotate_to_body(orientation, w_world)[2]

    def _measured(self, value, sigma):
        if abs(value) < self.params.deadband:
            value = 0.0
        if sigma > 0.0:
            value += self.noise.gauss(0.0, sigma)
        return value

    def pose(self):
        """((x, y, z) m, (x, y, z, w) quaternion) of base_link's origin in the world."""
        c = self.client
        com, orientation = pybullet.getBasePositionAndOrientation(self.body, physicsClientId=c)
        m = pybullet.getMatrixFromQuaternion(orientation)
        position = tuple(com[i] + sum(m[3 * i + k] * self.origin_from_com[k] for k in range(3))
                         for i in range(3))
        return position, orientation

    def close(self):
        pybullet.disconnect(physicsClientId=self.client)
