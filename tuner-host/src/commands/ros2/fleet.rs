//! The fleet options of `ros2 tune` and `ros2 evaluate` (docs/fleet.md), and `ros2
//! evaluate` on several robots: the route on each, one line per robot.

use super::end_failure;
use crate::commands::evaluate::{report_text, RouteName};
use crate::evaluation::ScalarKind;
use crate::failure::{print_stdout, Failure};
use crate::ros2::fleet::{ConnectError, Fleet, FleetSettings, Job, NotReady};
use crate::ros2::link::Topics;
use crate::ros2::live::{End, LoopSettings};
use pid_nostd::DualPidConfig;
use plant_model::ControllerSetup;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How a candidate's score is made from several robots (`--fleet`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FleetScore {
    /// Per channel, the mean of the robots' AEs.
    Mean,
    /// Per channel, the worst (largest) of the robots' AEs.
    Worst,
}

/// `--robots NS1,NS2,...`: the robots of a fleet in one option.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct RobotsArg {
    /// The robots' namespaces as one comma-separated list, in order: the same as
    /// `--namespace NS1 --namespace NS2 ...` (docs/fleet.md).
    #[arg(
        long,
        value_name = "NS1,NS2,...",
        value_delimiter = ',',
        num_args = 1,
        conflicts_with = "namespace"
    )]
    pub robots: Vec<String>,
}

/// Options of a run on several robots (`--namespace` given more than once).
#[derive(Clone, Debug, clap::Args)]
pub struct FleetArgs {
    /// Several robots as one list.
    #[command(flatten)]
    pub robots: RobotsArg,
    /// Run candidate i on robot i mod N (the order of `--namespace`), instead of on
    /// whichever robot is free: the same seed on identical lockstep robots gives the
    /// same outputs.
    #[arg(long)]
    pub deterministic: bool,
    /// Run every candidate on every robot, scored by the mean or the worst of their AEs.
    #[arg(long, value_enum, value_name = "SCORE")]
    pub fleet: Option<FleetScore>,
    /// Robot faults (no odometry, never at rest, DDS) after which a robot is dropped
    /// from a run on several robots.
    #[arg(long, value_name = "N", default_value_t = 3,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub max_robot_failures: u32,
}

impl FleetArgs {
    /// `--fleet` and `--deterministic` together mean nothing more than `--fleet`; say so.
    ///
    /// # Errors
    /// A usage failure for both at once.
    pub fn validate(&self) -> Result<(), Failure> {
        if let (Some(_), true) = (self.fleet, self.deterministic) {
            return Err(Failure::usage(
                "--deterministic with --fleet: every candidate already runs on every robot",
            ));
        }
        Ok(())
    }
}

/// Connects the robots, printing the limits line once.
///
/// # Errors
/// A robot's DDS could not start.
pub fn connect(
    robots: Vec<(String, Topics)>,
    settings: LoopSettings,
    setup: ControllerSetup,
    scalar: ScalarKind,
    max_failures: u32,
    stop: &Arc<AtomicBool>,
) -> Result<Fleet, Failure> {
    let fleet = FleetSettings {
        settings,
        setup,
        scalar,
        max_failures: usize::try_from(max_failures).unwrap_or(usize::MAX),
    };
    let several = robots.len() > 1;
    let (fleet, line) = Fleet::connect(robots, &fleet, stop).map_err(|e: ConnectError| {
        let f = not_ready(&e.why, &e.topics);
        if several {
            Failure {
                message: format!("robot {}: {}", e.robot, f.message),
                code: f.code,
            }
        } else {
            f
        }
    })?;
    eprintln!("{line}");
    Ok(fleet)
}

/// The failure of a robot that could not join a run, as an episode ended that way says
/// it (the same words as before the robots were made ready first).
pub fn not_ready(why: &NotReady, topics: &Topics) -> Failure {
    match why {
        NotReady::Dds(message) => Failure::new(message.clone()),
        NotReady::End(end) => {
            end_failure(end, topics).unwrap_or_else(|| Failure::new(format!("not ready: {end:?}")))
        }
    }
}

/// `ros2 evaluate` on several robots at once: `robot=<ns> route=<r> ae_linear=<v>
/// ae_angular=<v>` per robot, in the order given. An aborted or lost robot is named on
/// stderr and makes the exit 1, after the other robots' lines.
///
/// # Errors
/// Ctrl-C, or a robot that did not finish.
pub fn evaluate_many(
    fleet: &mut Fleet,
    config: &DualPidConfig<f32>,
    route: RouteName,
) -> Result<u8, Failure> {
    let jobs = (0..fleet.len())
        .map(|r| Job {
            id: r,
            config: *config,
            route: route.route(),
            record: false,
            target: Some(r),
            pinned: true,
        })
        .collect();
    let outcome = fleet.run(jobs);
    if let Some((End::Interrupted, topics)) = &outcome.fatal {
        if let Some(f) = end_failure(&End::Interrupted, topics) {
            return Err(f);
        }
    }
    let names: Vec<String> = fleet.names().iter().map(|s| s.to_string()).collect();
    let mut text = String::new();
    let mut failed = Vec::new();
    for (r, name) in names.iter().enumerate() {
        let done = outcome.done.iter().find(|d| d.robot == r);
        match done.map(|d| &d.episode) {
            Some(Ok(e)) => match (&e.end, &e.report) {
                (End::Completed, Some(rep)) => {
                    let first = report_text(route, rep);
                    let line = first.lines().next().unwrap_or_default();
                    text.push_str(&format!("robot={name} {line}\n"));
                }
                (End::Aborted(why), _) => failed.push(format!("{name}: aborted ({why})")),
                _ => failed.push(format!("{name}: did not finish")),
            },
            Some(Err(e)) => failed.push(format!("{name}: invalid CONFIG: {e:?}")),
            None => failed.push(format!("{name}: did not finish (dropped)")),
        }
    }
    print_stdout(&text)?;
    if failed.is_empty() {
        Ok(0)
    } else {
        Err(Failure::new(format!(
            "robots that gave no AE: {}; stopped every robot",
            failed.join(", ")
        )))
    }
}
