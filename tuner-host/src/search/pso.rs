//! Global-best particle swarm optimization over the shared [`SearchBox`] (unit cube,
//! log-scaled genes).
//!
//! - Inertia w = 0.729 and acceleration c1 = c2 = 1.49445: Eberhart & Shi, "Comparing
//!   inertia weights and constriction factors in particle swarm optimization", CEC 2000
//!   (the constriction coefficients written as an inertia weight).
//! - Velocity clamped to ±V_max per coordinate with V_max = the coordinate's range
//!   (X_max), the setting Eberhart & Shi recommend with these coefficients.
//! - Bounds: a coordinate that leaves `[0, 1]` is put on the boundary and its velocity
//!   component set to 0 ("absorbing walls", Robinson & Rahmat-Samii, IEEE Trans. Antennas
//!   Propag. 2004), so no evaluation is ever spent outside the box.
//! - Initial velocity: half the way to a second uniform point, `(u − x)/2` (Standard PSO
//!   2007), so the first move stays in the box on average.
//! - 20 particles (our choice within the customary 20–50), 100 iterations at the
//!   `compare` budget of 2000 evaluations.
//!
//! The swarm's fitness is the sum of both channels' scores; the reported best is the
//! evaluated genome with the lowest sum (the swarm's global best).

use super::optimizer::{BestTotal, Optimizer, TunerRng};
use super::space::{uniform_unit, SearchBox};
use super::warm_start::WarmStart;
use crate::genome::{Fitness, Genome};
use rand_distr::{Distribution, StandardUniform};

/// The PSO's settings (defaults: see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsoSettings {
    /// Number of particles.
    pub particles: usize,
    /// Inertia weight w.
    pub inertia: f64,
    /// Cognitive coefficient c1 (towards the particle's own best).
    pub cognitive: f64,
    /// Social coefficient c2 (towards the swarm's best).
    pub social: f64,
    /// Largest speed per coordinate, in unit-cube coordinates per iteration.
    pub max_velocity: f64,
}

impl Default for PsoSettings {
    fn default() -> Self {
        Self {
            particles: 20,
            inertia: 0.729,
            cognitive: 1.494_45,
            social: 1.494_45,
            max_velocity: 1.0,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Particle {
    x: [f64; 6],
    v: [f64; 6],
    best_x: [f64; 6],
    best_score: f32,
}

/// The global-best PSO.
#[derive(Clone, Debug)]
pub struct Pso {
    settings: PsoSettings,
    space: SearchBox,
    swarm: Vec<Particle>,
    global: Option<([f64; 6], f32)>,
    best: BestTotal,
    warm: Option<WarmStart>,
    /// `true` until the first swarm has been asked for.
    first: bool,
}

impl Pso {
    /// A new run over `space`.
    pub fn new(settings: PsoSettings, space: SearchBox) -> Self {
        Self {
            settings,
            space,
            swarm: Vec::new(),
            global: None,
            best: BestTotal::default(),
            warm: None,
            first: true,
        }
    }

    /// This run with its first swarm drawn around `warm` (see [`super::warm_start`]):
    /// particle 0 at the known gains, the others around them, each with an initial
    /// velocity of half the way to a second point around them (the uniform start's rule,
    /// on the warm start's scale).
    #[must_use]
    pub fn with_warm_start(mut self, warm: WarmStart) -> Self {
        self.warm = Some(warm);
        self
    }
}

impl Optimizer for Pso {
    fn ask(&mut self, rng: &mut TunerRng) -> Vec<Genome> {
        if self.swarm.is_empty() {
            let warm = self.warm;
            self.swarm = (0..self.settings.particles)
                .map(|i| {
                    let (x, u) = match &warm {
                        Some(w) => (w.point(i, rng), w.point(i + 1, rng)),
                        None => (uniform_unit(rng), uniform_unit(rng)),
                    };
                    let mut v = [0.0; 6];
                    for ((vi, xi), ui) in v.iter_mut().zip(&x).zip(&u) {
                        *vi = 0.5 * (ui - xi);
                    }
                    Particle {
                        x,
                        v,
                        best_x: x,
                        best_score: f32::INFINITY,
                    }
                })
                .collect();
        } else {
            let s = self.settings;
            let global = self.global.map(|(x, _)| x);
            for p in &mut self.swarm {
                let g = global.unwrap_or(p.best_x);
                for d in 0..6 {
                    let r1: f64 = StandardUniform.sample(rng);
                    let r2: f64 = StandardUniform.sample(rng);
                    let (Some(x), Some(v), Some(pb), Some(gb)) =
                        (p.x.get_mut(d), p.v.get_mut(d), p.best_x.get(d), g.get(d))
                    else {
                        continue;
                    };
                    let nv =
                        s.inertia * *v + s.cognitive * r1 * (pb - *x) + s.social * r2 * (gb - *x);
                    *v = nv.clamp(-s.max_velocity, s.max_velocity);
                    *x += *v;
                    if !(0.0..=1.0).contains(x) {
                        *x = x.clamp(0.0, 1.0);
                        *v = 0.0;
                    }
                }
            }
        }
        let first = std::mem::replace(&mut self.first, false);
        self.swarm
            .iter()
            .enumerate()
            .map(|(i, p)| match (&self.warm, first) {
                (Some(w), true) => w.genome_at(i, &p.x, &self.space),
                _ => self.space.genome(&p.x),
            })
            .collect()
    }

    fn tell(&mut self, batch: &[Genome], fitness: &[Fitness]) {
        for ((p, genome), fit) in self.swarm.iter_mut().zip(batch).zip(fitness) {
            self.best.offer(genome, fit);
            let score = fit.total();
            if score < p.best_score {
                p.best_score = score;
                p.best_x = p.x;
            }
            if self.global.is_none_or(|(_, g)| score < g) {
                self.global = Some((p.x, score));
            }
        }
    }

    fn best(&self) -> Option<(Genome, Fitness)> {
        self.best.get()
    }

    fn experiment_evaluations(&self) -> usize {
        self.warm.map_or(0, |w| w.experiments)
    }
}
