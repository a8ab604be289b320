//! The options every `ros2` command shares: where the robot is on the ROS graph
//! ([`GraphArgs`]) and how the live loop drives it ([`LoopArgs`]).

use super::limits::{acceleration_limits, AccelLimits, Source};
use crate::failure::Failure;
use crate::ros2::abort::{AbortRules, DEFAULT_ABORT_OSCILLATION, DEFAULT_ABORT_RMS};
use crate::ros2::link::{resolve, CommandType, Topics};
use crate::ros2::live::LoopSettings;
use crate::ros2::safety::CommandLimits;

/// Robots whose topics `--robot` knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RobotProfile {
    /// Clearpath A200 Husky on ROS 2 Jazzy: namespace `/a200_0000`, `cmd_vel`
    /// TwistStamped, odometry `platform/odom`.
    ClearpathA200,
}

impl RobotProfile {
    fn namespace(self) -> &'static str {
        match self {
            RobotProfile::ClearpathA200 => "/a200_0000",
        }
    }

    fn odom_topic(self) -> &'static str {
        match self {
            RobotProfile::ClearpathA200 => "platform/odom",
        }
    }
}

/// Largest DDS domain id a ROS 2 participant can use (its ports must fit in 16 bits).
pub const MAX_DOMAIN_ID: u16 = 232;

/// Where the robot is on the ROS graph.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct GraphArgs {
    /// DDS domain id (default: `ROS_DOMAIN_ID`, else 0).
    #[arg(long, value_name = "N")]
    pub domain_id: Option<u16>,
    /// Namespace of the robot's topics (default `/`, or the `--robot`'s). `ros2 tune`
    /// and `ros2 evaluate` take it once per robot of a fleet (docs/fleet.md).
    #[arg(long, value_name = "NS")]
    pub namespace: Vec<String>,
    /// A known robot: sets namespace, command type and odometry topic.
    #[arg(long, value_enum)]
    pub robot: Option<RobotProfile>,
    /// Command topic, relative to the namespace unless it starts with `/`.
    #[arg(long, value_name = "TOPIC", default_value = "cmd_vel")]
    pub cmd_topic: String,
    /// Odometry topic (default `odom`, or the `--robot`'s).
    #[arg(long, value_name = "TOPIC")]
    pub odom_topic: Option<String>,
    /// Command message type.
    #[arg(long, value_enum, default_value_t = CommandType::TwistStamped)]
    pub cmd_type: CommandType,
}

impl GraphArgs {
    /// The domain and full topic names.
    ///
    /// # Errors
    /// A usage failure for a domain id out of range (`--domain-id` or `ROS_DOMAIN_ID`).
    pub fn topics(&self) -> Result<Topics, Failure> {
        match self.namespace.as_slice() {
            [] => self.topics_in(None),
            [one] => self.topics_in(Some(one)),
            [_, second, ..] => Err(Failure::usage(format!(
                "--namespace {second}: this command serves one robot; give --namespace once"
            ))),
        }
    }

    /// Each robot's namespace and topics, in the order given (one robot without
    /// `--namespace`). Defined in `ros2/fleet.rs`'s terms: a fleet shares the domain.
    ///
    /// # Errors
    /// As [`GraphArgs::topics`], or a namespace given twice.
    ///
    /// `robots` is `--robots NS1,NS2,...`, the same list in one option (clap refuses it
    /// with `--namespace`).
    pub fn fleet_topics(&self, robots: &[String]) -> Result<Vec<(String, Topics)>, Failure> {
        let (flag, list) = if robots.is_empty() {
            ("--namespace", &self.namespace)
        } else {
            ("--robots", &robots.to_vec())
        };
        if list.is_empty() {
            let t = self.topics_in(None)?;
            return Ok(vec![(self.namespace_or_default(None), t)]);
        }
        let mut all: Vec<(String, Topics)> = Vec::new();
        for ns in list {
            if !ns.starts_with('/') {
                return Err(Failure::usage(format!(
                    "{flag} {ns:?}: a namespace must start with /"
                )));
            }
            if all.iter().any(|(n, _)| n == ns) {
                return Err(Failure::usage(format!("{flag} {ns}: given twice")));
            }
            all.push((ns.clone(), self.topics_in(Some(ns))?));
        }
        Ok(all)
    }

    fn namespace_or_default(&self, namespace: Option<&String>) -> String {
        namespace
            .cloned()
            .or_else(|| self.robot.map(|r| r.namespace().to_string()))
            .unwrap_or_else(|| "/".to_string())
    }

    fn topics_in(&self, namespace: Option<&String>) -> Result<Topics, Failure> {
        let domain_id = match self.domain_id {
            Some(d) => d,
            None => match std::env::var("ROS_DOMAIN_ID") {
                Ok(v) if !v.trim().is_empty() => v.trim().parse().map_err(|_| {
                    Failure::usage(format!("ROS_DOMAIN_ID={v:?}: not a domain id (0..=232)"))
                })?,
                _ => 0,
            },
        };
        if domain_id > MAX_DOMAIN_ID {
            return Err(Failure::usage(format!(
                "domain id {domain_id}: must be 0..={MAX_DOMAIN_ID}"
            )));
        }
        let namespace = self.namespace_or_default(namespace);
        if !namespace.starts_with('/') {
            return Err(Failure::usage(format!(
                "--namespace {namespace}: must start with /"
            )));
        }
        let odom = self
            .odom_topic
            .clone()
            .or_else(|| self.robot.map(|r| r.odom_topic().to_string()))
            .unwrap_or_else(|| "odom".to_string());
        Ok(Topics {
            domain_id,
            cmd: resolve(&namespace, &self.cmd_topic),
            odom: resolve(&namespace, &odom),
            cmd_type: self.cmd_type,
        })
    }
}

/// How fast and how hard any `ros2` command may drive the robot: the timing and the
/// command limits, shared by the closed loop ([`LoopArgs`]) and the open-loop step test.
#[derive(Clone, Debug, clap::Args)]
pub struct CommandArgs {
    /// The robot runs in lockstep (`ros2 robot --lockstep`): one period per command,
    /// stamps in simulated time.
    #[arg(long)]
    pub lockstep: bool,
    /// Largest |linear velocity command|, m/s.
    #[arg(long, value_name = "M_S", default_value_t = 1.0)]
    pub max_linear: f32,
    /// Largest |angular velocity command|, rad/s.
    #[arg(long, value_name = "RAD_S", default_value_t = 1.0)]
    pub max_angular: f32,
    /// Largest change of the linear command, m/s² (`inf`: none; default 10, or the
    /// `--robot`'s: 3 for clearpath-a200).
    #[arg(long, value_name = "M_S2")]
    pub max_linear_accel: Option<f32>,
    /// Largest change of the angular command, rad/s² (`inf`: none; default 20, or the
    /// `--robot`'s: 6 for clearpath-a200).
    #[arg(long, value_name = "RAD_S2")]
    pub max_angular_accel: Option<f32>,
}

/// How the live loop drives the robot.
#[derive(Clone, Debug, clap::Args)]
pub struct LoopArgs {
    /// Timing and command limits.
    #[command(flatten)]
    pub command: CommandArgs,
    /// Abort an episode whose error on either channel stays above this for 1 s.
    #[arg(long, value_name = "E", default_value_t = 0.5)]
    pub abort_error: f32,
    /// Abort an episode whose RMS error on either channel over the last second exceeds
    /// this (`inf`: never).
    #[arg(long, value_name = "E", default_value_t = DEFAULT_ABORT_RMS)]
    pub abort_rms: f32,
    /// Abort an episode whose error on either channel oscillates by more than this, peak
    /// to peak, over the last second (`inf`: never).
    #[arg(long, value_name = "P2P", default_value_t = DEFAULT_ABORT_OSCILLATION)]
    pub abort_oscillation: f32,
    /// Stop an episode (zero command; scored unfit) once the odometry pose is more than
    /// this many metres from where the episode started (default: no limit).
    #[arg(long, value_name = "M")]
    pub max_distance: Option<f64>,
}

impl LoopArgs {
    /// The loop's settings on `robot` (`--robot`) for a plant whose `[controller]`
    /// section gives the acceleration limits `plant` (see [`acceleration_limits`]), and
    /// where each acceleration limit came from.
    ///
    /// # Errors
    /// A usage failure naming a bad limit.
    pub fn settings(
        &self,
        robot: Option<RobotProfile>,
        plant: Option<AccelLimits>,
    ) -> Result<(LoopSettings, [Source; 2]), Failure> {
        let c = &self.command;
        let given = (c.max_linear_accel, c.max_angular_accel);
        let (accel, sources) = acceleration_limits(given, robot, plant);
        let limits = CommandLimits {
            max_linear_m_s: c.max_linear,
            max_angular_rad_s: c.max_angular,
            max_linear_accel_m_s2: accel.linear_m_s2,
            max_angular_accel_rad_s2: accel.angular_rad_s2,
        };
        limits.validate().map_err(Failure::usage)?;
        let abort = AbortRules {
            rms: self.abort_rms,
            oscillation: self.abort_oscillation,
            max_distance_m: self.max_distance,
        };
        abort.validate().map_err(Failure::usage)?;
        if !(self.abort_error > 0.0 && self.abort_error.is_finite()) {
            return Err(Failure::usage(format!(
                "--abort-error {}: must be a positive number",
                self.abort_error
            )));
        }
        let settings = LoopSettings {
            lockstep: c.lockstep,
            limits,
            abort_error: self.abort_error,
            abort,
        };
        Ok((settings, sources))
    }
}

#[cfg(test)]
#[allow(clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn the_a200_profile_puts_odometry_under_platform() {
        let args = GraphArgs {
            domain_id: Some(7),
            robot: Some(RobotProfile::ClearpathA200),
            cmd_topic: "cmd_vel".into(),
            ..GraphArgs::default()
        };
        let t = args.topics().expect("valid");
        assert_eq!(t.cmd, "/a200_0000/cmd_vel");
        assert_eq!(t.odom, "/a200_0000/platform/odom");
        assert_eq!(t.cmd_type, CommandType::TwistStamped);
    }

    #[test]
    fn a_domain_id_past_232_is_a_usage_error() {
        let args = GraphArgs {
            domain_id: Some(233),
            cmd_topic: "cmd_vel".into(),
            ..GraphArgs::default()
        };
        let e = args.topics().expect_err("out of range");
        assert_eq!(e.code, 2);
        assert!(e.message.contains("233"), "{}", e.message);
    }
}
