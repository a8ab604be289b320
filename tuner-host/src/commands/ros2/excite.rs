//! `tuner-host ros2 excite`: the step test in one command. It drives the live robot open
//! loop through a step sequence on both channels ([`crate::ros2::excitation`]), records
//! the commands and the odometry as a ROS 2 bag, runs `identify --command velocity` on
//! it (the bag is of `cmd_vel`) and writes the PLANT.toml with its `[controller]`
//! section. identify's gates hold: a refusal is exit 1 and no PLANT.toml (the bag, the
//! measurement, is kept). `ros2 tune --init simc` runs the same step test
//! ([`warm_start`]).
//!
//! Live safety of an open-loop run: the velocity and acceleration limits (`--robot`'s,
//! then the defaults, as every `ros2` command), `--max-distance`, the odometry timeout,
//! and a zero command on every way out (SPEC §8). The error aborts (`--abort-error`,
//! RMS, oscillation) judge a closed loop's error against its setpoint; an open-loop test
//! has neither, so they do not apply and `excite` does not take them.

use super::limits::Source;
use super::{end_failure, interrupt_flag, write_log, CommandArgs, GraphArgs, LoopArgs};
use crate::commands::identify::{self as identify_command, IdentifyArgs};
use crate::commands::tune::DEFAULT_SEED;
use crate::evaluation::plants::{self, PlantName};
use crate::failure::Failure;
use crate::identify::ModelKind;
use crate::outputs::atomic as output;
use crate::ros2::abort::{DEFAULT_ABORT_OSCILLATION, DEFAULT_ABORT_RMS};
use crate::ros2::excitation::{travel_m, Plan};
use crate::ros2::link::Topics;
use crate::ros2::live::{End, LoopSettings, Robot};
use crate::search::space::SearchBox;
use crate::search::warm_start::WarmStart;
use crate::search::{Algorithm, Init};
use pid_nostd::Twist;
use plant_model::{AnyPlant, ChannelLimits, CommandForm};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The default amplitudes, as fractions of the largest commands (`--max-linear`,
/// `--max-angular`): 0.8 m/s and 1.0 rad/s at the defaults. The routes reach 0.7 on
/// both channels, and identify writes the `[controller]` range from the log, so the
/// range must hold the command that reaches 0.7 with room to track: a skid-steer turns
/// at a gain under 1 (0.81 rad/s per rad/s on the physics Husky, whose test route then
/// needs 0.86 rad/s), so the angular test takes the whole range.
pub const AMPLITUDE_OF_MAX: Twist<f32> = Twist {
    linear: 0.8,
    angular: 1.0,
};

/// Default `--seconds`: 60 s, a minute, as the step test of docs/own-robot.md.
pub const DEFAULT_SECONDS: f32 = 60.0;

/// Options of `ros2 excite`.
#[derive(Debug, clap::Args)]
pub struct ExciteArgs {
    /// Where to write the identified plant (the `--plant-config` file).
    #[arg(long, value_name = "PLANT.toml", default_value = "plant.toml")]
    pub out: PathBuf,
    /// Where to keep the step test's bag (default: `--out` with `.mcap`).
    #[arg(long, value_name = "OUT.mcap")]
    pub log: Option<PathBuf>,
    /// The step test itself.
    #[command(flatten)]
    pub test: StepTestArgs,
    /// The model to fit (identify's `--model`).
    #[arg(long, value_enum, default_value_t = ModelKind::Fopdt)]
    pub model: ModelKind,
    /// identify's `--min-fit`: the held-out fit % under which a channel is refused.
    #[arg(long, value_name = "P", default_value_t = crate::identify::gates::DEFAULT_MIN_FIT)]
    pub min_fit: f64,
    /// identify's `--force`: write the plant even when a gate refuses it.
    #[arg(long)]
    pub force: bool,
    /// Where the robot is.
    #[command(flatten)]
    pub graph: GraphArgs,
    /// How to drive it.
    #[command(flatten)]
    pub drive: OpenLoopArgs,
}

/// The step sequence (docs/excite.md).
#[derive(Clone, Debug, clap::Args)]
pub struct StepTestArgs {
    /// Length of the step test, s (a second at rest at each end included).
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SECONDS)]
    pub seconds: f32,
    /// Largest linear step, m/s (default: 0.8 × --max-linear).
    #[arg(long, value_name = "M_S")]
    pub linear: Option<f32>,
    /// Largest angular step, rad/s (default: --max-angular).
    #[arg(long, value_name = "RAD_S")]
    pub angular: Option<f32>,
    /// Shortest hold of a step, s: holds are 1 to 3 times this.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub hold: f32,
    /// Seed of the sequence (levels' order, signs, holds).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
}

/// How the open-loop test drives the robot: the limits of every `ros2` command, without
/// the error aborts of a closed loop.
#[derive(Clone, Debug, clap::Args)]
pub struct OpenLoopArgs {
    /// Timing and command limits, as for the closed loop.
    #[command(flatten)]
    pub command: CommandArgs,
    /// Stop the test (zero command, nothing identified) once the odometry pose is more
    /// than this many metres from where it started (default: no limit).
    #[arg(long, value_name = "M")]
    pub max_distance: Option<f64>,
}

impl OpenLoopArgs {
    /// The loop's settings (the abort rules of a closed loop at their defaults: the
    /// open-loop run does not use them).
    fn settings(&self, graph: &GraphArgs) -> Result<(LoopSettings, [Source; 2]), Failure> {
        let args = LoopArgs {
            command: self.command.clone(),
            abort_error: 0.5,
            abort_rms: DEFAULT_ABORT_RMS,
            abort_oscillation: DEFAULT_ABORT_OSCILLATION,
            max_distance: self.max_distance,
        };
        args.settings(graph.robot, None)
    }
}

impl StepTestArgs {
    /// The plan within `settings`' largest commands.
    ///
    /// # Errors
    /// A usage failure naming a bad value.
    pub fn plan(&self, settings: &LoopSettings) -> Result<Plan, Failure> {
        let l = &settings.limits;
        let mut amplitude = Twist::new(
            AMPLITUDE_OF_MAX.linear * l.max_linear_m_s,
            AMPLITUDE_OF_MAX.angular * l.max_angular_rad_s,
        );
        for (flag, given, max, slot) in [
            (
                "--linear",
                self.linear,
                l.max_linear_m_s,
                &mut amplitude.linear,
            ),
            (
                "--angular",
                self.angular,
                l.max_angular_rad_s,
                &mut amplitude.angular,
            ),
        ] {
            if let Some(v) = given {
                if !(v > 0.0 && v <= max) {
                    return Err(Failure::usage(format!(
                        "{flag} {v}: must be positive and at most the largest command ({max})"
                    )));
                }
                *slot = v;
            }
        }
        if !(self.hold >= 0.1 && self.hold <= 60.0) {
            return Err(Failure::usage(format!(
                "--hold {}: must be 0.1 to 60 s",
                self.hold
            )));
        }
        let plan = Plan {
            seconds: self.seconds,
            amplitude,
            hold_s: self.hold,
            seed: self.seed,
        };
        let min = plan.min_seconds();
        if !(self.seconds >= min && self.seconds <= 3600.0) {
            return Err(Failure::usage(format!(
                "--seconds {}: must be {min} (36 holds and the rests: identify's held-out 30 % needs 3 steps per channel) to 3600",
                self.seconds
            )));
        }
        Ok(plan)
    }
}

/// The one stderr line that starts the test: what it runs, and the safety in force.
fn plan_line(plan: &Plan, commands: &[Twist<f32>], s: &LoopSettings, src: [Source; 2]) -> String {
    let l = &s.limits;
    let distance = s
        .abort
        .max_distance_m
        .map_or_else(|| "none".to_string(), |m| format!("{m} m"));
    format!(
        "excite: {} s open loop, steps up to {} m/s and {} rad/s held {} to {} s, travelling at most {:.2} m along the plan; limits: {} m/s² ({}), {} rad/s² ({}); max distance {distance} (no error aborts: there is no setpoint)",
        plan.seconds,
        plan.amplitude.linear,
        plan.amplitude.angular,
        plan.hold_s,
        3.0 * plan.hold_s,
        travel_m(commands),
        l.max_linear_accel_m_s2,
        src[0].label(),
        l.max_angular_accel_rad_s2,
        src[1].label(),
    )
}

/// Runs `plan` on the robot at `topics` and writes its bag to `bag`.
///
/// # Errors
/// DDS failed, the odometry stopped, the robot went past `--max-distance`, Ctrl-C, or
/// the bag cannot be written.
pub fn run_step_test(
    topics: Topics,
    settings: LoopSettings,
    commands: &[Twist<f32>],
    bag: &Path,
    stop: &AtomicBool,
) -> Result<(), Failure> {
    let mut robot = Robot::connect(topics, settings).map_err(Failure::new)?;
    let mut episode = robot.open_loop(commands, stop);
    if let Some(f) = end_failure(&episode.end, robot.topics()) {
        return Err(f);
    }
    // Completed, or stopped by --max-distance: the measurement is kept either way.
    write_log(&mut episode, Some(bag))?;
    if let End::Aborted(why) = &episode.end {
        return Err(Failure::new(format!(
            "step test stopped: {why}; stopped the robot (zero command), nothing identified; the bag is {}",
            bag.display()
        )));
    }
    if episode.limited > 0 {
        eprintln!(
            "note: {} commands of the step test were held to the velocity or acceleration limits (the bag has them as sent)",
            episode.limited
        );
    }
    Ok(())
}

/// identify on the step test's bag: `--command velocity` (it is `cmd_vel`), its gates.
fn identify_bag(args: &ExciteArgs, bag: &Path, topics: &Topics) -> Result<u8, Failure> {
    identify_command::command(&identify_args(
        bag,
        &args.out,
        topics,
        args.model,
        args.min_fit,
        args.force,
    ))
}

/// identify's options for the step test's bag.
fn identify_args(
    bag: &Path,
    out: &Path,
    topics: &Topics,
    model: ModelKind,
    min_fit: f64,
    force: bool,
) -> IdentifyArgs {
    IdentifyArgs {
        log: bag.to_path_buf(),
        model,
        validation: 0.3,
        out: out.to_path_buf(),
        plot: false,
        command: Some(crate::identify::controller_section::CommandForm::Velocity),
        min_fit,
        force,
        columns: None,
        time_unit: None,
        command_topic: topics.cmd.clone(),
        odometry_topic: topics.odom.clone(),
        // The bag's own log times: the robot's cmd_vel is an unstamped Twist.
        stamps: crate::identify::log::Stamps::Receive,
        routes_out: None,
        closed_loop: false,
    }
}

/// Runs `ros2 excite`.
///
/// # Errors
/// Bad options (usage), a failed run (see [`run_step_test`]), identify's refusal or a bad
/// log (exit 1, no PLANT.toml).
pub fn command(args: &ExciteArgs) -> Result<u8, Failure> {
    let topics = args.graph.topics()?;
    let (settings, sources) = args.drive.settings(&args.graph)?;
    let plan = args.test.plan(&settings)?;
    let bag = args
        .log
        .clone()
        .unwrap_or_else(|| args.out.with_extension("mcap"));
    if bag == args.out {
        return Err(Failure::usage(format!(
            "--log {}: the same file as --out",
            bag.display()
        )));
    }
    output::probe_writable_file(&bag).map_err(|e| Failure::usage(format!("--log {e}")))?;
    identify_command::probe_out(&args.out)?;
    let commands = plan.commands();
    eprintln!("{}", plan_line(&plan, &commands, &settings, sources));
    let stop = interrupt_flag();
    run_step_test(topics.clone(), settings, &commands, &bag, &stop)?;
    eprintln!("excite: bag {} written; identifying", bag.display());
    identify_bag(args, &bag, &topics)
}

/// `ros2 tune --init simc`: the step test on the robot at `topics` (the plan of
/// `test` within `settings`), identified as `fopdt` into `dir/excite-plant.toml` (bag
/// `dir/excite.mcap`), and the search's warm start around the SIMC gains of that plant,
/// as offline `tune --init simc` computes them on a plant ([`WarmStart::simc`]). The
/// step test counts against the budget as the episodes of the training route it lasts
/// as long as (rounded up): a 60 s test is 10 of the paper's 6 s episodes (whatever
/// `--routes` says).
///
/// # Errors
/// As [`command`]; also a budget the step test would use up.
pub fn warm_start(
    topics: Topics,
    settings: LoopSettings,
    test: &StepTestArgs,
    dir: &Path,
    budget: u64,
    stop: &AtomicBool,
) -> Result<WarmStart, Failure> {
    let plan = test.plan(&settings)?;
    let commands = plan.commands();
    // The paper's training route (6 s), whatever --routes says: a fixed, documented rate.
    let route = plant_model::Route::train().len().max(1);
    let episodes = commands.len().div_ceil(route);
    if u64::try_from(episodes).unwrap_or(u64::MAX) >= budget {
        return Err(Failure::usage(format!(
            "--budget {budget}: --init simc's step test ({} s) counts as {episodes} episodes; give a larger --budget",
            plan.seconds
        )));
    }
    output::create_dir(dir).map_err(Failure::new)?;
    let (bag, plant_toml) = (dir.join("excite.mcap"), dir.join("excite-plant.toml"));
    eprintln!(
        "--init simc: the step test on the robot first ({episodes} of the {budget} episodes)"
    );
    run_step_test(topics.clone(), settings, &commands, &bag, stop)?;
    let args = identify_args(
        &bag,
        &plant_toml,
        &topics,
        ModelKind::Fopdt,
        crate::identify::gates::DEFAULT_MIN_FIT,
        false,
    );
    identify_command::command(&args)?;
    let plant = rule_plant(plants::load(PlantName::Fopdt, Some(&plant_toml))?)?;
    let warm = WarmStart::simc(&plant, &SearchBox::default())
        .map_err(|e| Failure::new(format!("--init simc on {}: {e}", plant_toml.display())))?;
    Ok(WarmStart {
        experiments: episodes,
        ..warm
    })
}

/// The plant the SIMC rule's step experiment runs on: the identified one, in velocity
/// form without its output range. With the range (the largest command of the step test),
/// the rule's step of the PID output ramps the accumulated command into the limit, the
/// response settles, and the rule reads a self-regulating plant and gives the positional
/// PID's gains, which are unstable in velocity form (measured: every one of 190
/// candidates around them aborted on the physics Husky). Without it the step ramps on,
/// and the rule reads the integrating plant the PID output really drives, as it does on
/// `morse-like` (whose accumulator is unlimited).
///
/// # Errors
/// The plant refuses the setup (it cannot: the range is the only change).
fn rule_plant(plant: AnyPlant) -> Result<AnyPlant, Failure> {
    let mut setup = plant.controller_setup();
    if setup.command != CommandForm::Velocity {
        return Ok(plant);
    }
    setup.linear = ChannelLimits::symmetric(f32::INFINITY);
    setup.angular = ChannelLimits::symmetric(f32::INFINITY);
    plant
        .with_controller(setup)
        .map_err(|e| Failure::new(format!("--init simc: {e}")))
}

/// `ros2 tune --init`: with `simc`, the step test on the first robot of `robots` (the
/// default plan within `settings`, seeded by `--seed`) and its warm start, the bag and
/// PLANT.toml kept in `out`; `None` otherwise.
///
/// # Errors
/// As [`warm_start`]; `--init simc` with an algorithm that takes no warm start (before
/// the robot moves).
#[allow(clippy::too_many_arguments)]
pub fn init_for_tune(
    init: Option<Init>,
    algorithm: Algorithm,
    robots: &[(String, Topics)],
    settings: LoopSettings,
    seed: u64,
    out: &Path,
    budget: u64,
    stop: &AtomicBool,
) -> Result<Option<WarmStart>, Failure> {
    if init != Some(Init::Simc) {
        return Ok(None);
    }
    if !algorithm.takes_init() {
        return Err(Failure::usage(format!(
            "--init applies to --algorithm ep-plus, ga and pso, not {}",
            algorithm.name()
        )));
    }
    let Some((_, topics)) = robots.first() else {
        return Err(Failure::usage("no robot given"));
    };
    let test = StepTestArgs {
        seconds: DEFAULT_SECONDS,
        linear: None,
        angular: None,
        hold: 1.0,
        seed,
    };
    warm_start(topics.clone(), settings, &test, out, budget, stop).map(Some)
}
