//! EP+, the project's own evolutionary programming: the paper's EP with each of its known
//! weaknesses replaced by the textbook remedy.
//!
//! | paper's EP | EP+ | why |
//! |---|---|---|
//! | genes in linear units, mutation `value · N(0, 0.5)` halved while negative | genes in log units (the shared [`SearchBox`]), mutation additive there | scale-free: k_d ~ 1e-3 and k_p ~ 10 move by the same *factor*; a gain can never turn negative, so no halving hack; a gain at 0 is not stuck at 0 |
//! | one fixed step size | one step size per gene, self-adapted log-normally (Schwefel 1977; Bäck & Schwefel 1993: σ' = σ·exp(τ'·N + τ·N_i), τ' = 1/√(2n), τ = 1/√(2√n)) | large steps while far from an optimum, fine steps near it, without a schedule |
//! | (1, λ): the parent is replaced by its best child, even a worse one | (μ + λ) per channel, μ = 5 | keeps what was found and several basins at once |
//! | runs to the end once converged | restart of a channel after 10 generations without a 0.1 % gain | a converged pool wastes budget; the best ever is kept |
//!
//! By default it keeps the paper's per-channel reading (SPEC §1): the linear triples
//! compete on the linear score and the angular triples on the angular score, so every
//! evaluation serves two three-gene searches (on `husky` this beat one pool of whole
//! genomes selected on the sum, most clearly when training on dynamic routes; the switch
//! is [`EpPlusSettings::per_channel`]). Each pool's parents have `λ/μ` children each (EP's "every
//! parent mutates"), and a child's genome is the pairing of the i-th linear and the i-th
//! angular child. The result is the evaluated genome with the lowest sum of both scores,
//! not a pairing of triples never evaluated together: the channels interact through the
//! Husky's mixer when it saturates.

use super::optimizer::{BestTotal, Optimizer, TunerRng};
use super::space::{reflect, standard_normal, uniform_unit, SearchBox};
use super::warm_start::WarmStart;
use crate::genome::{Channel, Fitness, Genome};

/// EP+'s settings (defaults: see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpPlusSettings {
    /// Survivors per channel (μ).
    pub parents: usize,
    /// Children per generation (λ).
    pub offspring: usize,
    /// Size of a first (or restart) generation, uniform in the box.
    pub initial: usize,
    /// Size of a warm-started first generation (around known gains: no broad sample
    /// needed).
    pub warm_initial: usize,
    /// Spread (and first step size) of a warm-started first generation, unit-cube
    /// coordinates; replaces the warm start's own.
    pub warm_spread: f64,
    /// [`Self::per_channel`] of a warm-started run.
    pub warm_per_channel: bool,
    /// Step size of a new individual, unit-cube coordinates (0.1 = half a decade).
    pub initial_step: f64,
    /// Smallest step size (below it the pool has converged as far as AE can tell).
    pub min_step: f64,
    /// Largest step size.
    pub max_step: f64,
    /// Generations without a relative improvement of `tolerance` before a restart.
    pub patience: usize,
    /// Relative improvement that counts as progress.
    pub tolerance: f32,
    /// `true`: one pool per channel, each selected on its own channel's score (the paper's
    /// per-channel reading); `false`: one pool of whole genomes, selected on the sum.
    pub per_channel: bool,
}

impl Default for EpPlusSettings {
    fn default() -> Self {
        Self {
            parents: 5,
            offspring: 20,
            initial: 40,
            warm_initial: 30,
            warm_spread: 0.005,
            warm_per_channel: false,
            initial_step: 0.1,
            min_step: 1e-4,
            max_step: 0.5,
            patience: 10,
            tolerance: 1e-3,
            per_channel: true,
        }
    }
}

/// An individual of a pool: unit-cube coordinates with their own step sizes (only the
/// pool's genes are used), and the pool's score of the genome it was evaluated in.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Member {
    x: [f64; 6],
    step: [f64; 6],
    score: f32,
}

/// Which genes a pool evolves and which score selects them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// All six genes, selected on the sum of both channels.
    Joint,
    /// One channel's three genes, selected on that channel's score.
    Channel(Channel),
}

impl Role {
    fn genes(self) -> std::ops::Range<usize> {
        match self {
            Role::Joint => 0..6,
            Role::Channel(Channel::Linear) => 0..3,
            Role::Channel(Channel::Angular) => 3..6,
        }
    }

    fn score(self, fitness: &Fitness) -> f32 {
        match self {
            Role::Joint => fitness.total(),
            Role::Channel(c) => fitness.of(c),
        }
    }
}

#[derive(Clone, Debug)]
struct Pool {
    role: Role,
    members: Vec<Member>,
    best: f32,
    stalled: usize,
}

/// EP+ (see the module docs).
#[derive(Clone, Debug)]
pub struct EpPlus {
    settings: EpPlusSettings,
    space: SearchBox,
    pools: Vec<Pool>,
    /// The children last asked for, one member per pool each.
    pending: Vec<Vec<Member>>,
    best: BestTotal,
    /// The warm start not yet used (only the first generation is drawn around it;
    /// restarts are uniform, to explore).
    warm: Option<WarmStart>,
    experiments: usize,
}

impl EpPlus {
    /// A new run over `space`.
    pub fn new(settings: EpPlusSettings, space: SearchBox) -> Self {
        Self::with_pools(settings, space, settings.per_channel)
    }

    fn with_pools(settings: EpPlusSettings, space: SearchBox, per_channel: bool) -> Self {
        let roles = if per_channel {
            vec![
                Role::Channel(Channel::Linear),
                Role::Channel(Channel::Angular),
            ]
        } else {
            vec![Role::Joint]
        };
        Self {
            settings,
            space,
            pools: roles
                .into_iter()
                .map(|role| Pool {
                    role,
                    members: Vec::new(),
                    best: f32::INFINITY,
                    stalled: 0,
                })
                .collect(),
            pending: Vec::new(),
            best: BestTotal::default(),
            warm: None,
            experiments: 0,
        }
    }

    /// This run with its first generation drawn around `warm` (see
    /// [`super::warm_start`]) with the settings' `warm_*` values: on the Husky
    /// (`compare --init simc`, seeds 1–5) one pool of whole genomes selected on the sum
    /// beat the per-channel pools from a warm start at every budget (100 evaluations:
    /// median train AE 0.02555 against 0.02580; 2000: 0.02532 against 0.02557): near an
    /// optimum the channels' coupling through the mixer decides, and per-channel selection
    /// lets the linear pool buy its AE with the angular one's. A spread of 0.005 (0.03
    /// decade) beat 0.02, 0.01 and 0.003 at 100 evaluations. Restarts stay uniform.
    #[must_use]
    pub fn with_warm_start(self, warm: WarmStart) -> Self {
        let s = self.settings;
        let mut out = Self::with_pools(s, self.space, s.warm_per_channel);
        out.experiments = warm.experiments;
        out.warm = Some(WarmStart {
            spread: s.warm_spread,
            ..warm
        });
        out
    }

    fn child(
        &self,
        pool: &Pool,
        index: usize,
        fresh: ([f64; 6], f64),
        rng: &mut TunerRng,
    ) -> Member {
        let s = &self.settings;
        let Some(parent) = pool.members.get(index % pool.members.len().max(1)) else {
            return Member {
                x: fresh.0,
                step: [fresh.1; 6],
                score: f32::INFINITY,
            };
        };
        let genes = pool.role.genes();
        let n = genes.len().max(1) as f64;
        let tau_global = 1.0 / (2.0 * n).sqrt();
        let tau_gene = 1.0 / (2.0 * n.sqrt()).sqrt();
        let common = tau_global * standard_normal(rng);
        let mut child = *parent;
        for (x, step) in child
            .x
            .iter_mut()
            .zip(child.step.iter_mut())
            .skip(genes.start)
            .take(genes.len())
        {
            *step = (*step * (common + tau_gene * standard_normal(rng)).exp())
                .clamp(s.min_step, s.max_step);
            *x = reflect(*x + *step * standard_normal(rng));
        }
        child.score = f32::INFINITY;
        child
    }
}

impl Optimizer for EpPlus {
    fn ask(&mut self, rng: &mut TunerRng) -> Vec<Genome> {
        let restarting = self.pools.iter().all(|p| p.members.is_empty());
        let warm = if restarting { self.warm.take() } else { None };
        let n = match (restarting, warm) {
            (true, Some(_)) => self.settings.warm_initial,
            (true, None) => self.settings.initial,
            (false, _) => self.settings.offspring,
        };
        let mut pending = Vec::with_capacity(n);
        let mut batch = Vec::with_capacity(n);
        for i in 0..n {
            // Always drawn, used only by a pool that is (re)starting: the stream of draws
            // does not depend on which pool restarts.
            let fresh = match &warm {
                Some(w) => (w.point(i, rng), w.spread),
                None => (uniform_unit(rng), self.settings.initial_step),
            };
            let mut x = fresh.0;
            let mut children = Vec::with_capacity(self.pools.len());
            for pool in &self.pools {
                let child = self.child(pool, i, fresh, rng);
                let genes = pool.role.genes();
                for (slot, value) in x
                    .iter_mut()
                    .zip(child.x)
                    .skip(genes.start)
                    .take(genes.len())
                {
                    *slot = value;
                }
                children.push(child);
            }
            batch.push(match &warm {
                Some(w) => w.genome_at(i, &x, &self.space),
                None => self.space.genome(&x),
            });
            pending.push(children);
        }
        self.pending = pending;
        batch
    }

    fn tell(&mut self, batch: &[Genome], fitness: &[Fitness]) {
        for (genome, fit) in batch.iter().zip(fitness) {
            self.best.offer(genome, fit);
        }
        let s = self.settings;
        for (slot, pool) in self.pools.iter_mut().enumerate() {
            if pool.members.is_empty() {
                pool.best = f32::INFINITY;
                pool.stalled = 0;
            }
            for (children, fit) in self.pending.iter().zip(fitness) {
                if let Some(child) = children.get(slot) {
                    let mut child = *child;
                    child.score = pool.role.score(fit);
                    pool.members.push(child);
                }
            }
            // (μ + λ): parents and children compete; stable, so ties keep parents first.
            pool.members.sort_by(|a, b| a.score.total_cmp(&b.score));
            pool.members.truncate(s.parents.max(1));
            let now = pool.members.first().map_or(f32::INFINITY, |m| m.score);
            if now < pool.best * (1.0 - s.tolerance) || !pool.best.is_finite() {
                pool.best = now;
                pool.stalled = 0;
            } else {
                pool.stalled += 1;
            }
            if pool.stalled >= s.patience {
                pool.members.clear();
            }
        }
    }

    fn best(&self) -> Option<(Genome, Fitness)> {
        self.best.get()
    }

    fn experiment_evaluations(&self) -> usize {
        self.experiments
    }
}
