"""A simulated Clearpath Husky (Bullet physics, husky_physics.py) served as a ROS 2 robot
on Cyclone DDS, speaking what `tuner-host ros2` speaks: velocity commands in on
`<namespace>/cmd_vel` (geometry_msgs/msg/TwistStamped, or Twist with --cmd-type twist),
odometry out on `<namespace>/odom` (nav_msgs/msg/Odometry). See docs/sim.md.

    python3 examples/sim/husky_sim.py                     # real time, odometry at 50 Hz
    python3 examples/sim/husky_sim.py --lockstep          # simulated time on /clock
    python3 examples/sim/husky_sim.py --step-test step.csv  # open-loop log, no ROS

Real time: every 20 ms of wall time the newest command is held for one period (zero when
none came for 0.5 s, as diff_drive_controller's cmd_vel_timeout), then odometry stamped
with the wall clock. Lockstep (`tuner-host ros2 ... --lockstep`, `ros2 robot --lockstep`):
time starts at 0 and advances one period per command that answers the last odometry (a
TwistStamped whose stamp equals it; any Twist), after which /clock and the odometry are
published; with no such command for 0.1 s the odometry is published again. The same
commands give the same odometry, byte for byte. In lockstep a zero command that leaves the
robot at rest puts the simulation back to its start state (pose included), so every
episode a tuner starts from rest starts from the same state (--no-reset-at-rest: never).
"""

import argparse
import math
import os
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from husky_physics import PERIOD_S, HuskyParams, HuskyPhysics  # noqa: E402

PERIOD_NS = 20_000_000
COMMAND_TIMEOUT_S = 0.5
LOCKSTEP_REPEAT_S = 0.1


def parse_args(argv):
    a = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--lockstep", action="store_true",
                   help="one 20 ms period per command, simulated time on /clock")
    a.add_argument("--no-reset-at-rest", action="store_true",
                   help="in lockstep, do not go back to the start state when at rest and commanded zero")
    a.add_argument("--namespace", default="/", help="namespace of cmd_vel and odom (/)")
    a.add_argument("--domain-id", type=int, default=None,
                   help="DDS domain (default: ROS_DOMAIN_ID, else 0)")
    a.add_argument("--cmd-type", choices=("twist-stamped", "twist"), default="twist-stamped")
    a.add_argument("--seconds", type=float, default=None,
                   help="stop after this many seconds of wall time (default: run until killed)")
    a.add_argument("--step-test", metavar="OUT.csv",
                   help="run the open-loop step test alone (no ROS) and write its log")
    a.add_argument("--step-seconds", type=float, default=60.0,
                   help="length of the step test, s (60)")
    d = HuskyParams()
    a.add_argument("--physics-hz", type=int, default=d.physics_hz, help="500 or 1000 (500)")
    a.add_argument("--payload-kg", type=float, default=d.payload_kg,
                   help=f"mass added to the chassis, kg ({d.payload_kg})")
    a.add_argument("--friction", type=float, default=d.friction,
                   help=f"wheel-ground friction coefficient ({d.friction})")
    a.add_argument("--lateral-friction-ratio", type=float, default=d.lateral_friction_ratio,
                   help=f"sideways friction as a fraction of --friction ({d.lateral_friction_ratio})")
    a.add_argument("--motor-torque-nm", type=float, default=d.motor_torque_nm,
                   help=f"largest torque of each wheel motor, N m ({d.motor_torque_nm})")
    a.add_argument("--separation-multiplier", type=float, default=d.separation_multiplier,
                   help=f"skid-steer wheel separation multiplier ({d.separation_multiplier})")
    a.add_argument("--noise-linear", type=float, default=d.noise_linear,
                   help="odometry noise, standard deviation, m/s (0)")
    a.add_argument("--noise-angular", type=float, default=d.noise_angular,
                   help="odometry noise, standard deviation, rad/s (0)")
    a.add_argument("--deadband", type=float, default=d.deadband,
                   help=f"readings under this read 0, m/s and rad/s ({d.deadband})")
    a.add_argument("--seed", type=int, default=d.seed, help="seed of the noise and the step test")
    return a.parse_args(argv)


def params_of(args):
    return HuskyParams(
        physics_hz=args.physics_hz, payload_kg=args.payload_kg, friction=args.friction,
        lateral_friction_ratio=args.lateral_friction_ratio,
        motor_torque_nm=args.motor_torque_nm,
        separation_multiplier=args.separation_multiplier, noise_linear=args.noise_linear,
        noise_angular=args.noise_angular, deadband=args.deadband, seed=args.seed)


def resolve(namespace, topic):
    """ROS name resolution: `topic` under `namespace` (both without a trailing slash)."""
    return namespace.rstrip("/") + "/" + topic


class Server:
    """The robot's DDS endpoints and its physics."""

    def __init__(self, args, physics):
        # Imported here so that --step-test needs no DDS.
        from cyclonedds.core import ReadCondition, SampleState, ViewState, InstanceState, WaitSet
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        import ros2_msgs as m

        self.m = m
        self.physics = physics
        self.stamped = args.cmd_type == "twist-stamped"
        domain = args.domain_id
        if domain is None:
            domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
        self.domain = domain
        qos = m.qos()
        self.participant = DomainParticipant(domain)
        dp = self.participant
        cmd_type = m.TwistStamped if self.stamped else m.Twist
        self.command_type = cmd_type
        cmd = m.dds_topic(resolve(args.namespace, "cmd_vel"))
        odom = m.dds_topic(resolve(args.namespace, "odom"))
        self.commands = DataReader(dp, Topic(dp, cmd, cmd_type, qos=qos), qos=qos)
        self.odometry = DataWriter(dp, Topic(dp, odom, m.Odometry, qos=qos), qos=qos)
        self.clock = None
        if args.lockstep:
            self.clock = DataWriter(dp, Topic(dp, "rt/clock", m.Clock, qos=qos), qos=qos)
        mask = SampleState.Any | ViewState.Any | InstanceState.Any
        self.waitset = WaitSet(dp)
        self.waitset.attach(ReadCondition(self.commands, mask))
        self.velocity = (0.0, 0.0)
        self.reset_at_rest = args.lockstep and not args.no_reset_at_rest

    def take(self):
        """Commands received since the last call: (stamp ns or None, linear, angular)."""
        out = []
        for s in self.commands.take(N=100):
            if not isinstance(s, self.command_type):
                continue  # an invalid sample: a writer left (its data is not a command)
            twist = s.twist if self.stamped else s
            stamp = self.m.stamp_ns(s.header.stamp) if self.stamped else None
            out.append((stamp, twist.linear.x, twist.angular.z))
        return out

    def step(self, linear, angular):
        self.velocity = self.physics.step(linear, angular)
        if self.reset_at_rest and linear == 0.0 and angular == 0.0 and self.physics.at_rest():
            # Stopped and told to stay: back to the start state, so that every episode a
            # tuner starts from rest starts from the same state (as `ros2 robot`'s model
            # plants do), and a tuning run gives the same result every time.
            self.physics.reset()
            self.velocity = self.physics.odometry()

    def publish(self, stamp_ns):
        m = self.m
        stamp = m.ros_time(stamp_ns)
        if self.clock is not None:
            self.clock.write(m.Clock(stamp))
        (x, y, z), (qx, qy, qz, qw) = self.physics.pose()
        linear, angular = self.velocity
        self.odometry.write(m.Odometry(
            header=m.Header(stamp, "odom"),
            child_frame_id="base_link",
            pose=m.PoseWithCovariance(
                m.Pose(m.Point(x, y, z), m.Quaternion(qx, qy, qz, qw)), [0.0] * 36),
            twist=m.TwistWithCovariance(
                m.Twist(m.Vector3(linear, 0.0, 0.0), m.Vector3(0.0, 0.0, angular)),
                [0.0] * 36),
        ))

    def wait(self, seconds):
        """Waits at most `seconds` for a command."""
        self.waitset.wait(max(0, int(seconds * 1e9)))


def real_time(server, until):
    command, last_command_at = (0.0, 0.0), time.monotonic()
    next_tick = time.monotonic()
    while until is None or time.monotonic() < until:
        for _, linear, angular in server.take():
            command, last_command_at = (linear, angular), time.monotonic()
        if time.monotonic() - last_command_at > COMMAND_TIMEOUT_S:
            command = (0.0, 0.0)
        server.step(*command)
        server.publish(time.time_ns())
        next_tick += PERIOD_S
        pause = next_tick - time.monotonic()
        if pause > 0:
            time.sleep(pause)
        elif pause < -PERIOD_S:
            # Fell more than a period behind (the machine stalled): start the grid again
            # rather than publishing a burst.
            next_tick = time.monotonic()


def lockstep(server, until):
    now_ns = 0
    server.publish(now_ns)
    while until is None or time.monotonic() < until:
        deadline = time.monotonic() + LOCKSTEP_REPEAT_S
        got = server.take()
        while not got and time.monotonic() < deadline:
            server.wait(deadline - time.monotonic())
            got = server.take()
        if not got:
            server.publish(now_ns)
            continue
        for stamp, linear, angular in got:
            # A resend of an answered command (its stamp is an older time) is not a new
            # period.
            if stamp is None or stamp == now_ns:
                server.step(linear, angular)
                now_ns += PERIOD_NS
                server.publish(now_ns)


def _interrupt(_signal, _frame):
    # SIGTERM ends the run as Ctrl-C does.
    raise KeyboardInterrupt


def main(argv):
    args = parse_args(argv)
    params = params_of(args)
    problem = params.check()
    if problem is None and not args.namespace.startswith("/"):
        problem = f"--namespace must start with /, not {args.namespace!r}"
    if problem is None and args.seconds is not None and not args.seconds > 0:
        problem = f"--seconds must be > 0, not {args.seconds}"
    if problem is not None:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    if args.step_test:
        import step_test
        return step_test.run(params, args.step_test, args.step_seconds)
    physics = HuskyPhysics(params)
    server = Server(args, physics)
    until = None if args.seconds is None else time.monotonic() + args.seconds
    mode = "lockstep" if args.lockstep else "real time"
    print(f"husky_sim: {mode} on domain {server.domain}: "
          f"{resolve(args.namespace, 'cmd_vel')} in, {resolve(args.namespace, 'odom')} out",
          file=sys.stderr, flush=True)
    try:
        (lockstep if args.lockstep else real_time)(server, until)
    except KeyboardInterrupt:
        pass
    physics.close()
    return 0


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, _interrupt)
    sys.exit(main(sys.argv[1:]))
