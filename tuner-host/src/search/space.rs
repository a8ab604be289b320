//! The search box the box-based algorithms (GA, PSO, random search, EP+) share, and the
//! draws they make in it.

use super::optimizer::TunerRng;
use crate::genome::Genome;
use rand_distr::{Distribution, StandardUniform};

/// The search box of GA, PSO, random search and EP+: each gene log-uniform between
/// `lower` and `upper`. Those algorithms search the unit cube `[0, 1]^6`, mapped gene by
/// gene onto the box's logarithm, so all of them see the same space and none is helped
/// by the orders of magnitude between k_p, k_i and k_d (the paper's complaint about its
/// additive mutation). The paper's EP keeps its own initial box (its algorithm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchBox {
    /// Smallest value of each gene (> 0).
    pub lower: [f64; 6],
    /// Largest value of each gene (> lower).
    pub upper: [f64; 6],
}

impl Default for SearchBox {
    /// The paper's initial box scaled up 1000 times (k_p <= 1000, k_i <= 100, k_d <= 10,
    /// both channels), reaching down six decades (k_p >= 1e-3, k_i >= 1e-4, k_d >= 1e-5,
    /// gains that act as 0): it holds the paper's gains, the classical rules' gains on every
    /// preset with room to spare, and gains far beyond what the effort limits can use.
    /// (100 times was tried first: the Husky's best k_i sat on its upper face.)
    fn default() -> Self {
        let upper = super::ep::INITIAL_UPPER.map(|u| u * 1000.0);
        Self {
            lower: upper.map(|u| u * 1e-6),
            upper,
        }
    }
}

impl SearchBox {
    /// The genome at unit-cube point `x` (each coordinate clamped to `[0, 1]`).
    pub fn genome(&self, x: &[f64; 6]) -> Genome {
        let mut genes = [0.0; 6];
        for (((gene, &xi), &lo), &hi) in genes.iter_mut().zip(x).zip(&self.lower).zip(&self.upper) {
            let t = xi.clamp(0.0, 1.0);
            *gene = (lo.ln() + t * (hi.ln() - lo.ln())).exp();
        }
        Genome(genes)
    }

    /// The unit-cube point of `genome` (clamped into the box).
    pub fn unit(&self, genome: &Genome) -> [f64; 6] {
        let mut x = [0.0; 6];
        for (((xi, &gene), &lo), &hi) in x
            .iter_mut()
            .zip(&genome.0)
            .zip(&self.lower)
            .zip(&self.upper)
        {
            let g = gene.clamp(lo, hi);
            *xi = (g.ln() - lo.ln()) / (hi.ln() - lo.ln());
        }
        x
    }
}

/// A point uniform in the unit cube, coordinates drawn in order.
pub fn uniform_unit(rng: &mut TunerRng) -> [f64; 6] {
    let mut x = [0.0; 6];
    for xi in &mut x {
        *xi = StandardUniform.sample(rng);
    }
    x
}

/// One draw of N(0, 1).
pub fn standard_normal(rng: &mut TunerRng) -> f64 {
    rand_distr::StandardNormal.sample(rng)
}

/// Folds a coordinate back into `[0, 1]` (mirror at the walls), so that the walls neither
/// absorb nor pile up individuals.
pub fn reflect(x: f64) -> f64 {
    let y = x.rem_euclid(2.0);
    if y > 1.0 {
        2.0 - y
    } else {
        y
    }
}
