"""A ROS 2 robot on another DDS implementation: Eclipse Cyclone DDS (PyPI `cyclonedds`,
which bundles the C library), with the ROS 2 message types written out as IDL structs
(examples/sim/ros2_msgs.py).

It takes `geometry_msgs/msg/TwistStamped` on `/cmd_vel` and publishes `nav_msgs/msg/Odometry`
on `/odom` at 50 Hz: a first-order velocity robot (time constant 0.1 s, no delay), the
velocity command held between messages. Used by tests/ros2.rs to check that
`tuner-host ros2` interoperates with a DDS it does not share code with.

usage: python3 ros2_cyclone_robot.py DOMAIN_ID SECONDS
"""

import math
import sys
import time
from pathlib import Path

from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


# The message types, shared with the physics simulator (examples/sim/ros2_msgs.py): the
# names and field orders of the ROS 2 `.msg` files as Cyclone DDS IDL structs.
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "sim"))
from ros2_msgs import Header, Odometry, Point, Pose, PoseWithCovariance, Quaternion  # noqa: E402
from ros2_msgs import Time, Twist, TwistStamped, TwistWithCovariance, Vector3  # noqa: E402


PERIOD_S = 0.02
TIME_CONSTANT_S = 0.1


def zero3():
    return Vector3(0.0, 0.0, 0.0)


def main():
    domain_id, seconds = int(sys.argv[1]), float(sys.argv[2])
    # ROS 2's QoS for these topics; XCDR1 (plain CDR), what every ROS 2 RMW speaks.
    qos = Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.History.KeepLast(10),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )
    dp = DomainParticipant(domain_id)
    commands = DataReader(dp, Topic(dp, "rt/cmd_vel", TwistStamped, qos=qos), qos=qos)
    odometry = DataWriter(dp, Topic(dp, "rt/odom", Odometry, qos=qos), qos=qos)
    alpha = 1.0 - math.exp(-PERIOD_S / TIME_CONSTANT_S)
    command = (0.0, 0.0)
    velocity = [0.0, 0.0]
    end = time.monotonic() + seconds
    next_tick = time.monotonic()
    while time.monotonic() < end:
        for sample in commands.take(N=100):
            command = (sample.twist.linear.x, sample.twist.angular.z)
        velocity[0] += alpha * (command[0] - velocity[0])
        velocity[1] += alpha * (command[1] - velocity[1])
        now_ns = time.time_ns()
        odometry.write(
            Odometry(
                header=Header(Time(now_ns // 10**9, now_ns % 10**9), "odom"),
                child_frame_id="base_link",
                pose=PoseWithCovariance(
                    Pose(Point(0.0, 0.0, 0.0), Quaternion(0.0, 0.0, 0.0, 1.0)),
                    [0.0] * 36,
                ),
                twist=TwistWithCovariance(
                    Twist(Vector3(velocity[0], 0.0, 0.0), Vector3(0.0, 0.0, velocity[1])),
                    [0.0] * 36,
                ),
            )
        )
        next_tick += PERIOD_S
        pause = next_tick - time.monotonic()
        if pause > 0:
            time.sleep(pause)
        elif pause < -PERIOD_S:
            next_tick = time.monotonic()


if __name__ == "__main__":
    main()
