//! The DDS side: a ROS 2 participant on a domain, the command and odometry topics with the
//! QoS of SPEC §8 (reliable, keep last 10), and waiting for a message with a deadline.
//!
//! The node runs no `ros2-client` spinner: it would subscribe `/clock` as
//! `builtin_interfaces/Time`, while a simulator publishes `rosgraph_msgs/msg/Clock` there
//! (and so does `ros2 robot --lockstep`). Publishing and subscribing need no spinner; the
//! node is then absent from `ros2 node list`, its topics are not.

use super::msg::{Time, Twist, TwistStamped};
use ros2_client::rustdds::mio::{Poll, PollOpt, Ready, Token};
use ros2_client::rustdds::RTPSEntity as _;
use ros2_client::rustdds::{
    no_key, policy, DomainParticipantStatusEvent, DomainParticipantStatusListener, QosPolicies,
    QosPolicyBuilder, StatusEvented, GUID,
};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher,
    Subscription,
};
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// The command message type (`--cmd-type`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum CommandType {
    /// `geometry_msgs/msg/TwistStamped` (ROS 2 Jazzy's default for `cmd_vel`).
    #[default]
    TwistStamped,
    /// `geometry_msgs/msg/Twist`.
    Twist,
}

/// Where the robot is on the ROS graph.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topics {
    /// DDS domain (`ROS_DOMAIN_ID`).
    pub domain_id: u16,
    /// Full name of the command topic, e.g. `/cmd_vel`.
    pub cmd: String,
    /// Full name of the odometry topic, e.g. `/odom`.
    pub odom: String,
    /// Message type of the commands.
    pub cmd_type: CommandType,
}

/// `topic` resolved in `namespace` as ROS does: an absolute name stays, a relative one is
/// put under the namespace.
pub fn resolve(namespace: &str, topic: &str) -> String {
    if topic.starts_with('/') {
        topic.to_string()
    } else {
        let ns = namespace.trim_end_matches('/');
        format!("{ns}/{topic}")
    }
}

/// The QoS of every topic here: reliable, keep last 10, volatile.
pub fn qos() -> QosPolicies {
    QosPolicyBuilder::new()
        .history(policy::History::KeepLast { depth: 10 })
        .reliability(policy::Reliability::Reliable {
            max_blocking_time: ros2_client::rustdds::Duration::from_millis(100),
        })
        .durability(policy::Durability::Volatile)
        .build()
}

/// Wall-clock time, ns since the UNIX epoch (ROS time without simulation).
pub fn wall_time_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

/// A participant with one node on the robot's domain.
pub struct Participant {
    // Dropping the context shuts DDS down; it must outlive the node's endpoints.
    _context: Context,
    node: Node,
    /// DDS discovery events: which remote readers matched our writers. Read here, as
    /// there is no spinner to read them.
    status: DomainParticipantStatusListener,
    /// Remote readers matched to each of our writers.
    matched: BTreeMap<GUID, BTreeSet<GUID>>,
    /// The DDS publisher of writers made without `ros2-client`.
    dds_publisher: ros2_client::rustdds::Publisher,
}

impl std::fmt::Debug for Participant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Participant").finish_non_exhaustive()
    }
}

impl Participant {
    /// Joins `domain_id` as node `node_name`.
    ///
    /// # Errors
    /// DDS could not start (e.g. no usable network interface).
    pub fn join(domain_id: u16, node_name: &str) -> Result<Self, String> {
        let context = Context::with_options(ContextOptions::new().domain_id(domain_id))
            .map_err(|e| format!("cannot join ROS 2 domain {domain_id}: {e:?}"))?;
        let name = NodeName::new("/", node_name).map_err(|e| format!("node name: {e}"))?;
        let node = context
            .new_node(name, NodeOptions::new().enable_rosout(false))
            .map_err(|e| format!("cannot create node {node_name}: {e:?}"))?;
        let status = context.domain_participant().status_listener();
        let dds_publisher = context
            .domain_participant()
            .create_publisher(&qos())
            .map_err(|e| format!("DDS publisher: {e:?}"))?;
        Ok(Self {
            _context: context,
            node,
            status,
            matched: BTreeMap::new(),
            dds_publisher,
        })
    }

    /// How many remote readers are matched to our writer `writer` now.
    pub fn matched_readers(&mut self, writer: GUID) -> usize {
        while let Some(event) = self.status.try_recv_status() {
            match event {
                DomainParticipantStatusEvent::RemoteReaderMatched {
                    local_writer,
                    remote_reader,
                } => {
                    self.matched
                        .entry(local_writer)
                        .or_default()
                        .insert(remote_reader);
                }
                DomainParticipantStatusEvent::ReaderLost { guid, .. } => {
                    for readers in self.matched.values_mut() {
                        readers.remove(&guid);
                    }
                }
                _ => {}
            }
        }
        self.matched.get(&writer).map_or(0, BTreeSet::len)
    }

    fn topic(
        &mut self,
        full_name: &str,
        package: &str,
        type_name: &str,
    ) -> Result<ros2_client::rustdds::Topic, String> {
        let name = Name::parse(full_name).map_err(|e| format!("topic {full_name}: {e}"))?;
        self.node
            .create_topic(&name, MessageTypeName::new(package, type_name), &qos())
            .map_err(|e| format!("topic {full_name}: {e:?}"))
    }

    /// A publisher of `M` (`package/msg/type_name`) on `full_name`.
    ///
    /// # Errors
    /// The name is not a valid ROS name, or DDS refused the topic.
    pub fn publisher<M: serde::Serialize>(
        &mut self,
        full_name: &str,
        package: &str,
        type_name: &str,
    ) -> Result<Publisher<M>, String> {
        let topic = self.topic(full_name, package, type_name)?;
        self.node
            .create_publisher(&topic, None)
            .map_err(|e| format!("publisher on {full_name}: {e:?}"))
    }

    /// A subscription to `M` (`package/msg/type_name`) on `full_name`.
    ///
    /// # Errors
    /// The name is not a valid ROS name, or DDS refused the topic.
    pub fn subscription<M: DeserializeOwned + 'static>(
        &mut self,
        full_name: &str,
        package: &str,
        type_name: &str,
    ) -> Result<Subscription<M>, String> {
        let topic = self.topic(full_name, package, type_name)?;
        self.node
            .create_subscription(&topic, None)
            .map_err(|e| format!("subscription to {full_name}: {e:?}"))
    }
}

/// A velocity command writer in either message type. A plain DDS writer rather than
/// `ros2_client::Publisher`, for [`CommandPublisher::acknowledged`]: the one way to know
/// that the robot hears us, not only that we see its subscription.
pub enum CommandPublisher {
    /// `TwistStamped`.
    Stamped(no_key::DataWriterCdr<TwistStamped>),
    /// `Twist`.
    Plain(no_key::DataWriterCdr<Twist>),
}

impl CommandPublisher {
    /// A writer of `topics.cmd` in `topics.cmd_type`.
    ///
    /// # Errors
    /// As [`Participant::publisher`].
    pub fn new(participant: &mut Participant, topics: &Topics) -> Result<Self, String> {
        let cmd = &topics.cmd;
        let bad = |e| format!("publisher on {cmd}: {e:?}");
        Ok(match topics.cmd_type {
            CommandType::TwistStamped => {
                let topic = participant.topic(cmd, "geometry_msgs", "TwistStamped")?;
                Self::Stamped(
                    participant
                        .dds_publisher
                        .create_datawriter_no_key_cdr(&topic, None)
                        .map_err(bad)?,
                )
            }
            CommandType::Twist => {
                let topic = participant.topic(cmd, "geometry_msgs", "Twist")?;
                Self::Plain(
                    participant
                        .dds_publisher
                        .create_datawriter_no_key_cdr(&topic, None)
                        .map_err(bad)?,
                )
            }
        })
    }

    /// The DDS writer's id.
    pub fn guid(&self) -> GUID {
        match self {
            Self::Stamped(w) => w.guid(),
            Self::Plain(w) => w.guid(),
        }
    }

    /// Every matched reader has acknowledged every command written so far (also `true`
    /// when no reader is matched: ask [`Participant::matched_readers`] first).
    pub fn acknowledged(&self) -> bool {
        self.flush(Duration::ZERO)
    }

    /// Waits at most `max_wait` for every matched reader to acknowledge every command
    /// written so far; `true` if they did.
    pub fn flush(&self, max_wait: Duration) -> bool {
        match self {
            Self::Stamped(w) => w.wait_for_acknowledgments(max_wait),
            Self::Plain(w) => w.wait_for_acknowledgments(max_wait),
        }
        .unwrap_or(false)
    }

    /// Publishes `twist` stamped `stamp` (the stamp is dropped for `Twist`).
    ///
    /// # Errors
    /// DDS could not write the sample.
    pub fn publish(&self, stamp: Time, twist: Twist) -> Result<(), String> {
        let now = Some(ros2_client::rustdds::Timestamp::now());
        let result = match self {
            Self::Stamped(w) => w
                .write(stamped(stamp, twist), now)
                .map_err(|e| format!("{e:?}")),
            Self::Plain(w) => w.write(twist, now).map_err(|e| format!("{e:?}")),
        };
        result.map_err(|e| format!("cannot publish a command: {e}"))
    }
}

/// `twist` as a `TwistStamped` with `stamp` and an empty frame (the robot's base frame,
/// as `teleop_twist_keyboard` sends it).
pub fn stamped(stamp: Time, twist: Twist) -> TwistStamped {
    TwistStamped {
        header: super::msg::Header {
            stamp,
            frame_id: String::new(),
        },
        twist,
    }
}

/// Velocity commands received, in either message type.
pub enum CommandSubscription {
    /// `TwistStamped`.
    Stamped(Subscription<TwistStamped>),
    /// `Twist`.
    Plain(Subscription<Twist>),
}

impl CommandSubscription {
    /// A subscription to `topics.cmd` in `topics.cmd_type`.
    ///
    /// # Errors
    /// As [`Participant::subscription`].
    pub fn new(participant: &mut Participant, topics: &Topics) -> Result<Self, String> {
        Ok(match topics.cmd_type {
            CommandType::TwistStamped => Self::Stamped(participant.subscription(
                &topics.cmd,
                "geometry_msgs",
                "TwistStamped",
            )?),
            CommandType::Twist => {
                Self::Plain(participant.subscription(&topics.cmd, "geometry_msgs", "Twist")?)
            }
        })
    }

    /// The next command received, with its stamp (`None` for `Twist`); `Ok(None)` if
    /// there is none.
    ///
    /// # Errors
    /// A sample could not be read or deserialized.
    pub fn take(&self) -> Result<Option<(Option<Time>, Twist)>, String> {
        let bad = |e| format!("cannot read a command: {e:?}");
        Ok(match self {
            Self::Stamped(s) => s
                .take()
                .map_err(bad)?
                .map(|(m, _)| (Some(m.header.stamp), m.twist)),
            Self::Plain(s) => s.take().map_err(bad)?.map(|(m, _)| (None, m)),
        })
    }

    /// Registers the subscription with `poll` (edge-triggered, readable).
    pub(super) fn register(&self, poll: &Poll, token: Token) -> std::io::Result<()> {
        match self {
            Self::Stamped(s) => poll.register(s, token, Ready::readable(), PollOpt::edge()),
            Self::Plain(s) => poll.register(s, token, Ready::readable(), PollOpt::edge()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::resolve;

    #[test]
    fn relative_topics_go_under_the_namespace_absolute_ones_stay() {
        assert_eq!(resolve("/", "cmd_vel"), "/cmd_vel");
        assert_eq!(
            resolve("/a200_0000", "platform/odom"),
            "/a200_0000/platform/odom"
        );
        assert_eq!(resolve("/a200_0000/", "cmd_vel"), "/a200_0000/cmd_vel");
        assert_eq!(resolve("/a200_0000", "/odom"), "/odom");
    }
}
