//! Margins of the exact discrete loop, per channel: gain and phase margin, the
//! sensitivity peaks Ms and Mt, the delay margin and the closed-loop bandwidth
//! (docs/margins.md says what each means and what to do when it is poor).
//!
//! The loop is the firmware's: `pid_nostd`'s own discretisation of the controller
//! ([`controller`]), in effort or velocity form ([`LoopForm`]), against the plant at
//! 50 Hz with its zero-order hold and fractional dead time ([`plant_models`]: exact for
//! the linear presets; [`husky`]: a measured linearisation about the routes' setpoints).
//! The plant's response is computed once ([`PlantResponse::new`]) on a fixed grid; a
//! candidate's controller is evaluated on it and its crossings and peaks refined off the
//! grid ([`analysis`]).
//!
//! ```
//! use tuner_host::margins::{LoopForm, PlantResponse};
//! let plant = plant_model::AnyPlant::preset("fopdt").unwrap();
//! let response = PlantResponse::new(&plant).unwrap();
//! let config = plant_model::controller_setup::textbook_loop(pid_nostd::Gains::new(2.0, 8.0, 0.0));
//! let m = response.channel_margins(tuner_host::genome::Channel::Linear, &config, LoopForm::Effort);
//! assert!(m.stable && m.ms > 1.0 && m.gm_db > 0.0);
//! ```

pub mod analysis;
pub mod bound;
pub mod complex;
pub mod controller;
pub mod husky;
pub mod plant_models;

pub use controller::{ControllerPolynomials, LoopForm};
pub use plant_models::ChannelModel;

use crate::genome::Channel;
use analysis::{ChannelResponse, GridPoint};
use pid_nostd::{DualPidConfig, PidConfig, Twist};
use plant_model::{AnyPlant, SAMPLE_TIME_S};
use std::fmt::Write as _;

/// One channel's margins, in the units of the `margins` line; `inf` where a margin does
/// not exist. An unstable closed loop has `stable == false`, `ms = mt = inf`, a delay
/// margin of 0, and gain and phase margins of at most 0 dB and 0° that say how far past
/// instability it is (`−inf` where there is no crossing to measure one at).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelMargins {
    /// Whether the closed loop is stable.
    pub stable: bool,
    /// Gain margin, dB.
    pub gm_db: f32,
    /// The phase crossover frequency of the gain margin, rad/s.
    pub gm_rad_s: f32,
    /// Phase margin, degrees.
    pub pm_deg: f32,
    /// The gain crossover frequency, rad/s.
    pub crossover_rad_s: f32,
    /// `max |S|`, `S = 1/(1 + L)`.
    pub ms: f32,
    /// `max |T|`, `T = L/(1 + L)`.
    pub mt: f32,
    /// The extra dead time the loop takes before it is unstable, s.
    pub delay_margin_s: f32,
    /// Where `|T|` first falls 3 dB under its value at 0 Hz, rad/s.
    pub bandwidth_rad_s: f32,
}

impl ChannelMargins {
    /// Margins of a loop with no feedback (all gains 0): nothing to lose.
    const OPEN: Self = Self {
        stable: true,
        gm_db: f32::INFINITY,
        gm_rad_s: f32::INFINITY,
        pm_deg: f32::INFINITY,
        crossover_rad_s: f32::INFINITY,
        ms: 1.0,
        mt: 0.0,
        delay_margin_s: f32::INFINITY,
        bandwidth_rad_s: 0.0,
    };

    fn from_figures(f: &analysis::LoopFigures) -> Self {
        let per_s = 1.0 / f64::from(SAMPLE_TIME_S);
        Self {
            stable: f.stable,
            gm_db: (20.0 * f.gain_margin.0.log10()) as f32,
            gm_rad_s: (f.gain_margin.1 * per_s) as f32,
            pm_deg: f.phase_margin.0.to_degrees() as f32,
            crossover_rad_s: (f.phase_margin.1 * per_s) as f32,
            ms: f.ms as f32,
            mt: f.mt as f32,
            delay_margin_s: (f.delay_margin / per_s) as f32,
            bandwidth_rad_s: (f.bandwidth * per_s) as f32,
        }
    }

    /// The `margins channel=...` line (no newline), numbers as the AE line writes them.
    pub fn line(&self, channel: Channel) -> String {
        let mut out = String::new();
        let _ = write!(
            out,
            "margins channel={} gm_db={:?} gm_rad_s={:?} pm_deg={:?} crossover_rad_s={:?} ms={:?} mt={:?} delay_margin_s={:?} bandwidth_rad_s={:?}",
            channel.name(),
            self.gm_db,
            self.gm_rad_s,
            self.pm_deg,
            self.crossover_rad_s,
            self.ms,
            self.mt,
            self.delay_margin_s,
            self.bandwidth_rad_s
        );
        out
    }
}

/// A plant's frequency response per channel on the grid, computed once: one model per
/// channel for a linear preset, one per operating point for the Husky.
#[derive(Clone, Debug)]
pub struct PlantResponse {
    grid: Vec<GridPoint>,
    linear: Vec<ChannelResponse>,
    angular: Vec<ChannelResponse>,
}

/// Grid points for a plant whose longest whole dead time is `delay` samples: the phase of
/// the characteristic polynomial turns by about that many radians per radian of `θ`, and
/// the stability count wants well under a quarter turn per step.
fn grid_size(delay: usize) -> usize {
    (512 * (1 + delay / 16)).min(4096)
}

impl PlantResponse {
    /// The response of `plant` (its default form: every preset's own accumulation is
    /// inside its model).
    ///
    /// # Errors
    /// The Husky's linearisation finds no operating point.
    pub fn new(plant: &AnyPlant) -> Result<Self, String> {
        let (linear, angular) = match plant {
            AnyPlant::Fopdt(p) => {
                let ps = p.params();
                (
                    vec![ChannelModel::fopdt(&ps.linear)],
                    vec![ChannelModel::fopdt(&ps.angular)],
                )
            }
            AnyPlant::Sopdt(p) => {
                let ps = p.params();
                (
                    vec![ChannelModel::sopdt(&ps.linear)],
                    vec![ChannelModel::sopdt(&ps.angular)],
                )
            }
            AnyPlant::MorseLike(p) => {
                let m = ChannelModel::morse_like(p.params());
                (vec![m.clone()], vec![m])
            }
            AnyPlant::Husky(h) => {
                let points = husky::linearise(h.params())?;
                let linear = points.iter().map(|p| p.linear.clone()).collect();
                let angular = points.into_iter().map(|p| p.angular).collect();
                (linear, angular)
            }
        };
        Ok(Self::from_models(linear, angular))
    }

    /// The response of given channel models (several per channel: the worst counts).
    pub fn from_models(linear: Vec<ChannelModel>, angular: Vec<ChannelModel>) -> Self {
        let delay = linear
            .iter()
            .chain(&angular)
            .map(ChannelModel::delay_samples)
            .max()
            .unwrap_or(0);
        let grid = analysis::grid(grid_size(delay));
        let respond = |models: Vec<ChannelModel>| {
            models
                .into_iter()
                .map(|m| ChannelResponse::new(m, &grid))
                .collect()
        };
        let (linear, angular) = (respond(linear), respond(angular));
        Self {
            grid,
            linear,
            angular,
        }
    }

    /// The margins of `channel` under the controller `config` in `form`: of the worst
    /// operating point (the highest Ms; an unstable one first) if there are several.
    pub fn channel_margins(
        &self,
        channel: Channel,
        config: &PidConfig<f32>,
        form: LoopForm,
    ) -> ChannelMargins {
        let c = ControllerPolynomials::new(config, form);
        if c.is_zero() {
            return ChannelMargins::OPEN;
        }
        let models = match channel {
            Channel::Linear => &self.linear,
            Channel::Angular => &self.angular,
        };
        models
            .iter()
            .map(|m| ChannelMargins::from_figures(&analysis::analyse(&self.grid, m, &c)))
            .fold(None, |worst: Option<ChannelMargins>, m| match worst {
                Some(w) if w.ms >= m.ms => Some(w),
                _ => Some(m),
            })
            .unwrap_or(ChannelMargins::OPEN)
    }

    /// Ms alone of `channel` under `config` in `form`, as the `--max-ms` bound `max_ms`
    /// needs it: [`analysis::quick_ms`] of the worst operating point, or `inf` if the
    /// loop is unstable. Once one operating point's Ms exceeds `max_ms`, that is returned
    /// without the rest or the stability test (the candidate is infeasible either way).
    /// Several times cheaper than [`PlantResponse::channel_margins`].
    pub fn channel_ms(
        &self,
        channel: Channel,
        config: &PidConfig<f32>,
        form: LoopForm,
        max_ms: f32,
    ) -> f32 {
        let c = ControllerPolynomials::new(config, form);
        if c.is_zero() {
            return ChannelMargins::OPEN.ms;
        }
        let models = match channel {
            Channel::Linear => &self.linear,
            Channel::Angular => &self.angular,
        };
        let mut worst = f64::from(ChannelMargins::OPEN.ms);
        for m in models {
            let ms = analysis::quick_ms(&self.grid, m, &c, f64::from(max_ms));
            if ms > f64::from(max_ms) {
                return ms as f32;
            }
            worst = worst.max(ms);
        }
        if models
            .iter()
            .all(|m| analysis::quick_stable(&self.grid, m, &c))
        {
            worst as f32
        } else {
            f32::INFINITY
        }
    }

    /// `L(e^{jωT})` of `channel` under `config` in `form` on the grid (ω in rad/s, from the
    /// first point above 0 Hz), for its worst operating point (the one
    /// [`PlantResponse::channel_margins`] reports): what `margins.svg` draws.
    pub fn loop_response(
        &self,
        channel: Channel,
        config: &PidConfig<f32>,
        form: LoopForm,
    ) -> Vec<(f64, complex::Complex)> {
        let c = ControllerPolynomials::new(config, form);
        let models = match channel {
            Channel::Linear => &self.linear,
            Channel::Angular => &self.angular,
        };
        let worst = models
            .iter()
            .map(|m| (analysis::analyse(&self.grid, m, &c).ms, m))
            .fold(
                None,
                |w: Option<(f64, &ChannelResponse)>, (ms, m)| match w {
                    Some(w) if w.0 >= ms => Some(w),
                    _ => Some((ms, m)),
                },
            );
        let Some((_, model)) = worst else {
            return Vec::new();
        };
        let per_s = 1.0 / f64::from(SAMPLE_TIME_S);
        self.grid
            .iter()
            .zip(&model.on_grid)
            .skip(1)
            .map(|(g, &(np, dp))| {
                let (nc, dc) = c.at(g.w);
                let (n, d) = (nc * np, dc * dp);
                (g.theta * per_s, n / d)
            })
            .collect()
    }

    /// Both channels' margins under `config`.
    pub fn margins(&self, config: &DualPidConfig<f32>, form: LoopForm) -> Twist<ChannelMargins> {
        Twist::new(
            self.channel_margins(Channel::Linear, &config.linear, form),
            self.channel_margins(Channel::Angular, &config.angular, form),
        )
    }
}

/// The loop form of `plant`: its `[controller]` section's command form, except for
/// `morse-like`, whose accumulation is inside its model.
pub fn preset_form(plant: &AnyPlant) -> LoopForm {
    // morse-like's model holds its own accumulator (see `plant_models`): its loop is the
    // effort form of that model. A fopdt or sopdt in velocity form accumulates before the
    // model, as its `[controller]` section says.
    match (plant, plant.controller_setup().command) {
        (AnyPlant::MorseLike(_), _) | (_, plant_model::CommandForm::Effort) => LoopForm::Effort,
        (_, plant_model::CommandForm::Velocity) => LoopForm::Velocity,
    }
}

/// The two `margins channel=...` lines (each ending in a newline) of `config` on `plant`.
///
/// # Errors
/// The Husky's linearisation finds no operating point.
pub fn lines(plant: &AnyPlant, config: &DualPidConfig<f32>) -> Result<String, String> {
    let m = PlantResponse::new(plant)?.margins(config, preset_form(plant));
    Ok(format!(
        "{}\n{}\n",
        m.linear.line(Channel::Linear),
        m.angular.line(Channel::Angular)
    ))
}
