//! `tuner-host identify`: a robot's log (CSV or ROS 2 bag) to a plant model, SPEC §7.
//!
//! Prints one line per channel (`channel=... model=... fit_percent=...`), then
//! `plant=<preset> config=<PLANT.toml>`; warnings go to stderr as `warning: ...`. A bad log
//! is one line and exit 1, and nothing is written.

use crate::evaluation::plants::{PRESET_LINE_END, PRESET_LINE_START};
use crate::failure::{print_stdout, Failure};
use crate::identify::controller_section::{controller_section, CommandForm};
use crate::identify::csv_log::{CsvOptions, TimeUnit};
use crate::identify::log::{is_bag, Log, Stamps, Topics};
use crate::identify::{self, ModelKind};
use crate::outputs::atomic::{
    create_dir, probe_output_dir, probe_writable_file, write_text, Durability,
};
use crate::outputs::plot;
use clap::Args;
use std::path::{Path, PathBuf};

/// Options of `identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// The log: a CSV file (columns t, command_linear, command_angular, measured_linear,
    /// measured_angular) or a ROS 2 bag (`.mcap`).
    #[arg(long, value_name = "FILE")]
    pub log: PathBuf,
    /// The model to fit: `fopdt` and `sopdt` per channel, `husky` the Husky preset's physics
    /// with motor, mass, friction and delay fitted.
    #[arg(long, value_enum, default_value_t = ModelKind::Fopdt)]
    pub model: ModelKind,
    /// Fraction of the log held out (at its end) to score `fit_percent` on.
    #[arg(long, value_name = "F", default_value_t = 0.3)]
    pub validation: f64,
    /// Where to write the plant parameters (the `--plant-config` file).
    #[arg(long, value_name = "PLANT.toml", default_value = "plant.toml")]
    pub out: PathBuf,
    /// Also draw `identify.svg` beside the `--out` file: measured against simulated, both
    /// channels, the held-out part shaded.
    #[arg(long)]
    pub plot: bool,
    /// What the log's command is: `effort` (motor effort, duty, voltage: the PID output
    /// is the command) or `velocity` (m/s and rad/s, `cmd_vel`: the PID output is added to
    /// it). Written into the `[controller]` section. Required for a CSV; a bag's `cmd_vel`
    /// is `velocity` unless this says otherwise.
    #[arg(long, value_enum, value_name = "FORM")]
    pub command: Option<CommandForm>,
    /// The held-out `fit_percent` under which a channel is refused (exit 1, nothing
    /// written): a model that misses by half the measurement's variation is no base for
    /// gains; a clean step log scores over 90.
    #[arg(long, value_name = "P", default_value_t = crate::identify::gates::DEFAULT_MIN_FIT)]
    pub min_fit: f64,
    /// Write the plant even when a gate refuses it (too little excitation, a fit under
    /// --min-fit, a parameter at its search bound); each refusal becomes a warning.
    #[arg(long)]
    pub force: bool,
    /// A CSV's columns under other names: `t=time,command_linear=cmd_lin,...` (NAME one of
    /// t, command_linear, command_angular, measured_linear, measured_angular).
    #[arg(long, value_name = "NAME=COL,...")]
    pub columns: Option<String>,
    /// The unit of a CSV's `t` when its header cell does not say (`t [ms]` does).
    #[arg(long, value_enum, value_name = "UNIT")]
    pub time_unit: Option<TimeUnit>,
    /// Bag topic of the commands (`geometry_msgs/msg/Twist` or `TwistStamped`).
    #[arg(long, value_name = "TOPIC", default_value = "/cmd_vel")]
    pub command_topic: String,
    /// Bag topic of the measurements (`nav_msgs/msg/Odometry`).
    #[arg(long, value_name = "TOPIC", default_value = "/odom")]
    pub odometry_topic: String,
    /// A bag message's time: `receive`, the bag's log time (SPEC §7; an unstamped `Twist`
    /// has no other), or `header`, its `header.stamp` (both topics must carry one:
    /// `TwistStamped` commands), which a late or jittery link does not shift.
    #[arg(long, value_enum, value_name = "WHEN", default_value_t = Stamps::Receive)]
    pub stamps: Stamps,
    /// Also write a routes file (`--routes`, docs/routes.md) spanning the speeds the log
    /// shows: train at the 5th then the 95th percentile of each measurement, test at
    /// one third then five sixths of that span.
    #[arg(long, value_name = "FILE.toml")]
    pub routes_out: Option<PathBuf>,
    /// The log was taken under a controller: identify by the two-stage method from its
    /// `setpoint_linear` and `setpoint_angular` columns (a CSV's; ignored without this
    /// flag), without the bias an input disturbance puts in an open-loop fit.
    #[arg(long)]
    pub closed_loop: bool,
}

/// Runs `identify`.
///
/// # Errors
/// A bad `--validation` or output path (usage, exit 2), a bad log or a failed fit (exit 1).
pub fn command(args: &IdentifyArgs) -> Result<u8, Failure> {
    if !(args.validation > 0.0 && args.validation < 1.0) {
        return Err(Failure::usage(format!(
            "--validation {}: must be between 0 and 1 (exclusive)",
            args.validation
        )));
    }
    let form = command_form(args)?;
    probe_out(&args.out)?;
    if let Some(routes) = &args.routes_out {
        probe_writable_file(routes).map_err(|e| Failure::usage(format!("--routes-out {e}")))?;
    }
    let log = read_log(args)?;
    let options = identify::Options {
        model: args.model,
        validation: args.validation,
        min_fit: args.min_fit,
    };
    let mut id = identify::identify_with(&log, &options).map_err(Failure::new)?;
    if args.closed_loop {
        // Said by the flag and handled by the two-stage fit.
        id.warnings.retain(|w| !w.contains("closed loop"));
    }
    if let Some(first) = id.refusals.first().filter(|_| !args.force) {
        let more = match id.refusals.len() {
            1 => String::new(),
            n => format!(" (and {} more)", n - 1),
        };
        return Err(Failure::new(format!(
            "--log {}: {first}{more}; nothing written (--force writes it anyway)",
            identify::one_line(args.log.display().to_string())
        )));
    }
    // Everything that can fail before a file is written has: draw first, then write both.
    let svg = if args.plot {
        Some(plot::identify_svg(&log, &id).map_err(Failure::new)?)
    } else {
        None
    };
    for refusal in &id.refusals {
        eprintln!("warning: --force: {refusal}");
    }
    for warning in &id.warnings {
        eprintln!("warning: {warning}");
    }
    write_outputs(args, &id, &log, form, svg.as_deref())?;
    print_stdout(&format!(
        "{}plant={} config={}\n{}",
        identify::lines(&id),
        id.model.name(),
        args.out.display(),
        identify::details(&id)
    ))?;
    Ok(0)
}

/// What the log's command is: `--command`, or `velocity` for a bag's `cmd_vel`.
fn command_form(args: &IdentifyArgs) -> Result<CommandForm, Failure> {
    match (args.command, is_bag(&args.log)) {
        (Some(form), _) => Ok(form),
        (None, true) => Ok(CommandForm::Velocity),
        (None, false) => Err(Failure::usage(format!(
            "--log {}: a CSV log needs --command effort|velocity (is its command column motor effort, or a velocity command in m/s and rad/s?)",
            identify::one_line(args.log.display().to_string())
        ))),
    }
}

/// The log, with the bag's topics and stamps or the CSV's columns and time unit.
fn read_log(args: &IdentifyArgs) -> Result<Log, Failure> {
    let topics = Topics {
        command: args.command_topic.clone(),
        odometry: args.odometry_topic.clone(),
        stamps: args.stamps,
    };
    let csv = CsvOptions {
        columns: args
            .columns
            .as_deref()
            .map(CsvOptions::parse_columns)
            .transpose()
            .map_err(Failure::usage)?
            .unwrap_or_default(),
        time_unit: args.time_unit,
        closed_loop: args.closed_loop,
    };
    if args.closed_loop && is_bag(&args.log) {
        return Err(Failure::usage(format!(
            "--log {}: --closed-loop reads a CSV's setpoint columns; a bag's setpoint topic is not read yet (export the bag to CSV with the setpoints)",
            identify::one_line(args.log.display().to_string())
        )));
    }
    Log::read_with(&args.log, &topics, &csv).map_err(Failure::new)
}

/// Writes the `PLANT.toml` (with the preset line and the `[controller]` section) and the
/// figure beside it.
fn write_outputs(
    args: &IdentifyArgs,
    id: &identify::Identification,
    log: &Log,
    form: CommandForm,
    svg: Option<&str>,
) -> Result<(), Failure> {
    // The file says which preset it belongs to: its keys alone do not (an empty table is
    // every preset's defaults), and another preset refuses them only by an unknown key.
    // `--plant-config` reads the preset back from the first line (plants::read_toml).
    let header = format!(
        "{PRESET_LINE_START}{model}{PRESET_LINE_END}, identified by `tuner-host identify` from\n\
         # {log}. Use: tuner-host --plant {model} --plant-config {out}\n",
        model = id.model.name(),
        log = identify::one_line(args.log.display().to_string()),
        out = identify::one_line(args.out.display().to_string()),
    );
    if let Some(dir) = new_folder(&args.out) {
        create_dir(dir).map_err(Failure::new)?;
    }
    write_text(
        &args.out,
        Durability::Synced,
        &format!(
            "{header}{}{}",
            id.toml,
            controller_section(form, actuator_range(args.model, log))
        ),
    )
    .map_err(Failure::new)?;
    if let Some(svg) = svg {
        let figure = args
            .out
            .parent()
            .map_or_else(|| PathBuf::from("identify.svg"), |d| d.join("identify.svg"));
        write_text(&figure, Durability::Synced, svg).map_err(Failure::new)?;
    }
    if let Some(routes) = &args.routes_out {
        let source = identify::one_line(args.log.display().to_string());
        let text = identify::routes_out::routes_toml(log, &source);
        write_text(routes, Durability::Synced, &text).map_err(Failure::new)?;
    }
    Ok(())
}

/// The folder of `out` when it does not exist yet: made once the fit has succeeded, as
/// `--out` makes its folder elsewhere.
fn new_folder(out: &Path) -> Option<&Path> {
    out.parent()
        .filter(|dir| !dir.as_os_str().is_empty() && !dir.exists())
}

/// Checks, before the fit, that `out` can be written: in its folder, or where its missing
/// folder will be made.
pub(crate) fn probe_out(out: &Path) -> Result<(), Failure> {
    match new_folder(out) {
        Some(dir) => probe_output_dir(dir),
        None => probe_writable_file(out),
    }
    .map_err(|e| Failure::usage(format!("--out {e}")))
}

/// The command range of the `[controller]` section: the Husky model's own effort range
/// (its sides clamp at ±1, whatever the log reached), else the range the log shows.
fn actuator_range(model: ModelKind, log: &Log) -> pid_nostd::Twist<f64> {
    match model {
        ModelKind::Husky => pid_nostd::Twist::new(1.0, 1.0),
        _ => command_range(log),
    }
}

/// The largest |command| on each channel: the range the robot was seen to take.
fn command_range(log: &Log) -> pid_nostd::Twist<f64> {
    let largest = |u: &[f64]| u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    pid_nostd::Twist::new(largest(&log.linear.command), largest(&log.angular.command))
}
