//! The ROS 2 messages a robot's bag holds, as serde structs in their `.msg` field order, so
//! that CDR (de)serialisation with `cdr-encoding` reads and writes them as ROS 2 does;
//! plus the 4-byte encapsulation header every serialised ROS 2 message starts with.
//!
//! Shared by `identify` (reading bags) and the `ros2` commands (publishing, writing bags).
//! Field order is the wire format: do not reorder.

use serde::de::{Deserializer, Error as _, SeqAccess, Visitor};
use serde::ser::{SerializeTuple, Serializer};
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second, `0..1_000_000_000`.
    pub nanosec: u32,
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame the data is in.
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

/// `geometry_msgs/msg/Twist`: `linear.x` is the forward speed (m/s), `angular.z` the yaw
/// rate (rad/s) of a ground robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s.
    pub linear: Vector3,
    /// Angular velocity, rad/s.
    pub angular: Vector3,
}

/// `geometry_msgs/msg/TwistStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The twist.
    pub twist: Twist,
}

/// `geometry_msgs/msg/Point`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m.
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
    /// Position, m.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// A row-major 6×6 covariance, `float64[36]`: a CDR fixed array, no length on the wire
/// (serde derives stop at 32 elements, hence the hand-written impls).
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
        struct ArrayVisitor;
        impl<'de> Visitor<'de> for ArrayVisitor {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("36 float64")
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
        deserializer.deserialize_tuple(36, ArrayVisitor)
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `nav_msgs/msg/Odometry`: the measured velocity is `twist.twist` (in `child_frame_id`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the pose's frame (`odom`).
    pub header: Header,
    /// The twist's frame (`base_link`).
    pub child_frame_id: String,
    /// Pose estimate.
    pub pose: PoseWithCovariance,
    /// Velocity estimate.
    pub twist: TwistWithCovariance,
}

/// `rosgraph_msgs/msg/Clock` (`/clock` for simulated time).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The current time.
    pub clock: Time,
}

/// The ROS 2 type names, as in a bag's schema records.
pub mod type_name {
    /// `geometry_msgs/msg/Twist`.
    pub const TWIST: &str = "geometry_msgs/msg/Twist";
    /// `geometry_msgs/msg/TwistStamped`.
    pub const TWIST_STAMPED: &str = "geometry_msgs/msg/TwistStamped";
    /// `nav_msgs/msg/Odometry`.
    pub const ODOMETRY: &str = "nav_msgs/msg/Odometry";
    /// `rosgraph_msgs/msg/Clock`.
    pub const CLOCK: &str = "rosgraph_msgs/msg/Clock";
}

/// Why a serialised message could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodeError(pub String);

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DecodeError {}

/// Reads one serialised ROS 2 message: the encapsulation header (`00 01` little-endian
/// CDR, `00 00` big-endian, two option bytes), then the CDR body, aligned from the
/// body's start.
///
/// # Errors
/// A short buffer, another encapsulation (XCDR2, parameter lists) or a body that does
/// not decode as `T`.
pub fn decode<T: serde::de::DeserializeOwned>(data: &[u8]) -> Result<T, DecodeError> {
    let (header, body) = data
        .split_at_checked(4)
        .ok_or_else(|| DecodeError(format!("{} bytes, shorter than the CDR header", data.len())))?;
    let result = match header {
        [0x00, 0x01, _, _] => {
            cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body).map(|(v, _)| v)
        }
        [0x00, 0x00, _, _] => {
            cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body).map(|(v, _)| v)
        }
        _ => {
            return Err(DecodeError(format!(
                "encapsulation {header:02x?} is not plain CDR"
            )))
        }
    };
    result.map_err(|e| DecodeError(e.to_string()))
}

/// Serialises `message` as ROS 2 does: little-endian CDR header `00 01 00 00`, then the
/// body.
///
/// # Errors
/// The value cannot be serialised (not for these message types).
pub fn encode<T: Serialize>(message: &T) -> Result<Vec<u8>, DecodeError> {
    let body = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(message)
        .map_err(|e| DecodeError(e.to_string()))?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    out.extend_from_slice(&body);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odometry_round_trips_and_has_the_ros2_size() {
        let mut odom = Odometry {
            child_frame_id: "base_link".into(),
            ..Odometry::default()
        };
        odom.header.frame_id = "odom".into();
        odom.twist.twist.linear.x = 0.25;
        odom.twist.twist.angular.z = -1.5;
        odom.pose.covariance.0[35] = 7.0;
        let bytes = encode(&odom).expect("encodes");
        // 4 header + stamp 8 + "odom\0" (4+5, padded to 20) + "base_link\0" (4+10 → 36,
        // padded to 40 for the doubles) + 7 + 36 + 6 + 36 doubles.
        assert_eq!(bytes.len(), 4 + 40 + 8 * (7 + 36 + 6 + 36));
        assert_eq!(decode::<Odometry>(&bytes), Ok(odom));
    }

    #[test]
    fn refuses_other_encapsulations() {
        assert!(decode::<Twist>(&[0x00, 0x07, 0, 0]).is_err());
        assert!(decode::<Twist>(&[0x00]).is_err());
        assert!(decode::<Twist>(&[0x00, 0x01, 0, 0, 1, 2]).is_err());
    }
}
