//! A ROS 2 bag (MCAP, chunks uncompressed, zstd or lz4): commands as
//! `geometry_msgs/msg/Twist` or `TwistStamped`, measurements as `nav_msgs/msg/Odometry`
//! (`twist.twist.linear.x`, `twist.twist.angular.z`), each at its log time.

use super::log::{RawLog, Stamps, Topics};
use super::messages::{self, type_name, Odometry, Twist, TwistStamped};
use super::resample::Timed;
use super::IdentifyError;
use std::collections::BTreeMap;
use std::path::Path;

/// The most a chunk may claim to hold uncompressed: 256 times its compressed size plus
/// 1 MiB (zstd and lz4 on bag messages compress about 3-10×), and never over 1 GiB.
fn chunk_size_limit(compressed: usize) -> u64 {
    (compressed as u64)
        .saturating_mul(256)
        .saturating_add(1 << 20)
        .min(1 << 30)
}

/// Refuses a chunk whose header claims an impossible uncompressed size, before the mcap
/// crate reserves that size to decompress it (a corrupt header of 6.5·10¹⁸ bytes aborted
/// the process, found by fuzzing): the records are scanned without decompressing.
fn check_chunk_sizes(bytes: &[u8]) -> Result<(), String> {
    let records =
        mcap::read::LinearReader::new(bytes).map_err(|e| format!("not an MCAP file: {e}"))?;
    for record in records {
        let record = record.map_err(|e| format!("corrupt MCAP: {e}"))?;
        if let mcap::records::Record::Chunk { header, data } = record {
            if header.uncompressed_size > chunk_size_limit(data.len()) {
                return Err(format!(
                    "corrupt MCAP: a chunk of {} bytes claims {} bytes uncompressed",
                    data.len(),
                    header.uncompressed_size
                ));
            }
        }
    }
    Ok(())
}

/// Refuses a record inside a compressed chunk whose length field is larger than anything
/// the file can hold, before the mcap crate's message stream (which sets no limit on them)
/// reserves that length to decompress into (a record of 6.0·10¹⁸ bytes in a zstd chunk
/// aborted the process, found by fuzzing). The records are read once through the crate's
/// sans-I/O reader with a record length limit: what a chunk of this file can hold
/// uncompressed ([`chunk_size_limit`] of the whole file).
fn check_record_lengths(bytes: &[u8]) -> Result<(), String> {
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let limit = usize::try_from(chunk_size_limit(bytes.len())).unwrap_or(usize::MAX);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_record_length_limit(limit),
    );
    let mut rest = bytes;
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| format!("corrupt MCAP: {e}"))? {
            LinearReadEvent::ReadRequest(need) => {
                let (now, later) = rest.split_at(need.min(rest.len()));
                reader.insert(now.len()).copy_from_slice(now);
                reader.notify_read(now.len());
                rest = later;
            }
            LinearReadEvent::Record { .. } => {}
        }
    }
    Ok(())
}

/// Reads the two topics of the bag at `path`.
///
/// # Errors
/// The file is not a readable MCAP file; a topic has no messages (the message names the
/// topics the bag has, with their types) or another type; a message does not decode or
/// holds a non-finite velocity.
pub fn read(path: &Path, topics: &Topics) -> Result<RawLog, IdentifyError> {
    let in_file = |e: IdentifyError| e.in_file(path);
    let bytes = std::fs::read(path)
        .map_err(|e| in_file(IdentifyError::new(format!("cannot read: {e}"))))?;
    check_chunk_sizes(&bytes)
        .and_then(|()| check_record_lengths(&bytes))
        .map_err(|e| in_file(IdentifyError::new(e)))?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| in_file(IdentifyError::new(format!("not an MCAP file: {e}"))))?;
    // Every topic seen, with its type, for the error that names them.
    let mut seen: BTreeMap<String, String> = BTreeMap::new();
    let mut commands: Vec<(u64, Twist)> = Vec::new();
    let mut measurements: Vec<(u64, Twist)> = Vec::new();
    for message in stream {
        let message =
            message.map_err(|e| in_file(IdentifyError::new(format!("corrupt MCAP: {e}"))))?;
        let topic = &message.channel.topic;
        let schema = message
            .channel
            .schema
            .as_ref()
            .map_or_else(String::new, |s| s.name.clone());
        seen.entry(topic.clone()).or_insert_with(|| schema.clone());
        let bad_type = |expected: &str| {
            in_file(IdentifyError::new(format!(
                "topic `{topic}` has type `{schema}`, expected {expected}"
            )))
        };
        let undecodable = |e: messages::DecodeError| {
            in_file(IdentifyError::new(format!(
                "a `{schema}` message on `{topic}` at log time {} ns does not decode: {e}",
                message.log_time
            )))
        };
        if *topic == topics.command {
            if message.channel.message_encoding != "cdr" {
                return Err(bad_type("CDR-encoded messages"));
            }
            let twist = match schema.as_str() {
                type_name::TWIST if topics.stamps == Stamps::Header => {
                    return Err(in_file(IdentifyError::new(format!(
                        "--stamps header: the command topic `{topic}` is `{}`, which has no header; record `{}` commands or use --stamps receive",
                        type_name::TWIST,
                        type_name::TWIST_STAMPED
                    ))))
                }
                type_name::TWIST => messages::decode::<Twist>(&message.data)
                    .map(|m| (Some(message.log_time), m)),
                type_name::TWIST_STAMPED => messages::decode::<TwistStamped>(&message.data)
                    .map(|m| (stamp_of(topics.stamps, message.log_time, &m.header), m.twist)),
                _ => {
                    return Err(bad_type(&format!(
                        "`{}` or `{}`",
                        type_name::TWIST,
                        type_name::TWIST_STAMPED
                    )))
                }
            }
            .map_err(undecodable)?;
            commands.push((checked_stamp(twist.0, topic).map_err(in_file)?, twist.1));
        } else if *topic == topics.odometry {
            if schema != type_name::ODOMETRY || message.channel.message_encoding != "cdr" {
                return Err(bad_type(&format!("CDR `{}`", type_name::ODOMETRY)));
            }
            let odom = messages::decode::<Odometry>(&message.data).map_err(undecodable)?;
            let t = stamp_of(topics.stamps, message.log_time, &odom.header);
            measurements.push((checked_stamp(t, topic).map_err(in_file)?, odom.twist.twist));
        }
    }
    let have = || {
        if seen.is_empty() {
            "the bag has no messages at all".to_string()
        } else {
            let list: Vec<String> = seen.iter().map(|(t, s)| format!("{t} [{s}]")).collect();
            format!("the bag has: {}", list.join(", "))
        }
    };
    for (what, topic, series) in [
        ("command", &topics.command, &commands),
        ("odometry", &topics.odometry, &measurements),
    ] {
        if series.is_empty() {
            return Err(in_file(IdentifyError::new(format!(
                "no messages on the {what} topic `{topic}` ({})",
                have()
            ))));
        }
    }
    let t0 = commands
        .iter()
        .chain(&measurements)
        .map(|(t, _)| *t)
        .min()
        .unwrap_or(0);
    let commands = timed(commands, t0, &topics.command).map_err(in_file)?;
    let measurements = timed(measurements, t0, &topics.odometry).map_err(in_file)?;
    Ok(RawLog {
        commands,
        measurements,
    })
}

/// The time of a message: its log time, or its `header.stamp` in ns (`None` for a
/// stamp before 1970, which no clock a robot runs on gives).
fn stamp_of(stamps: Stamps, log_time: u64, header: &messages::Header) -> Option<u64> {
    match stamps {
        Stamps::Receive => Some(log_time),
        Stamps::Header => u64::try_from(header.stamp.sec)
            .ok()
            .map(|s| s * 1_000_000_000 + u64::from(header.stamp.nanosec)),
    }
}

fn checked_stamp(t: Option<u64>, topic: &str) -> Result<u64, IdentifyError> {
    t.ok_or_else(|| {
        IdentifyError::new(format!(
            "--stamps header: a message on `{topic}` has a negative header.stamp.sec"
        ))
    })
}

/// Sorted by log time, in s from `t0`; of messages with the same log time the last
/// recorded wins (a bag's log times are not unique).
fn timed(mut series: Vec<(u64, Twist)>, t0: u64, topic: &str) -> Result<Vec<Timed>, IdentifyError> {
    series.sort_by_key(|(t, _)| *t); // stable: equal times keep their recorded order
    let mut out: Vec<Timed> = Vec::with_capacity(series.len());
    for (t, twist) in series {
        let value = pid_nostd::Twist::new(twist.linear.x, twist.angular.z);
        if !(value.linear.is_finite() && value.angular.is_finite()) {
            return Err(IdentifyError::new(format!(
                "a message on `{topic}` at log time {t} ns has a non-finite velocity ({}, {})",
                value.linear, value.angular
            )));
        }
        let t_s = (t - t0) as f64 * 1e-9;
        match out.last_mut() {
            Some(last) if last.t_s == t_s => last.value = value,
            _ => out.push(Timed { t_s, value }),
        }
    }
    Ok(out)
}
