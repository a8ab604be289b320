//! Training objectives beyond the paper's (its own "future work"): which per-channel score
//! (`--fitness`), over which plants (`--robust K`: seeded Husky variants) and which routes
//! (`--route-set dynamic:N`).
//!
//! Every genome of a run is scored on the *same* plants and routes (common random
//! numbers), so differences between individuals are differences of gains, not of luck.
//! Reported results never use this objective: they stay the paper's AE on its train and
//! test routes from rest with the nominal plant (see [`crate::run::run_with`]).

use super::fitness::{self, Evaluator, Objective, ScalarKind, Start, UNFIT};
use super::plants::{HalfWidths, Intervals};
use crate::failure::Failure;
use crate::genome::{Fitness, Genome};
use pid_nostd::DualPidConfig;
use plant_model::noise::SplitMix64;
use plant_model::{AnyPlant, ChannelMetrics, DynamicRouteConfig, Husky, Route, SensorNoise};
use plant_model::{ConditionBounds, Conditions, EpisodeReport};
use plant_model::{Fopdt, FopdtParams, Sopdt, SopdtParams};
use rayon::prelude::*;

/// Seeds of the training variants are `TRAIN_VARIANT_SEED + i`, those of the unseen
/// variants scored by `compare` are `UNSEEN_VARIANT_SEED + i`: disjoint for any sane K.
pub const TRAIN_VARIANT_SEED: u64 = 1_000;
/// See [`TRAIN_VARIANT_SEED`].
pub const UNSEEN_VARIANT_SEED: u64 = 1_000_000;
/// Seeds of the dynamic training routes are `DYNAMIC_ROUTE_SEED + i`.
pub const DYNAMIC_ROUTE_SEED: u64 = 500;

/// Sensor noise of a variant, standard deviation: 0.005 m/s and 0.01 rad/s, two encoder
/// counts' worth of velocity at the default resolution — noticeable, not dominant.
pub const VARIANT_NOISE: (f32, f32) = (0.005, 0.01);

/// The per-channel score of an episode (lower is fitter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FitnessKind {
    /// The paper's AE: mean |e| over every sample.
    Ae,
    /// Mean of e² (punishes large errors, so overshoot, more).
    Mse,
    /// Integral of t·|e| (punishes slow settling).
    Itae,
    /// Mean over the route's segments of each segment's AE (the paper's "AE per route
    /// segment": a short segment weighs as much as a long one).
    Segmented,
}

impl FitnessKind {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FitnessKind::Ae => "ae",
            FitnessKind::Mse => "mse",
            FitnessKind::Itae => "itae",
            FitnessKind::Segmented => "segmented",
        }
    }

    /// The score of one channel of an episode; non-finite becomes [`UNFIT`].
    pub fn score(self, m: &ChannelMetrics) -> f32 {
        let v = match self {
            FitnessKind::Ae => m.ae,
            FitnessKind::Mse => m.mse,
            FitnessKind::Itae => m.itae,
            FitnessKind::Segmented => {
                if m.segment_ae.is_empty() {
                    m.ae
                } else {
                    m.segment_ae.iter().sum::<f32>() / m.segment_ae.len() as f32
                }
            }
        };
        if v.is_finite() {
            v
        } else {
            UNFIT
        }
    }
}

/// The training objective on the command line (`tune` and `compare`).
#[derive(Clone, Debug, clap::Args)]
pub struct ObjectiveArgs {
    /// Per-channel training score.
    #[arg(long, value_enum, default_value_t = FitnessKind::Ae)]
    pub fitness: FitnessKind,
    /// Train on K seeded Husky variants (payload 0–75 kg, concrete/gravel/grass, battery
    /// 22–29 V, sensor noise), or for an identified `fopdt`/`sopdt` on K draws within the
    /// ±2σ intervals of its `--plant-config` (`[interval]`), the same K for every
    /// individual; 0: the nominal plant.
    #[arg(long, value_name = "K", default_value_t = 0,
          value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub robust: u32,
    /// With --robust: score the worst variant (per channel) instead of the mean.
    #[arg(long, requires = "robust")]
    pub robust_worst: bool,
    /// Training routes: `train` (the paper's) or `dynamic:N` (N seeded random routes).
    #[arg(long, value_name = "SET", default_value = "train", value_parser = RouteSet::parse)]
    pub route_set: RouteSet,
}

impl ObjectiveArgs {
    /// `true` for the paper's objective: AE on the train route, nominal plant.
    pub fn is_paper(&self) -> bool {
        self.fitness == FitnessKind::Ae && self.robust == 0 && self.route_set == RouteSet::Train
    }

    /// A description for provenance, e.g. `fitness=ae robust=0 route-set=train`.
    pub fn describe(&self) -> String {
        let routes = match self.route_set {
            RouteSet::Train => "train".to_string(),
            RouteSet::Dynamic(n) => format!("dynamic:{n}"),
        };
        let worst = if self.robust_worst {
            " robust-worst"
        } else {
            ""
        };
        format!(
            "fitness={} robust={}{worst} route-set={routes}",
            self.fitness.name(),
            self.robust
        )
    }

    /// The objective on `plant` with controller numbers `scalar` (the paper's objective is
    /// the plain [`Evaluator`]).
    ///
    /// # Errors
    /// `--robust` on a preset without variants (usage error).
    pub fn build(
        &self,
        plant: &AnyPlant,
        scalar: ScalarKind,
    ) -> Result<Box<dyn Objective + Send>, Failure> {
        self.build_with(plant, scalar, None)
    }

    /// As [`ObjectiveArgs::build`], `--robust` drawing an identified `fopdt`/`sopdt`
    /// plant's variants within `intervals` (its `--plant-config`'s `[interval]`).
    ///
    /// # Errors
    /// `--robust` on a preset without variants (usage error).
    pub fn build_with(
        &self,
        plant: &AnyPlant,
        scalar: ScalarKind,
        intervals: Option<&Intervals>,
    ) -> Result<Box<dyn Objective + Send>, Failure> {
        if self.is_paper() {
            return Ok(Box::new(Evaluator::new(
                *plant,
                crate::routes::train(),
                scalar,
                false,
            )));
        }
        let scenarios = Scenarios::new(
            *plant,
            self.route_set,
            scalar,
            self.fitness,
            self.robust as usize,
            self.robust_worst,
            intervals,
        )
        .map_err(Failure::usage)?;
        Ok(Box::new(scenarios))
    }
}

/// The training routes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RouteSet {
    /// The paper's training route.
    Train,
    /// `N` seeded dynamic routes ([`Route::dynamic`] with the default config).
    Dynamic(u16),
}

impl RouteSet {
    /// Parses `train` or `dynamic:N` (N in 1..=1000).
    ///
    /// # Errors
    /// Anything else, with a message naming the value.
    pub fn parse(text: &str) -> Result<Self, String> {
        if text == "train" {
            return Ok(RouteSet::Train);
        }
        text.strip_prefix("dynamic:")
            .and_then(|n| n.parse::<u16>().ok())
            .filter(|n| (1..=1000).contains(n))
            .map(RouteSet::Dynamic)
            .ok_or_else(|| format!("{text:?}: expected `train` or `dynamic:N` with N in 1..=1000"))
    }

    /// The routes.
    pub fn routes(self) -> Vec<Route> {
        match self {
            RouteSet::Train => vec![crate::routes::train()],
            RouteSet::Dynamic(n) => (0..u64::from(n))
                .map(|i| Route::dynamic(DYNAMIC_ROUTE_SEED + i, &DynamicRouteConfig::default()))
                .collect(),
        }
    }
}

/// The Husky variant with seed `seed`: the nominal parameters under the operating
/// [`Conditions`] of that seed (payload 0–75 kg with its yaw inertia, a terrain's rolling
/// resistance and lateral friction, battery 22–29 V; sources on [`plant_model::conditions`])
/// plus [`VARIANT_NOISE`] seeded with `seed`. `None` for another preset (they
/// have no physical parameters to perturb) or if the variant fails validation.
pub fn variant(nominal: &AnyPlant, seed: u64) -> Option<AnyPlant> {
    let AnyPlant::Husky(husky) = nominal else {
        return None;
    };
    let mut params = Conditions::sample(seed, &ConditionBounds::default()).apply(husky.params());
    params.noise = SensorNoise::new(VARIANT_NOISE.0, VARIANT_NOISE.1, seed);
    Husky::new(params).ok().map(AnyPlant::Husky)
}

/// The identified `fopdt`/`sopdt` plant `nominal` with each parameter drawn uniformly
/// within its ±2σ interval (`intervals`, the half widths) from `seed`: time constants
/// kept above a tenth of the nominal's, the dead time within the preset's 0 to 63
/// samples; the measurement noise (if any) restarted from `seed`. `None` for another
/// preset or a draw the preset refuses.
pub fn variant_within(nominal: &AnyPlant, seed: u64, intervals: &Intervals) -> Option<AnyPlant> {
    let mut rng = SplitMix64::new(seed);
    let mut draw = |x: f32, half: f32, lo: f32, hi: f32| {
        (x + half * (2.0 * rng.next_f32() - 1.0)).clamp(lo, hi)
    };
    const MAX_DEAD_TIME_S: f32 = 63.0 * 0.02;
    let reseed = |n: SensorNoise| SensorNoise::new(n.linear_std, n.angular_std, seed);
    match nominal {
        AnyPlant::Fopdt(p) => {
            let params = p.params();
            let mut one = |c: FopdtParams, h: &HalfWidths| FopdtParams {
                gain: draw(c.gain, h.gain, f32::MIN, f32::MAX),
                time_constant_s: draw(
                    c.time_constant_s,
                    h.time_constant_s,
                    0.1 * c.time_constant_s,
                    f32::MAX,
                ),
                dead_time_s: draw(c.dead_time_s, h.dead_time_s, 0.0, MAX_DEAD_TIME_S),
            };
            let (l, a) = (
                one(params.linear, &intervals.linear),
                one(params.angular, &intervals.angular),
            );
            Fopdt::new(l, a)
                .and_then(|v| v.with_noise(reseed(p.noise())))
                .and_then(|v| v.with_controller(*p.controller_setup()))
                .ok()
                .map(AnyPlant::Fopdt)
        }
        AnyPlant::Sopdt(p) => {
            let params = p.params();
            let mut one = |c: SopdtParams, h: &HalfWidths| SopdtParams {
                gain: draw(c.gain, h.gain, f32::MIN, f32::MAX),
                time_constant_s: draw(
                    c.time_constant_s,
                    h.time_constant_s,
                    0.1 * c.time_constant_s,
                    f32::MAX,
                ),
                time_constant2_s: draw(c.time_constant2_s, h.time_constant2_s, 0.0, f32::MAX),
                dead_time_s: draw(c.dead_time_s, h.dead_time_s, 0.0, MAX_DEAD_TIME_S),
            };
            let (l, a) = (
                one(params.linear, &intervals.linear),
                one(params.angular, &intervals.angular),
            );
            Sopdt::new(l, a)
                .and_then(|v| v.with_noise(reseed(p.noise())))
                .and_then(|v| v.with_controller(*p.controller_setup()))
                .ok()
                .map(AnyPlant::Sopdt)
        }
        AnyPlant::Husky(_) | AnyPlant::MorseLike(_) => None,
    }
}

/// The `robust` training variants of `nominal` (seeds `TRAIN_VARIANT_SEED..`): the
/// Husky's operating conditions, or an identified `fopdt`/`sopdt` plant drawn within
/// `intervals`.
fn variants(
    nominal: &AnyPlant,
    robust: usize,
    intervals: Option<&Intervals>,
) -> Result<Vec<AnyPlant>, String> {
    let seeds = (0..robust as u64).map(|i| TRAIN_VARIANT_SEED + i);
    match (nominal, intervals) {
        (AnyPlant::Fopdt(_) | AnyPlant::Sopdt(_), Some(intervals)) => seeds
            .map(|seed| variant_within(nominal, seed, intervals))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| {
                "--robust: a draw within the --plant-config's [interval] is not a valid plant"
                    .to_string()
            }),
        (AnyPlant::Fopdt(_) | AnyPlant::Sopdt(_), None) => Err(format!(
            "--robust: a {} plant has variants only within the ±2σ intervals of an identified one: give --plant-config a file with an [interval] table (identify writes one)",
            nominal.name()
        )),
        _ => seeds
            .map(|seed| variant(nominal, seed))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| format!("--robust: the {} preset has no plant variants", nominal.name())),
    }
}

/// A training objective: every genome on every plant × route, one score per channel.
#[derive(Clone, Debug)]
pub struct Scenarios {
    nominal: AnyPlant,
    plants: Vec<AnyPlant>,
    routes: Vec<Route>,
    scalar: ScalarKind,
    kind: FitnessKind,
    worst_case: bool,
}

impl Scenarios {
    /// `kind` on `routes`, on the nominal plant (`robust == 0`) or on `robust` variants
    /// (seeds `TRAIN_VARIANT_SEED..`), averaged over routes, then over variants (or their
    /// worst, per channel, with `worst_case`).
    ///
    /// # Errors
    /// `robust > 0` on a preset that has no variants.
    pub fn new(
        nominal: AnyPlant,
        routes: RouteSet,
        scalar: ScalarKind,
        kind: FitnessKind,
        robust: usize,
        worst_case: bool,
        intervals: Option<&Intervals>,
    ) -> Result<Self, String> {
        let plants = if robust == 0 {
            vec![nominal]
        } else {
            variants(&nominal, robust, intervals)?
        };
        Ok(Self {
            nominal,
            plants,
            routes: routes.routes(),
            scalar,
            kind,
            worst_case,
        })
    }

    /// Fitness of one controller setup: per channel the mean over routes, then the mean
    /// (or the worst) over plants. Summed in `f64`, so that averaging unfit scores
    /// (`f32::MAX`) stays `f32::MAX` instead of overflowing to infinity.
    pub fn fitness(&self, config: &DualPidConfig<f32>) -> Fitness {
        let mut per_plant = self.plants.iter().map(|plant| {
            let mut sum = [0.0_f64; 2];
            for route in &self.routes {
                let f = score(self.kind, self.scalar, config, plant, route);
                sum[0] += f64::from(f.linear);
                sum[1] += f64::from(f.angular);
            }
            let n = self.routes.len().max(1) as f64;
            [sum[0] / n, sum[1] / n]
        });
        let Some(first) = per_plant.next() else {
            return unfit();
        };
        let (mut acc, mut count) = (first, 1.0_f64);
        for [linear, angular] in per_plant {
            count += 1.0;
            if self.worst_case {
                acc = [acc[0].max(linear), acc[1].max(angular)];
            } else {
                acc = [acc[0] + linear, acc[1] + angular];
            }
        }
        if !self.worst_case {
            acc = [acc[0] / count, acc[1] / count];
        }
        // Rounded back to f32, saturating: a mean of f32 values is at most f32::MAX.
        let back = |v: f64| v.min(f64::from(f32::MAX)) as f32;
        Fitness {
            linear: back(acc[0]),
            angular: back(acc[1]),
        }
    }
}

fn unfit() -> Fitness {
    Fitness {
        linear: UNFIT,
        angular: UNFIT,
    }
}

/// `kind` of `config` on `plant` and `route`, from rest.
pub fn score(
    kind: FitnessKind,
    scalar: ScalarKind,
    config: &DualPidConfig<f32>,
    plant: &AnyPlant,
    route: &Route,
) -> Fitness {
    let mut plant = *plant;
    match fitness::episode(scalar, config, &mut plant, route, Start::Rest, &mut ()) {
        Ok(report) => of_report(kind, &report),
        Err(_) => unfit(),
    }
}

fn of_report(kind: FitnessKind, report: &EpisodeReport) -> Fitness {
    Fitness {
        linear: kind.score(&report.linear),
        angular: kind.score(&report.angular),
    }
}

impl Objective for Scenarios {
    fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness> {
        let this = &*self;
        batch
            .par_iter()
            .map(|genome| {
                let config = fitness::config_for(&this.nominal, genome);
                this.fitness(&config)
            })
            .collect()
    }
}

/// The paper's AE of `config` on the test route, averaged over `count` unseen variants
/// (seeds `UNSEEN_VARIANT_SEED..`), or `None` on a preset without variants.
pub fn unseen_variant_ae(
    nominal: &AnyPlant,
    scalar: ScalarKind,
    config: &DualPidConfig<f32>,
    count: usize,
) -> Option<Fitness> {
    let plants = (0..count as u64)
        .map(|i| variant(nominal, UNSEEN_VARIANT_SEED + i))
        .collect::<Option<Vec<_>>>()?;
    let test = crate::routes::test();
    let scores: Vec<Fitness> = plants
        .par_iter()
        .map(|p| score(FitnessKind::Ae, scalar, config, p, &test))
        .collect();
    let n = scores.len().max(1) as f32;
    Some(Fitness {
        linear: scores.iter().map(|f| f.linear).sum::<f32>() / n,
        angular: scores.iter().map(|f| f.angular).sum::<f32>() / n,
    })
}
