"""The open-loop step test of the simulated Husky, as a user's script on their robot
would run it: velocity steps on both channels (several amplitudes, both signs, holds of
different lengths), with the odometry logged at 50 Hz as the CSV that
`tuner-host identify` reads (SPEC section 7: t, command_linear, command_angular,
measured_linear, measured_angular). Run alone, no ROS: `husky_sim.py --step-test OUT.csv`.

Row k is time t = k * 20 ms: the odometry measured at t, and the command sent at t
(held until t + 20 ms), as a `ros2 bag record` of odom and cmd_vel lines them up.
"""

import os
import random
import sys

from husky_physics import PERIOD_S, HuskyPhysics

# Step amplitudes, each used with both signs: the linear ones span the tuner's routes
# (-0.3 to 0.7 m/s) and more; the angular ones a Husky's usual turning rates.
LINEAR_LEVELS_M_S = (0.2, 0.4, 0.6, 0.8)
ANGULAR_LEVELS_RAD_S = (0.3, 0.6, 0.9)
# Holds, s: the channels use different ones, so that their steps seldom coincide (a fit
# of one channel then does not see the other's steps as its own).
LINEAR_HOLDS_S = (1.0, 2.0, 3.0)
ANGULAR_HOLDS_S = (1.4, 2.2, 2.6)
# At rest before the first step, s.
LEAD_IN_S = 1.0


def schedule(levels, holds, seconds, rng):
    """Per period, the command of a step sequence `seconds` long: every level with both
    signs in an order drawn from `rng`, each held for one of `holds`, then again."""
    periods = round(seconds / PERIOD_S)
    out = [0.0] * round(LEAD_IN_S / PERIOD_S)
    while len(out) < periods:
        steps = [s * level for level in levels for s in (1.0, -1.0)] + [0.0]
        rng.shuffle(steps)
        for value in steps:
            out.extend([value] * round(rng.choice(holds) / PERIOD_S))
    return out[:periods]


def write(path, rows):
    """Writes the log at `path` whole, or nothing (a temporary file renamed at the end)."""
    tmp = path + ".part"
    with open(tmp, "w", encoding="ascii") as f:
        f.write("t,command_linear,command_angular,measured_linear,measured_angular\n")
        for k, (cl, ca, ml, ma) in enumerate(rows):
            f.write(f"{k * PERIOD_S:.2f},{cl!r},{ca!r},{ml!r},{ma!r}\n")
    os.replace(tmp, path)


def run(params, path, seconds):
    """Runs the step test on a fresh simulated Husky and writes its log to `path`."""
    if not seconds >= 5.0:
        # identify needs 5 s of samples.
        print(f"error: --step-seconds must be at least 5, not {seconds}", file=sys.stderr)
        return 2
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        print(f"error: cannot write {path}: no directory {directory}", file=sys.stderr)
        return 1
    rng = random.Random(params.seed)
    linear = schedule(LINEAR_LEVELS_M_S, LINEAR_HOLDS_S, seconds, rng)
    angular = schedule(ANGULAR_LEVELS_RAD_S, ANGULAR_HOLDS_S, seconds, rng)
    physics = HuskyPhysics(params)
    measured = physics.odometry()
    rows = []
    for cl, ca in zip(linear, angular):
        rows.append((cl, ca) + measured)
        measured = physics.step(cl, ca)
    physics.close()
    try:
        write(path, rows)
    except OSError as e:
        print(f"error: cannot write {path}: {e}", file=sys.stderr)
        return 1
    print(f"step test: {len(rows)} samples ({len(rows) * PERIOD_S:.0f} s) written to {path}")
    return 0
