"""A ROS 2 robot on another DDS implementation: Eclipse Cyclone DDS (PyPI `cyclonedds`,
which bundles the C library), with the ROS 2 message types written out as IDL structs.

It takes `geometry_msgs/msg/TwistStamped` on `/cmd_vel` and publishes `nav_msgs/msg/Odometry`
on `/odom` at 50 Hz: a first-order velocity robot (time constant 0.1 s, no delay), the
velocity command held between messages. Used by tests/ros2.rs to check that
`tuner-host ros2` interoperates with a DDS it does not share code with.

usage: python3 ros2_cyclone_robot.py DOMAIN_ID SECONDS
"""

import math
import sys
import time
from dataclasses import dataclass, field

import cyclonedds.idl.annotations as annotate
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float64, int32, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
@annotate.final
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
@annotate.final
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
class TwistStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TwistStamped_"):
    header: Header
    twist: Twist


@dataclass
@annotate.final
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
@annotate.final
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
@annotate.final
class PoseWithCovariance(
    IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"
):
    pose: Pose
    covariance: array[float64, 36]


@dataclass
@annotate.final
class TwistWithCovariance(
    IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"
):
    twist: Twist
    covariance: array[float64, 36]


@dataclass
@annotate.final
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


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
