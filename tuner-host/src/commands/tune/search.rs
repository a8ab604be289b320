//! Stage 3 of a tuning run: the search itself, on the plan's plant or on an external
//! objective (a live robot), bounded by `--max-ms`, with the progress bar; a live run's
//! winner is then re-run on the robot.

use super::plan::Plan;
use super::setup::progress_bar;
use super::{External, TuneArgs};
use crate::evaluation::fitness::Rerun;
use crate::evaluation::{Evaluator, Objective};
use crate::failure::Failure;
use crate::genome::Fitness;
use crate::run::{self, RunResult};
use crate::search::{Optimizer, SearchBox};
use plant_model::Route;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// What the search found.
pub(super) struct Searched {
    /// The run's result, scored from rest on the nominal plant.
    pub result: RunResult,
    /// `true`: the candidates were scored on a robot (the run cannot be made again).
    pub live: bool,
    /// A live run's winner re-run on the robot: (train, test).
    pub ae_live: Option<(Fitness, Fitness)>,
    /// `ros2 tune --fleet`: each robot's AE pair of the winner's re-runs (train, test).
    pub ae_live_robots: Vec<(String, Fitness, Fitness)>,
    /// Why the live safety stopped the winner's re-run on the robot, per route.
    pub stopped_live: Vec<String>,
    /// When the search started.
    pub started: Instant,
}

/// Runs the search of `plan`.
pub(super) fn run(
    args: &TuneArgs,
    plan: &Plan,
    external: Option<External<'_>>,
) -> Result<Searched, Failure> {
    let mut own: Box<dyn Objective + Send>;
    let live = external.is_some();
    let found_warm = external.as_ref().and_then(|e| e.warm_start);
    let (stop, objective): (Arc<AtomicBool>, &mut (dyn Objective + Send)) = match external {
        Some(e) => (e.stop, e.objective),
        None => {
            let stop = Arc::new(AtomicBool::new(false));
            let flag = Arc::clone(&stop);
            // A second handler cannot be installed in the same process (tests); ignore that.
            let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
            own = own_objective(args, plan)?;
            (stop, own.as_mut())
        }
    };
    // --max-ms: the same objective, its channels above the bound made infeasible.
    let mut bounded;
    let objective: &mut (dyn Objective + Send) = match args.max_ms {
        Some(max_ms) if max_ms.is_finite() => {
            bounded = crate::margins::bound::MsBounded::new(objective, &plan.plant, max_ms)
                .map_err(Failure::new)?;
            &mut bounded
        }
        _ => objective,
    };
    let options = &plan.options;
    let algorithm = options.algorithm;
    let mut optimizer = match found_warm {
        Some(w) => algorithm.build_warm(options.ep, SearchBox::default(), &plan.plant, Some(w)),
        None => algorithm.build_with(options.ep, SearchBox::default(), &plan.plant, options.init),
    }
    .map_err(Failure::new)?;
    let started = Instant::now();
    let result = drive(args, plan, optimizer.as_mut(), &mut *objective, &stop)?;
    let (ae_live, stopped_live) = if live && !result.interrupted {
        winner_on_robot(objective, &result)?
    } else {
        (None, Vec::new())
    };
    let ae_live_robots = robot_lines(&*objective);
    Ok(Searched {
        result,
        live,
        ae_live,
        ae_live_robots,
        stopped_live,
        started,
    })
}

/// The objective of an offline run: the paper's evaluator, or the one `--fitness`,
/// `--robust` and `--route-set` ask for.
fn own_objective(args: &TuneArgs, plan: &Plan) -> Result<Box<dyn Objective + Send>, Failure> {
    if args.objective.is_paper() {
        Ok(Box::new(Evaluator::new(
            plan.plant,
            crate::routes::train(),
            args.scalar,
            args.carry_over,
        )))
    } else {
        args.objective
            .build_with(&plan.plant, args.scalar, plan.intervals.as_ref())
    }
}

/// The driver loop on the plan's threads, with the progress bar.
fn drive(
    args: &TuneArgs,
    plan: &Plan,
    optimizer: &mut (dyn Optimizer + Send),
    objective: &mut (dyn Objective + Send),
    stop: &AtomicBool,
) -> Result<RunResult, Failure> {
    let (generations, population) = (plan.settings.generations, plan.settings.population);
    let bar_total = plan.options.budget.map_or(generations, |b| {
        b.div_ceil(population.max(1)).min(generations)
    });
    let bar = progress_bar(bar_total as u64, args.quiet);
    let reporter = &plan.reporter;
    let result = plan.pool.install(|| {
        run::run_with(
            &plan.settings,
            plan.limits,
            optimizer,
            objective,
            reporter,
            stop,
            &mut |_, generation| {
                bar.inc(1);
                // What the run would emit now, measured as the final table will be (AE
                // on the train route from rest): for the paper's per-channel selection
                // that pairing was never evaluated as such. One episode per generation,
                // and only when the bar is drawn.
                if !bar.is_hidden() {
                    let config = reporter.config_for(&generation.best);
                    let ae = reporter.fitness_from_rest(&config, &crate::routes::train());
                    bar.set_message(format!("linear={:.4} angular={:.4}", ae.linear, ae.angular));
                }
            },
        )
    });
    bar.finish_and_clear();
    result.ok_or_else(|| Failure::new("interrupted before the first generation; nothing written"))
}

/// The winner on the robot: its AE (train, test) if both routes ran, and why the live
/// safety stopped it on a route.
type OnRobot = (Option<(Fitness, Fitness)>, Vec<String>);

/// A live run's winner on the robot: what the summary, the report and the gains file lead
/// with (train, test), and why the live safety stopped it on a route.
fn winner_on_robot(
    objective: &mut (dyn Objective + Send),
    result: &RunResult,
) -> Result<OnRobot, Failure> {
    let mut stopped = Vec::new();
    let mut on_robot = |route: &Route, name: &str| match objective.rerun(&result.config, route) {
        Some(Ok(f)) => Ok(Some(f)),
        Some(Err(Rerun::Stopped(why))) => {
            stopped.push(format!("the winner on the robot, {name} route: {why}"));
            Ok(None)
        }
        Some(Err(Rerun::Failed(e))) => Err(Failure::new(format!("the winner on the robot: {e}"))),
        None => Ok(None),
    };
    let train = on_robot(&crate::routes::train(), "train")?;
    let test = on_robot(&crate::routes::test(), "test")?;
    Ok((train.zip(test), stopped))
}

/// Each robot's live AE pair of the winner's re-runs (`ros2 tune --fleet`), in the
/// order given: the robots that ran both routes.
fn robot_lines(objective: &dyn Objective) -> Vec<(String, Fitness, Fitness)> {
    let test = objective.rerun_robots(&crate::routes::test());
    objective
        .rerun_robots(&crate::routes::train())
        .into_iter()
        .filter_map(|(name, train)| {
            let t = test.iter().find(|(n, _)| *n == name)?.1;
            Some((name, train, t))
        })
        .collect()
}
