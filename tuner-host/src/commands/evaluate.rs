//! `tuner-host evaluate`: read an emitted gains file back, run it on a route from rest and
//! print its AE (first line, the format of the file's header), its margins and its
//! commands' saturation per channel, and its step metrics.

use crate::evaluation::fitness::fitness_of;
use crate::evaluation::plants::{self, PlantName};
use crate::evaluation::{ClosedLoop, ScalarKind};
use crate::failure::{print_stdout, Failure};
use crate::genome::Channel;
use crate::outputs::atomic as output;
use crate::outputs::{emit, run_files};
use crate::verdict::saturation::Saturation;
use clap::Args;
use plant_model::Route;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Which route to evaluate on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RouteName {
    /// The paper's training route (-0.3 → 0.3).
    Train,
    /// The paper's test route (0.1 → 0.7).
    Test,
}

impl RouteName {
    /// The route itself.
    pub fn route(self) -> Route {
        match self {
            RouteName::Train => crate::routes::train(),
            RouteName::Test => crate::routes::test(),
        }
    }

    /// The name printed in `route=<name>`.
    pub fn name(self) -> &'static str {
        match self {
            RouteName::Train => "train",
            RouteName::Test => "test",
        }
    }
}

/// Options of `evaluate`.
#[derive(Debug, Args)]
pub struct EvaluateArgs {
    /// A gains file written by `tuner-host --emit`.
    #[arg(long, value_name = "FILE")]
    pub gains: PathBuf,
    /// Route to run.
    #[arg(long, value_enum, default_value_t = RouteName::Train)]
    pub route: RouteName,
    /// Plant preset (default: the file's PLANT, with the file's PLANT_PARAMS if it has them).
    #[arg(long, value_enum)]
    pub plant: Option<PlantName>,
    /// TOML file with the preset's parameters (instead of the file's PLANT_PARAMS).
    #[arg(long, value_name = "FILE.toml")]
    pub plant_config: Option<PathBuf>,
    /// Number type of the controller (default: the file's, which reproduces its AE).
    #[arg(long, value_enum)]
    pub scalar: Option<ScalarKind>,
    /// Also write the step response as CSV.
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
}

/// Runs `evaluate`.
///
/// # Errors
/// The file cannot be read or is not an emitted gains file, the plant is unknown or its
/// parameters are invalid, or an output cannot be written.
pub fn command(args: &EvaluateArgs) -> Result<u8, Failure> {
    let text = std::fs::read_to_string(&args.gains)
        .map_err(|e| Failure::new(format!("--gains {}: {e}", args.gains.display())))?;
    let file = emit::Form::of(&args.gains)
        .parse(&text)
        .map_err(|e| Failure::new(format!("--gains {}: {e}", args.gains.display())))?;
    // The file's own routes, if it has them, are what `--route train|test` names.
    let routes = file
        .tuned_routes()
        .map_err(|e| Failure::new(format!("--gains {}: {e}", args.gains.display())))?;
    crate::routes::install(routes);
    let plant_name = match args.plant {
        Some(p) => p,
        None => PlantName::from_name(&file.plant).ok_or_else(|| {
            Failure::new(format!(
                "--gains {}: unknown PLANT {:?}",
                args.gains.display(),
                file.plant
            ))
        })?,
    };
    if let Some(path) = &args.csv {
        output::probe_writable_file(path).map_err(|e| Failure::usage(format!("--csv {e}")))?;
    }
    // The file's own plant (its PLANT_PARAMS) unless another plant or parameters are asked.
    let plant = if !file.plant_params.is_empty()
        && args.plant_config.is_none()
        && plant_name.name() == file.plant
    {
        file.tuned_plant()
            .map_err(|e| Failure::new(format!("--gains {}: {e}", args.gains.display())))?
    } else {
        plants::load(plant_name, args.plant_config.as_deref())?
    };
    let scalar = args.scalar.unwrap_or(file.scalar);
    let margins = crate::margins::lines(&plant, &file.config).map_err(Failure::new)?;
    let unstable = crate::verdict::margins::unstable_verdict(
        &plant,
        &file.config,
        &retune_command(plant_name, args.plant_config.as_deref()),
    );
    let closed_loop = ClosedLoop::new(plant, scalar);
    let route = args.route.route();
    let (report, samples) = closed_loop
        .step_response(&file.config, &route)
        .map_err(|e| {
            Failure::new(format!(
                "--gains {}: invalid CONFIG: {e}",
                args.gains.display()
            ))
        })?;
    // Beside the margins, whether they apply: the commands' peaks and time at a limit.
    let saturation = Saturation::of_episode(
        closed_loop.plant(),
        &file.config,
        args.route.name(),
        &samples,
    )
    .map(|s| format!("{}\n", s.line()))
    .concat();
    let text = with_margins(
        &report_text(args.route, &report),
        &format!("{margins}{saturation}"),
    );
    let own =
        args.plant_config.is_none() && plant_name.name() == file.plant && scalar == file.scalar;
    if own {
        note_stale_header(args, &file, &report);
    }
    if let Some(path) = &args.csv {
        run_files::write_step_csv(path, output::Durability::Synced, &samples)
            .map_err(Failure::new)?;
    }
    print_stdout(&text)?;
    if let Some(line) = unstable {
        print_stdout(&format!("{line}\n"))?;
    }
    Ok(0)
}

/// The tuning command an unstable loop's `try:` suggests: the plant evaluated on, under
/// the Ms bound the verdict recommends.
fn retune_command(plant: PlantName, config: Option<&std::path::Path>) -> String {
    match config {
        Some(c) => format!(
            "tuner-host --algorithm ep-plus --plant {} --plant-config {}",
            plant.name(),
            c.display()
        ),
        None => format!("tuner-host --algorithm ep-plus --plant {}", plant.name()),
    }
}

/// On the file's own plant and number type its header's AE line for this route is what
/// these gains score; a difference means values edited by hand (the reader takes any
/// value in the emitted form) or another tuner version: a note says the header is stale.
fn note_stale_header(
    args: &EvaluateArgs,
    file: &emit::GainsFile,
    report: &plant_model::EpisodeReport,
) {
    let (said, header) = match args.route {
        RouteName::Train => (file.ae_train, "AE train"),
        RouteName::Test => (file.ae_test, "AE test"),
    };
    let got = fitness_of(report);
    if got.linear.to_bits() != said.linear.to_bits()
        || got.angular.to_bits() != said.angular.to_bits()
    {
        eprintln!(
            "note: --gains {}: its `// {header}:` line says linear={:?} angular={:?}, these gains score the line below here (values edited by hand, or another tuner version): the header is stale",
            args.gains.display(),
            said.linear,
            said.angular
        );
    }
}

/// `text` with the `margins` and `saturation` lines after its first line (the AE line stays first).
fn with_margins(text: &str, margins: &str) -> String {
    let split = text.find('\n').map_or(text.len(), |i| i + 1);
    let (first, rest) = text.split_at(split);
    format!("{first}{margins}{rest}")
}

/// What `evaluate` prints for `report` on `route`: the line
/// `route=<name> ae_linear=<v> ae_angular=<v>` (the format of a gains file's header), then
/// per channel the other integral metrics and each step's overshoot, rise and settling
/// time and steady-state error. `ros2 evaluate` prints the same for a live episode.
pub fn report_text(route: RouteName, report: &plant_model::EpisodeReport) -> String {
    let fit = fitness_of(report);
    let mut text = String::new();
    let _ = writeln!(
        text,
        "route={} ae_linear={:?} ae_angular={:?}",
        route.name(),
        fit.linear,
        fit.angular
    );
    for (channel, m) in [
        (Channel::Linear, &report.linear),
        (Channel::Angular, &report.angular),
    ] {
        let _ = writeln!(
            text,
            "{}: iae={:?} ise={:?} mse={:?} itae={:?}",
            channel.name(),
            m.iae,
            m.ise,
            m.mse,
            m.itae
        );
        for (i, step) in m.steps.iter().enumerate() {
            let opt = |v: Option<f32>| v.map_or_else(|| "none".to_string(), |s| format!("{s:?}s"));
            let _ = writeln!(
                text,
                "{} step {}: overshoot={:?}% rise={} settling={} steady_state_error={:?}",
                channel.name(),
                i + 1,
                step.overshoot_pct,
                opt(step.rise_time_s),
                opt(step.settling_time_s),
                step.steady_state_error
            );
        }
    }
    text
}
