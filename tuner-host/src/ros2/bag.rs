//! Episodes recorded as ROS 2 bags: MCAP files in rosbag2's layout (profile `ros2`,
//! `ros2msg` schemas, `cdr` messages with their encapsulation header), so `tuner-host
//! identify`, `ros2 bag` and Foxglove read them.
//!
//! A bag is built in memory (an episode is a few hundred kilobytes) and written in one go
//! through a temporary file that is renamed over the target: an interrupted run leaves
//! no half-written bag.

use super::msg::{definitions, Definition};
use crate::outputs::atomic::{self as output, OutputError};
use mcap::records::MessageHeader;
use ros2_client::rustdds::cdr_encoding;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Cursor, Write as _};
use std::path::Path;

/// CDR little-endian encapsulation (`CDR_LE`, options 0), the first four bytes of every
/// message payload in a ROS 2 bag.
const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why a bag could not be built.
#[derive(Debug)]
pub struct BagError(pub String);

impl std::fmt::Display for BagError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BagError {}

impl From<mcap::McapError> for BagError {
    fn from(e: mcap::McapError) -> Self {
        Self(format!("MCAP: {e}"))
    }
}

impl From<OutputError> for BagError {
    fn from(e: OutputError) -> Self {
        Self(e.to_string())
    }
}

/// A topic of the bag: its channel id and the next sequence number.
#[derive(Clone, Copy, Debug)]
pub struct Topic {
    channel_id: u16,
    sequence: u32,
}

/// A ROS 2 bag being recorded.
pub struct Bag {
    writer: mcap::Writer<Cursor<Vec<u8>>>,
    scratch: Vec<u8>,
}

impl std::fmt::Debug for Bag {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bag").finish_non_exhaustive()
    }
}

impl Bag {
    /// An empty bag.
    ///
    /// # Errors
    /// The MCAP writer failed (it writes to memory, so only on a library error).
    pub fn new() -> Result<Self, BagError> {
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("evopid tuner-host ", env!("CARGO_PKG_VERSION")))
            // The mcap crate is built without compressors (feature `ros2` needs none):
            // chunks stay uncompressed, which every reader takes.
            .compression(None);
        let writer = options.create(Cursor::new(Vec::new()))?;
        Ok(Self {
            writer,
            scratch: Vec::with_capacity(1024),
        })
    }

    /// Adds topic `name` (a full ROS name, e.g. `/cmd_vel`) of message type `definition`.
    ///
    /// # Errors
    /// The MCAP writer failed.
    pub fn add_topic(&mut self, name: &str, definition: &Definition) -> Result<Topic, BagError> {
        let schema_id = self.writer.add_schema(
            &definition.full_name(),
            "ros2msg",
            definition.schema.as_bytes(),
        )?;
        let channel_id = self
            .writer
            .add_channel(schema_id, name, "cdr", &BTreeMap::new())?;
        Ok(Topic {
            channel_id,
            sequence: 0,
        })
    }

    /// Records `message` on `topic` at `log_time_ns` (ns since the epoch of the robot's
    /// clock: wall time, or simulated time in lockstep).
    ///
    /// # Errors
    /// The message cannot be serialized or the MCAP writer failed.
    pub fn record<M: Serialize>(
        &mut self,
        topic: &mut Topic,
        log_time_ns: u64,
        message: &M,
    ) -> Result<(), BagError> {
        self.scratch.clear();
        self.scratch.extend_from_slice(&CDR_LE_HEADER);
        let payload = cdr_encoding::to_vec::<M, byteorder::LittleEndian>(message)
            .map_err(|e| BagError(format!("CDR: {e}")))?;
        let _ = self.scratch.write_all(&payload);
        topic.sequence = topic.sequence.wrapping_add(1);
        self.writer.write_to_known_channel(
            &MessageHeader {
                channel_id: topic.channel_id,
                sequence: topic.sequence,
                log_time: log_time_ns,
                publish_time: log_time_ns,
            },
            &self.scratch,
        )?;
        Ok(())
    }

    /// Finishes the bag and writes it to `path` atomically.
    ///
    /// # Errors
    /// The MCAP writer failed or the file cannot be written.
    pub fn write(mut self, path: &Path) -> Result<(), BagError> {
        self.writer.finish()?;
        let bytes = self.writer.into_inner().into_inner();
        output::write_atomic(path, output::Durability::Synced, |w| w.write_all(&bytes))?;
        Ok(())
    }
}

/// The topics of an episode's bag: the commands, the odometry and (lockstep) the clock.
#[derive(Debug)]
pub struct EpisodeBag {
    /// The bag.
    pub bag: Bag,
    /// Commands as published.
    pub commands: Topic,
    /// Odometry as received.
    pub odometry: Topic,
}

impl EpisodeBag {
    /// A bag with the command topic `cmd_topic` (TwistStamped, or Twist if `stamped` is
    /// false) and the odometry topic `odom_topic`.
    ///
    /// # Errors
    /// The MCAP writer failed.
    pub fn new(cmd_topic: &str, stamped: bool, odom_topic: &str) -> Result<Self, BagError> {
        let mut bag = Bag::new()?;
        let command_type = if stamped {
            definitions::TWIST_STAMPED
        } else {
            definitions::TWIST
        };
        let commands = bag.add_topic(cmd_topic, &command_type)?;
        let odometry = bag.add_topic(odom_topic, &definitions::ODOMETRY)?;
        Ok(Self {
            bag,
            commands,
            odometry,
        })
    }
}

#[cfg(test)]
#[allow(clippy::expect_used, clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::ros2::msg::{Header, Odometry, Time, Twist, TwistStamped};

    #[test]
    fn a_bag_reads_back_as_ros2_cdr_with_its_log_times() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("episode.mcap");
        let mut e = EpisodeBag::new("/cmd_vel", true, "/odom").expect("bag");
        for k in 0..3u64 {
            let t = 1_000_000_000 + k * 20_000_000;
            let cmd = TwistStamped {
                header: Header {
                    stamp: Time::from_nanos(t),
                    frame_id: String::new(),
                },
                twist: Twist::planar(0.1 * k as f64, 0.0),
            };
            e.bag.record(&mut e.commands, t, &cmd).expect("cmd");
            e.bag
                .record(&mut e.odometry, t, &Odometry::default())
                .expect("odom");
        }
        e.bag.write(&path).expect("written");

        let bytes = std::fs::read(&path).expect("read");
        let mut times = Vec::new();
        for m in mcap::MessageStream::new(&bytes).expect("mcap") {
            let m = m.expect("message");
            assert_eq!(m.channel.message_encoding, "cdr");
            let schema = m.channel.schema.as_ref().expect("schema");
            assert_eq!(schema.encoding, "ros2msg");
            assert_eq!(&m.data[..4], &CDR_LE_HEADER);
            if m.channel.topic == "/cmd_vel" {
                assert_eq!(schema.name, "geometry_msgs/msg/TwistStamped");
                let (cmd, _) =
                    cdr_encoding::from_bytes::<TwistStamped, byteorder::LittleEndian>(&m.data[4..])
                        .expect("cdr");
                assert_eq!(cmd.header.stamp.as_nanos(), m.log_time);
                times.push(m.log_time);
            } else {
                assert_eq!(schema.name, "nav_msgs/msg/Odometry");
            }
        }
        assert_eq!(times, vec![1_000_000_000, 1_020_000_000, 1_040_000_000]);
    }
}
