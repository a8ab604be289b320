//! Whether the linear margins apply at all: per channel and route, the peak |command| the
//! plant received and the share of samples it was held at a limit (the `saturation` lines
//! beside the `margins` lines; docs/margins.md). The margins are those of the loop in its
//! linear range; a loop that spends much of a route at a limit is not described by them.

use super::{actuator_saturated, of};
use crate::genome::Channel;
use pid_nostd::{DualPidConfig, PidConfig, Twist};
use plant_model::{AnyPlant, Sample};
use std::fmt::Write as _;

/// The share of a route's samples at a limit, percent, above which the verdict warns that
/// the margins do not describe the loop: a quarter of the route. A fast loop meets its
/// limit for a few samples after each step (a few percent of a route); a quarter means
/// most of a step's response is spent there.
pub const MAX_AT_LIMIT_PERCENT: f32 = 25.0;

/// One channel's command on one route.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saturation {
    /// The channel.
    pub channel: Channel,
    /// The route's name (`train`, `test`).
    pub route: &'static str,
    /// The largest |command| the plant received.
    pub peak_command: f32,
    /// The share of samples with the command at an end of its range (or, on the Husky, a
    /// side's effort clamped by its mixer), percent.
    pub at_limit_percent: f32,
}

impl Saturation {
    /// The `saturation channel=... route=... peak_command=... at_limit_percent=...` line
    /// (no newline), numbers as the AE line writes them.
    pub fn line(&self) -> String {
        let mut out = String::new();
        let _ = write!(
            out,
            "saturation channel={} route={} peak_command={:?} at_limit_percent={:?}",
            self.channel.name(),
            self.route,
            self.peak_command,
            self.at_limit_percent
        );
        out
    }

    /// Both channels' figures for the episode `samples` of `config` on `plant`, on the
    /// route called `route`.
    pub fn of_episode(
        plant: &AnyPlant,
        config: &DualPidConfig<f32>,
        route: &'static str,
        samples: &[Sample],
    ) -> [Self; 2] {
        let received = received_commands(plant, samples);
        let clamped: Vec<bool> = samples
            .iter()
            .map(|s| actuator_saturated(plant, std::slice::from_ref(s)))
            .collect();
        Channel::BOTH.map(|channel| {
            let pid = match channel {
                Channel::Linear => &config.linear,
                Channel::Angular => &config.angular,
            };
            let (low, high) = command_range(plant, pid, channel);
            let mut peak = 0.0_f32;
            let mut held = 0_usize;
            for (c, &mixer) in received.iter().zip(&clamped) {
                let u = of(*c, channel);
                peak = peak.max(u.abs());
                held += usize::from(mixer || at_limit(u, low, high));
            }
            Self {
                channel,
                route,
                peak_command: peak,
                at_limit_percent: if received.is_empty() {
                    0.0
                } else {
                    100.0 * held as f32 / received.len() as f32
                },
            }
        })
    }

    /// The verdict's warning for a share at a limit over [`MAX_AT_LIMIT_PERCENT`].
    pub fn warning(&self) -> Option<String> {
        (self.at_limit_percent > MAX_AT_LIMIT_PERCENT).then(|| {
            format!(
                "{} loop: the command is at its limit on {:.0} % of the {} route's samples (peak |command| {:.3}; over {MAX_AT_LIMIT_PERCENT} %): the margins, of the loop in its linear range, do not describe it there",
                self.channel.name(),
                self.at_limit_percent,
                self.route,
                self.peak_command
            )
        })
    }
}

/// Whether `u` is at an end of `[min, max]`: within 10⁻³ of the range (as
/// [`super::signal::held_at_limit`] has it), an infinite end never.
pub fn at_limit(u: f32, min: f32, max: f32) -> bool {
    let span = max - min;
    let tolerance = if span.is_finite() { 1e-3 * span } else { 0.0 };
    u >= max - tolerance || u <= min + tolerance
}

/// The plant's input at each sample: the controller's output in effort form, the running
/// command `plant_model::CommandShaper` makes of it in velocity form (as the plant does).
pub(super) fn received_commands(plant: &AnyPlant, samples: &[Sample]) -> Vec<Twist<f32>> {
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
pub(super) fn command_range(
    plant: &AnyPlant,
    pid: &PidConfig<f32>,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_limit_is_its_end_within_a_thousandth_and_an_infinite_end_is_none() {
        assert!(at_limit(1.0, -1.0, 1.0) && at_limit(-0.9995, -1.0, 1.0));
        assert!(!at_limit(0.99, -1.0, 1.0));
        assert!(!at_limit(1e30, f32::NEG_INFINITY, f32::INFINITY));
        assert!(!at_limit(2.0, 0.0, f32::INFINITY) && at_limit(0.0, 0.0, f32::INFINITY));
    }

    #[test]
    fn the_share_at_a_limit_and_the_peak_of_an_effort_episode() {
        let plant = AnyPlant::preset("fopdt").unwrap_or_else(|| panic!("no fopdt preset"));
        let config = plant_model::controller_setup::default_controller(
            &plant,
            pid_nostd::Gains::new(1.0, 1.0, 0.0),
            pid_nostd::Gains::new(1.0, 1.0, 0.0),
        );
        let (low, high) = (config.linear.output_min, config.linear.output_max);
        assert!(high.is_finite() && low.is_finite(), "{low} {high}");
        // 4 samples: the linear command at each end once, and inside twice.
        let samples: Vec<Sample> = [high, 0.5 * high, low, 0.0]
            .into_iter()
            .map(|u| Sample {
                t_s: 0.0,
                setpoint: Twist::new(0.0, 0.0),
                measurement: Twist::new(0.0, 0.0),
                command: Twist::new(u, 0.25 * high),
            })
            .collect();
        let [linear, angular] = Saturation::of_episode(&plant, &config, "train", &samples);
        assert_eq!(linear.at_limit_percent, 50.0);
        assert_eq!(linear.peak_command, high.max(-low));
        assert_eq!(angular.at_limit_percent, 0.0);
        assert!(linear.warning().is_some() && angular.warning().is_none());
        assert_eq!(
            angular.line(),
            format!(
                "saturation channel=angular route=train peak_command={:?} at_limit_percent=0.0",
                0.25 * high
            )
        );
    }
}
