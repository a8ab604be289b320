//! The ROS 2 messages the tuner speaks, as serde structs whose fields follow the `.msg`
//! files in order: CDR has no field names, so the order *is* the wire format.
//!
//! [`definitions`] holds the `.msg` texts in the `ros2msg` layout of a rosbag2 MCAP
//! schema (the type's own definition, then each dependency after a `MSG:` separator).

use serde::de::{Error as _, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second, `< 1e9`.
    pub nanosec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after the epoch of its clock (saturating at the `i32`
    /// seconds range).
    pub fn from_nanos(ns: u64) -> Self {
        let sec = i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX);
        // The remainder is below 1e9, so it fits.
        let nanosec = u32::try_from(ns % 1_000_000_000).unwrap_or(0);
        Self { sec, nanosec }
    }

    /// Nanoseconds since the epoch of its clock (0 for a negative time).
    pub fn as_nanos(self) -> u64 {
        u64::try_from(self.sec).unwrap_or(0) * 1_000_000_000 + u64::from(self.nanosec)
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time of the data.
    pub stamp: Time,
    /// Coordinate frame of the data.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Twist`: velocity, m/s and rad/s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s (`x` forward).
    pub linear: Vector3,
    /// Angular velocity, rad/s (`z` yaw rate).
    pub angular: Vector3,
}

impl Twist {
    /// A planar robot's twist: `linear.x` m/s and `angular.z` rad/s.
    pub fn planar(linear_m_s: f64, angular_rad_s: f64) -> Self {
        Self {
            linear: Vector3 {
                x: linear_m_s,
                ..Vector3::default()
            },
            angular: Vector3 {
                z: angular_rad_s,
                ..Vector3::default()
            },
        }
    }
}

/// `geometry_msgs/msg/TwistStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The velocity command.
    pub twist: Twist,
}

/// `geometry_msgs/msg/Point`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    /// The identity rotation (the `.msg` default `w = 1`).
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// A row-major 6×6 covariance, `float64[36]`: a fixed-size CDR array (no length prefix).
/// serde derives stop at 32 elements, so this one is written out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Self([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut tuple = serializer.serialize_tuple(36)?;
        for v in &self.0 {
            tuple.serialize_element(v)?;
        }
        tuple.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Array;
        impl<'de> Visitor<'de> for Array {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64 values")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
                let mut out = [0.0; 36];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(out))
            }
        }
        deserializer.deserialize_tuple(36, Array)
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// Pose.
    pub pose: Pose,
    /// Its covariance (x, y, z, rotation about x, y, z).
    pub covariance: Covariance,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// Twist.
    pub twist: Twist,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `nav_msgs/msg/Odometry`: the tuner reads `twist.twist.linear.x` and
/// `twist.twist.angular.z`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the pose's frame (`odom`).
    pub header: Header,
    /// The twist's frame (`base_link`).
    pub child_frame_id: String,
    /// Pose in `header.frame_id`.
    pub pose: PoseWithCovariance,
    /// Velocity in `child_frame_id`.
    pub twist: TwistWithCovariance,
}

impl Odometry {
    /// The measured planar velocity: `(linear.x m/s, angular.z rad/s)`.
    pub fn planar_velocity(&self) -> (f64, f64) {
        (self.twist.twist.linear.x, self.twist.twist.angular.z)
    }

    /// The planar position: `(pose.pose.position.x m, pose.pose.position.y m)`.
    pub fn planar_position(&self) -> (f64, f64) {
        (self.pose.pose.position.x, self.pose.pose.position.y)
    }
}

/// `rosgraph_msgs/msg/Clock`: simulation time on `/clock`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The simulation's time now.
    pub clock: Time,
}

/// A message type: its ROS name (`package/msg/Type`) and `ros2msg` schema text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Definition {
    /// The package, e.g. `geometry_msgs`.
    pub package: &'static str,
    /// The type, e.g. `TwistStamped`.
    pub name: &'static str,
    /// The `.msg` text with its dependencies, as rosbag2 writes it into an MCAP schema.
    pub schema: &'static str,
}

impl Definition {
    /// `package/msg/Type`, the schema name in a rosbag2 MCAP file.
    pub fn full_name(&self) -> String {
        format!("{}/msg/{}", self.package, self.name)
    }
}

/// What stands between two definitions of a `ros2msg` schema.
pub const SEPARATOR: &str =
    "================================================================================\n";

/// One dependency of a schema: the separator, `MSG: <type>`, its text (a macro because
/// `concat!` takes only literals, and the schemas are `const`).
macro_rules! dependency {
    ($name:literal, $text:expr) => {
        concat!(
            "================================================================================\n",
            "MSG: ",
            $name,
            "\n",
            $text
        )
    };
}

/// The definitions of the message types the tuner publishes, subscribes or records.
pub mod definitions {
    use super::Definition;

    /// `geometry_msgs/msg/Twist`.
    pub const TWIST: Definition = Definition {
        package: "geometry_msgs",
        name: "Twist",
        schema: concat!(
            "Vector3  linear\nVector3  angular\n",
            dependency!("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
        ),
    };

    /// `geometry_msgs/msg/TwistStamped`.
    pub const TWIST_STAMPED: Definition = Definition {
        package: "geometry_msgs",
        name: "TwistStamped",
        schema: concat!(
            "std_msgs/Header header\nTwist twist\n",
            dependency!(
                "std_msgs/Header",
                "builtin_interfaces/Time stamp\nstring frame_id\n"
            ),
            dependency!("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
            dependency!("geometry_msgs/Twist", "Vector3  linear\nVector3  angular\n"),
            dependency!("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
        ),
    };

    /// `nav_msgs/msg/Odometry`.
    pub const ODOMETRY: Definition = Definition {
        package: "nav_msgs",
        name: "Odometry",
        schema: concat!(
            "std_msgs/Header header\nstring child_frame_id\n",
            "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
            dependency!(
                "std_msgs/Header",
                "builtin_interfaces/Time stamp\nstring frame_id\n"
            ),
            dependency!("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
            dependency!(
                "geometry_msgs/PoseWithCovariance",
                "Pose pose\nfloat64[36] covariance\n"
            ),
            dependency!(
                "geometry_msgs/Pose",
                "Point position\nQuaternion orientation\n"
            ),
            dependency!("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
            dependency!(
                "geometry_msgs/Quaternion",
                "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
            ),
            dependency!(
                "geometry_msgs/TwistWithCovariance",
                "Twist twist\nfloat64[36] covariance\n"
            ),
            dependency!("geometry_msgs/Twist", "Vector3  linear\nVector3  angular\n"),
            dependency!("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
        ),
    };

    /// `rosgraph_msgs/msg/Clock`.
    pub const CLOCK: Definition = Definition {
        package: "rosgraph_msgs",
        name: "Clock",
        schema: concat!(
            "builtin_interfaces/Time clock\n",
            dependency!("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
        ),
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_client::rustdds::cdr_encoding;

    fn cdr<T: Serialize>(value: &T) -> Vec<u8> {
        cdr_encoding::to_vec::<T, byteorder::LittleEndian>(value).expect("serializable")
    }

    #[test]
    fn odometry_has_the_ros_wire_size() {
        // Header (8 stamp + 4 length + "odom\0" = 17, padded to 20), child frame
        // (4 + "base_link\0" = 14 → 34, padded to 40 for the f64s), pose 7 f64 + 36 f64,
        // twist 6 f64 + 36 f64: 40 + 85·8 = 720 bytes.
        let odom = Odometry {
            header: Header {
                stamp: Time::from_nanos(1),
                frame_id: "odom".into(),
            },
            child_frame_id: "base_link".into(),
            ..Odometry::default()
        };
        let bytes = cdr(&odom);
        assert_eq!(bytes.len(), 720);
        let (back, _) =
            cdr_encoding::from_bytes::<Odometry, byteorder::LittleEndian>(&bytes).expect("reads");
        assert_eq!(back, odom);
    }

    #[test]
    fn twist_stamped_round_trips_with_the_velocity_where_ros_puts_it() {
        let msg = TwistStamped {
            header: Header::default(),
            twist: Twist::planar(0.25, -0.5),
        };
        let bytes = cdr(&msg);
        // 8 stamp + 4 length + "\0" = 13, padded to 16, then 6 f64.
        assert_eq!(bytes.len(), 16 + 48);
        assert_eq!(bytes.get(16..24), Some(&0.25f64.to_le_bytes()[..]));
        assert_eq!(bytes.get(56..64), Some(&(-0.5f64).to_le_bytes()[..]));
    }

    #[test]
    fn time_splits_nanoseconds_into_seconds_and_the_rest() {
        let t = Time::from_nanos(3_020_000_001);
        assert_eq!((t.sec, t.nanosec), (3, 20_000_001));
        assert_eq!(t.as_nanos(), 3_020_000_001);
    }

    #[test]
    fn every_schema_names_each_dependency_once_after_a_separator() {
        for d in [
            definitions::TWIST,
            definitions::TWIST_STAMPED,
            definitions::ODOMETRY,
            definitions::CLOCK,
        ] {
            let parts: Vec<&str> = d.schema.split(SEPARATOR).collect();
            assert!(!parts.first().is_some_and(|p| p.starts_with("MSG:")));
            for part in parts.iter().skip(1) {
                assert!(part.starts_with("MSG: "), "{}: {part}", d.name);
            }
        }
    }
}
