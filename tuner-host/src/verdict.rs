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
//!   also a reason not to flash the gains at all ([`Verdict::line`]);
//! - a command at its limit on more than a quarter of a route's samples
//!   ([`saturation`]): the linear margins do not describe that loop.
//!
//! A setpoint the plant cannot reach with the command held at its limit (the Husky's test
//! route asks for 0.7 m/s with 0.7 rad/s) is a fact about the route, not the gains: a
//! `note: ` line instead.

pub mod margins;
pub mod saturation;
pub mod signal;

use crate::evaluation::fitness::fitness_of;
use crate::evaluation::ClosedLoop;
use crate::genome::{Channel, Fitness};
use crate::search::classical::{Classical, ExperimentSettings, Rule};
use crate::search::optimizer::Optimizer;
use pid_nostd::{DualPidConfig, Twist};
use plant_model::{AnyPlant, Husky, Sample};
use saturation::Saturation;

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
    /// The `margins channel=...` lines of the result, linear first, the `saturation
    /// channel=... route=...` lines (train, then test), then the `verdict: ` line once the
    /// command is known ([`Verdict::conclude`]): stdout, the gains file's header and
    /// `report.md` carry them.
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

/// [`judge`] with the Ms bound `max_ms` (`--max-ms`): the winner's episodes on the train
/// and test routes, checked step by step, against the SIMC baseline, then
/// its margins ([`margins::judge`]) and its commands at their limits ([`saturation`]).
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
    let mut checks = StepChecks::default();
    let mut ours = Vec::new();
    let mut commands = Vec::new();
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
        let episode = Episode {
            name,
            route: &route,
            report: &report,
            samples: &samples,
        };
        commands.extend(Saturation::of_episode(
            closed_loop.plant(),
            config,
            name,
            &samples,
        ));
        checks.route(&mut verdict, closed_loop, config, &episode);
    }
    checks.warn(&mut verdict);
    baseline(&mut verdict, closed_loop, &ours, baseline_command);
    margins::judge(&mut verdict, closed_loop.plant(), config, max_ms);
    // Beside the margins, whether they apply: the commands' peaks and time at a limit.
    for c in &commands {
        verdict.robustness.push(c.line());
    }
    // On a route with a setpoint the plant cannot reach (a note already), time at the
    // limit is the route's doing: a note, not a warning on the gains.
    for c in &commands {
        let Some(text) = c.warning() else { continue };
        // Only this channel's unreachable step excuses this channel's time at the limit,
        // unless the channels share their actuators (the Husky's mixer clamps both sides'
        // efforts, so a linear setpoint out of reach holds the angular command there too).
        let unreachable = format!("the {} route's step", c.route);
        let this_channel = format!("({} error stays", c.channel.name());
        let coupled = matches!(closed_loop.plant(), AnyPlant::Husky(_));
        if verdict
            .notes
            .iter()
            .any(|n| n.starts_with(&unreachable) && (coupled || n.contains(&this_channel)))
        {
            verdict.notes.push(format!(
                "{text}; the route asks for a setpoint the plant cannot reach"
            ));
        } else {
            verdict.warnings.push(text);
        }
    }
    verdict
}

/// One route's episode of the winner.
struct Episode<'a> {
    name: &'static str,
    route: &'a plant_model::Route,
    report: &'a plant_model::EpisodeReport,
    samples: &'a [Sample],
}

/// The step-by-step checks over the routes: per channel, the steps that oscillate in
/// their last second and those that miss their setpoint.
#[derive(Default)]
struct StepChecks {
    oscillations: [Vec<Finding>; 2],
    misses: [Vec<Finding>; 2],
    steps: [usize; 2],
}

impl StepChecks {
    /// Checks each step of `episode`; a setpoint the plant cannot reach with the command
    /// held at its limit becomes a note on `verdict` (a fact about the route).
    fn route(
        &mut self,
        verdict: &mut Verdict,
        closed_loop: &ClosedLoop,
        config: &DualPidConfig<f32>,
        episode: &Episode<'_>,
    ) {
        let (route, samples) = (episode.route, episode.samples);
        // What the plant received: in velocity form the shaped running command, not the
        // PID's increment the samples hold.
        let received = saturation::received_commands(closed_loop.plant(), samples);
        let mut starts = vec![0_usize];
        for s in 0..route.segments().len() {
            let last = starts.last().copied().unwrap_or(0);
            starts.push(last + route.segment_samples(s));
        }
        for (ci, channel) in Channel::BOTH.into_iter().enumerate() {
            let (metrics, pid) = match channel {
                Channel::Linear => (&episode.report.linear, &config.linear),
                Channel::Angular => (&episode.report.angular, &config.angular),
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
                if let Some(index) = self.steps.get_mut(ci) {
                    *index += 1;
                }
                // The same window and test as the live abort's (`ros2::abort`).
                let last_second =
                    signal::LastSecond::of(window.iter().map(|s| of(s.measurement, channel)));
                if let Some(o) = last_second.oscillation(band) {
                    if let Some(list) = self.oscillations.get_mut(ci) {
                        list.push(Finding {
                            route: episode.name,
                            step: i + 1,
                            value: o.amplitude,
                            swings: o.swings,
                        });
                    }
                }
                if step.steady_state_error > band {
                    let last = window
                        .get(window.len().saturating_sub(STEADY_STATE_SAMPLES)..)
                        .unwrap_or(&[]);
                    let from = (start + window.len()).saturating_sub(last.len());
                    let commands: Vec<f32> = received
                        .get(from..start + window.len())
                        .unwrap_or(&[])
                        .iter()
                        .map(|c| of(*c, channel))
                        .collect();
                    let (low, high) = saturation::command_range(closed_loop.plant(), pid, channel);
                    let held = signal::held_at_limit(&commands, low, high)
                        || actuator_saturated(closed_loop.plant(), last);
                    if held {
                        let target = route.segments().get(segment).map(|g| g.setpoint());
                        let asks = target.map_or_else(String::new, |t| {
                            format!(" asks for {} m/s with {} rad/s", t.linear, t.angular)
                        });
                        verdict.notes.push(format!(
                            "the {} route's step {}{asks}: the {} plant cannot reach it with the command held at its limit ({} error stays {:.3} {}); a fact about the route, not the gains",
                            episode.name,
                            i + 1,
                            closed_loop.plant().name(),
                            channel.name(),
                            step.steady_state_error,
                            unit(channel)
                        ));
                    } else if let Some(list) = self.misses.get_mut(ci) {
                        list.push(Finding {
                            route: episode.name,
                            step: i + 1,
                            value: step.steady_state_error,
                            swings: 0,
                        });
                    }
                }
            }
        }
    }

    /// One warning per channel for its oscillating steps and one for its missed
    /// setpoints, naming the worst.
    fn warn(&self, verdict: &mut Verdict) {
        for (ci, channel) in Channel::BOTH.into_iter().enumerate() {
            let total = self.steps.get(ci).copied().unwrap_or(0);
            let worst = |list: &[Finding]| {
                list.iter()
                    .max_by(|a, b| a.value.total_cmp(&b.value))
                    .map(|w| (list.len(), w.route, w.step, w.value, w.swings))
            };
            if let Some((n, route, step, amplitude, swings)) =
                self.oscillations.get(ci).and_then(|l| worst(l))
            {
                verdict.warnings.push(format!(
                    "{} velocity oscillates: a sustained oscillation (limit cycle) in the last second of {n} of {total} steps, up to ±{amplitude:.3} {} ({route} route, step {step}: {swings} swings through its mean in 1 s)",
                    channel.name(),
                    unit(channel)
                ));
            }
            if let Some((n, route, step, error, _)) = self.misses.get(ci).and_then(|l| worst(l)) {
                verdict.warnings.push(format!(
                    "{} velocity misses its setpoint: steady-state error up to {error:.3} {} (over 2 % of the step, at least 0.01) in {n} of {total} steps with the command not held at its limit ({route} route, step {step})",
                    channel.name(),
                    unit(channel)
                ));
            }
        }
    }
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
