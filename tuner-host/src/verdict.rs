//! The verdict on a result (SPEC §9): after every tuning run the winner is re-run from rest
//! on the paper's train and test routes, and what a user should doubt in it becomes a
//! `warning: ` line (stderr, the gains file's header, `report.md`):
//!
//! - a sustained oscillation (limit cycle) in the last second of a step
//!   ([`signal::oscillation`] says how it is detected);
//! - a steady-state error (mean |e| over the step's last 0.5 s) above 2 % of the step, at
//!   least 0.01, while the command is not held at its limit;
//! - an AE (linear + angular) more than 20 % worse, on either route, than the SIMC rule
//!   gets from its step test on the same plant and scalar (3 evaluations where the step
//!   settles, more on a slow lag or an integrating plant).
//!
//! - the margins of the linear loop ([`margins`]): Ms over its bound (`--max-ms`, default
//!   2), a gain margin under 6 dB or a phase margin under 30°; an unstable linear loop is
//!   also a reason not to flash the gains at all ([`Verdict::line`]).
//!
//! A setpoint the plant cannot reach with the command held at its limit (the Husky's test
//! route asks for 0.7 m/s with 0.7 rad/s) is a fact about the route, not the gains: a
//! `note: ` line instead.

pub mod margins;
pub mod signal;

use crate::evaluation::fitness::fitness_of;
use crate::evaluation::ClosedLoop;
use crate::genome::{Channel, Fitness};
use crate::search::classical::{Classical, ExperimentSettings, Rule};
use crate::search::optimizer::Optimizer;
use pid_nostd::{DualPidConfig, Twist};
use plant_model::{AnyPlant, Husky, Sample};

/// Samples the steady-state error averages over (0.5 s, as `StepMetrics` does).
const STEADY_STATE_SAMPLES: usize = 25;
/// The winner's AE may be this many times the SIMC baseline's before it is a warning.
pub const BASELINE_FACTOR: f32 = 1.2;

/// What the verdict found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verdict {
    /// Findings a user should doubt the gains for, each one line without the `warning: `
    /// prefix.
    pub warnings: Vec<String>,
    /// Facts about the routes or the baseline, not the gains, without the `note: ` prefix.
    pub notes: Vec<String>,
    /// The SIMC rule's AE on the train and test routes, when its step test ran.
    pub baseline: Option<(Fitness, Fitness)>,
    /// The command that runs the SIMC rule on the same plant.
    pub baseline_command: String,
    /// The `margins channel=...` lines of the result, linear first, then the `verdict: `
    /// line once the command is known ([`Verdict::conclude`]): stdout, the gains file's
    /// header and `report.md` carry them.
    pub robustness: Vec<String>,
    /// Why the gains must not be flashed (an unstable linear loop), each also a warning.
    pub do_not_flash: Vec<String>,
}

impl Verdict {
    /// Every finding as it is printed: `warning: ...` lines, then `note: ...` lines.
    pub fn lines(&self) -> impl Iterator<Item = String> + '_ {
        let warnings = self.warnings.iter().map(|w| format!("warning: {w}"));
        warnings.chain(self.notes.iter().map(|n| format!("note: {n}")))
    }
}

/// The step tolerance of SPEC §9: 2 % of the step, at least 0.01 (channel unit).
pub fn tolerance(step: f32) -> f32 {
    (0.02 * step.abs()).max(0.01)
}

fn of(t: Twist<f32>, channel: Channel) -> f32 {
    match channel {
        Channel::Linear => t.linear,
        Channel::Angular => t.angular,
    }
}

fn unit(channel: Channel) -> &'static str {
    match channel {
        Channel::Linear => "m/s",
        Channel::Angular => "rad/s",
    }
}

/// One step where a check fired.
struct Finding {
    route: &'static str,
    step: usize,
    value: f32,
    swings: usize,
}

/// `true` if the plant's own actuator is saturated on every sample: the Husky's mixer
/// clamps each side's effort to ±1, so a turn at speed can saturate the outer side while
/// neither channel's command is at its limit.
fn actuator_saturated(plant: &AnyPlant, window: &[Sample]) -> bool {
    match plant {
        AnyPlant::Husky(_) => {
            !window.is_empty()
                && window.iter().all(|s| {
                    let (left, right) = Husky::side_efforts(s.command);
                    left.abs().max(right.abs()) >= 1.0 - 1e-3
                })
        }
        AnyPlant::MorseLike(_) | AnyPlant::Fopdt(_) | AnyPlant::Sopdt(_) => false,
    }
}

/// Judges `config` on `closed_loop` (the nominal plant and scalar of the run), its margins
/// against the default Ms bound. `baseline_command` is the command line that runs the SIMC
/// rule on the same plant, named in the warning when it does better.
pub fn judge(
    closed_loop: &ClosedLoop,
    config: &DualPidConfig<f32>,
    baseline_command: &str,
) -> Verdict {
    judge_with(
        closed_loop,
        config,
        baseline_command,
        margins::DEFAULT_MAX_MS,
    )
}

/// [`judge`] with the Ms bound `max_ms` (`--max-ms`).
pub fn judge_with(
    closed_loop: &ClosedLoop,
    config: &DualPidConfig<f32>,
    baseline_command: &str,
    max_ms: f32,
) -> Verdict {
    let mut verdict = Verdict {
        baseline_command: baseline_command.to_string(),
        ..Verdict::default()
    };
    let mut oscillations: [Vec<Finding>; 2] = [Vec::new(), Vec::new()];
    let mut misses: [Vec<Finding>; 2] = [Vec::new(), Vec::new()];
    let mut steps = [0_usize; 2];
    let mut ours = Vec::new();
    for (name, route) in [
        ("train", crate::routes::train()),
        ("test", crate::routes::test()),
    ] {
        let Ok((report, samples)) = closed_loop.step_response(config, &route) else {
            verdict
                .warnings
                .push("the controller configuration is invalid for its scalar type".into());
            return verdict;
        };
        ours.push(fitness_of(&report));
        // What the plant received: in velocity form the shaped running command, not the
        // PID's increment the samples hold.
        let received = received_commands(closed_loop.plant(), &samples);
        let mut starts = vec![0_usize];
        for s in 0..route.segments().len() {
            let last = starts.last().copied().unwrap_or(0);
            starts.push(last + route.segment_samples(s));
        }
        for (ci, channel) in Channel::BOTH.into_iter().enumerate() {
            let (metrics, pid) = match channel {
                Channel::Linear => (&report.linear, &config.linear),
                Channel::Angular => (&report.angular, &config.angular),
            };
            for (i, step) in metrics.steps.iter().enumerate() {
                let segment = step.segment;
                let (Some(&start), Some(&end)) = (starts.get(segment), starts.get(segment + 1))
                else {
                    continue;
                };
                let Some(window) = samples.get(start..end.min(samples.len())) else {
                    continue;
                };
                let setpoint = |s: usize| {
                    route
                        .segments()
                        .get(s)
                        .map_or(0.0, |g| of(g.setpoint(), channel))
                };
                let before = segment.checked_sub(1).map_or(0.0, setpoint);
                let band = tolerance(setpoint(segment) - before);
                let tail = |n: usize| window.get(window.len().saturating_sub(n)..).unwrap_or(&[]);
                if let Some(index) = steps.get_mut(ci) {
                    *index += 1;
                }
                // The same window and test as the live abort's (`ros2::abort`).
                let last_second =
                    signal::LastSecond::of(window.iter().map(|s| of(s.measurement, channel)));
                if let Some(o) = last_second.oscillation(band) {
                    if let Some(list) = oscillations.get_mut(ci) {
                        list.push(Finding {
                            route: name,
                            step: i + 1,
                            value: o.amplitude,
                            swings: o.swings,
                        });
                    }
                }
                if step.steady_state_error > band {
                    let last = tail(STEADY_STATE_SAMPLES);
                    let from = (start + window.len()).saturating_sub(last.len());
                    let commands: Vec<f32> = received
                        .get(from..start + window.len())
                        .unwrap_or(&[])
                        .iter()
                        .map(|c| of(*c, channel))
                        .collect();
                    let (low, high) = command_range(closed_loop.plant(), pid, channel);
                    let held = signal::held_at_limit(&commands, low, high)
                        || actuator_saturated(closed_loop.plant(), last);
                    if held {
                        let target = route.segments().get(segment).map(|g| g.setpoint());
                        let asks = target.map_or_else(String::new, |t| {
                            format!(" asks for {} m/s with {} rad/s", t.linear, t.angular)
                        });
                        verdict.notes.push(format!(
                            "the {name} route's step {}{asks}: the {} plant cannot reach it with the command held at its limit ({} error stays {:.3} {}); a fact about the route, not the gains",
                            i + 1,
                            closed_loop.plant().name(),
                            channel.name(),
                            step.steady_state_error,
                            unit(channel)
                        ));
                    } else if let Some(list) = misses.get_mut(ci) {
                        list.push(Finding {
                            route: name,
                            step: i + 1,
                            value: step.steady_state_error,
                            swings: 0,
                        });
                    }
                }
            }
        }
    }
    for (ci, channel) in Channel::BOTH.into_iter().enumerate() {
        let total = steps.get(ci).copied().unwrap_or(0);
        let worst = |list: &[Finding]| {
            list.iter()
                .max_by(|a, b| a.value.total_cmp(&b.value))
                .map(|w| (list.len(), w.route, w.step, w.value, w.swings))
        };
        if let Some((n, route, step, amplitude, swings)) =
            oscillations.get(ci).and_then(|l| worst(l))
        {
            verdict.warnings.push(format!(
                "{} velocity oscillates: a sustained oscillation (limit cycle) in the last second of {n} of {total} steps, up to ±{amplitude:.3} {} ({route} route, step {step}: {swings} swings through its mean in 1 s)",
                channel.name(),
                unit(channel)
            ));
        }
        if let Some((n, route, step, error, _)) = misses.get(ci).and_then(|l| worst(l)) {
            verdict.warnings.push(format!(
                "{} velocity misses its setpoint: steady-state error up to {error:.3} {} (over 2 % of the step, at least 0.01) in {n} of {total} steps with the command not held at its limit ({route} route, step {step})",
                channel.name(),
                unit(channel)
            ));
        }
    }
    baseline(&mut verdict, closed_loop, &ours, baseline_command);
    margins::judge(&mut verdict, closed_loop.plant(), config, max_ms);
    verdict
}

/// The SIMC comparison: the rule's gains from its step test, scored like the winner.
fn baseline(verdict: &mut Verdict, closed_loop: &ClosedLoop, ours: &[Fitness], command: &str) {
    let rule = match Classical::new(
        Rule::Simc,
        closed_loop.plant(),
        &ExperimentSettings::default(),
    ) {
        Ok(rule) => rule,
        Err(e) => {
            verdict.notes.push(format!(
                "no SIMC baseline: its step test failed on this plant: {e}"
            ));
            return;
        }
    };
    // The step tests (two, more on a slow or integrating plant) and the rule's episode.
    let evaluations = rule.experiment_evaluations() + 1;
    let simc = closed_loop.config_for(&rule.genome());
    let train = closed_loop.fitness_from_rest(&simc, &crate::routes::train());
    let test = closed_loop.fitness_from_rest(&simc, &crate::routes::test());
    verdict.baseline = Some((train, test));
    let (Some(our_train), Some(our_test)) = (ours.first(), ours.get(1)) else {
        return;
    };
    let worse = |ours: &Fitness, simc: &Fitness| ours.total() > BASELINE_FACTOR * simc.total();
    let which = match (worse(our_train, &train), worse(our_test, &test)) {
        (true, true) => "on both routes",
        (true, false) => "on the train route",
        (false, true) => "on the test route",
        (false, false) => return,
    };
    verdict.warnings.push(format!(
        "AE (linear + angular) {:.4} on the train route and {:.4} on the test route is more than 20 % worse {which} than the SIMC rule's {:.4} and {:.4} from a {evaluations}-evaluation step test on the same plant: `{command}` does better (`--algorithm ep-plus` searches further)",
        our_train.total(),
        our_test.total(),
        train.total(),
        test.total()
    ));
}

/// The plant's input at each sample: the controller's output in effort form, the running
/// command `plant_model::CommandShaper` makes of it in velocity form (as the plant does).
fn received_commands(
    plant: &plant_model::AnyPlant,
    samples: &[plant_model::Sample],
) -> Vec<pid_nostd::Twist<f32>> {
    let setup = plant.controller_setup();
    match setup.command {
        plant_model::CommandForm::Effort => samples.iter().map(|s| s.command).collect(),
        plant_model::CommandForm::Velocity => {
            let mut shaper = plant_model::CommandShaper::new(setup.command_limits());
            samples.iter().map(|s| shaper.next(s.command)).collect()
        }
    }
}

/// The range of the plant's input on `channel`: the PID's output limits in effort form,
/// the `[controller]` range in velocity form.
fn command_range(
    plant: &plant_model::AnyPlant,
    pid: &pid_nostd::PidConfig<f32>,
    channel: Channel,
) -> (f32, f32) {
    let setup = plant.controller_setup();
    match setup.command {
        plant_model::CommandForm::Effort => (pid.output_min, pid.output_max),
        plant_model::CommandForm::Velocity => {
            let c = match channel {
                Channel::Linear => setup.linear,
                Channel::Angular => setup.angular,
            };
            (c.output_min, c.output_max)
        }
    }
}
