//! Many genomes at once: the from-rest evaluations of a batch run [`LANES`] at a time in
//! lockstep ([`plant_model::run_episodes_ae`]: scored by their AE alone, the only metric a
//! search reads), each lane bit for bit the episode it would be alone, so the processor overlaps the lanes' independent chains of arithmetic (a lone
//! closed loop is one long dependency chain: latency-bound).
//!
//! Threads: the batch is cut into one contiguous part per thread of the current rayon pool
//! and each part into lane groups, so two threads get equal work even for experiment 3's
//! 20 genomes (two parts of 10: 8 + 2 lanes each). The grouping changes only the speed:
//! no lane sees another, so the results are the same bytes for any thread count.

use crate::evaluation::episode::{ScalarKind, UNFIT};
use crate::genome::Fitness;
use pid_nostd::fixed::types::I16F16;
use pid_nostd::{DualPid, DualPidConfig, DualPidLanes, Scalar};
use plant_model::{AnyPlant, FopdtLanes, LanePlants, Route};
use rayon::prelude::*;

mod isa;
pub use isa::{LaneIsa, ISA_VARIABLE};

/// Episodes run together. Eight `f32` lanes are two SSE registers on x86-64, and as many
/// interleaved chains as the Husky's substep loop needs to hide its latency.
pub const LANES: usize = 8;

/// The fitness of every configuration from rest on `route`, in order: for each, exactly
/// what [`ClosedLoop::fitness_from_rest`](crate::evaluation::ClosedLoop::fitness_from_rest)
/// gives ([`UNFIT`] for a
/// configuration the scalar type cannot represent). Runs on the current rayon pool, on
/// the widest instructions this processor has ([`LaneIsa::best`]).
pub fn fitness_from_rest(
    scalar: ScalarKind,
    plant: &AnyPlant,
    configs: &[DualPidConfig<f32>],
    route: &Route,
) -> Vec<Fitness> {
    fitness_from_rest_on(LaneIsa::best(), scalar, plant, configs, route)
}

/// [`fitness_from_rest`] on the instruction set `isa`: the same bits for every `isa`
/// (what `tests/suite/lanes_isa.rs` checks).
pub fn fitness_from_rest_on(
    isa: LaneIsa,
    scalar: ScalarKind,
    plant: &AnyPlant,
    configs: &[DualPidConfig<f32>],
    route: &Route,
) -> Vec<Fitness> {
    let threads = rayon::current_num_threads().max(1);
    let part = configs.len().div_ceil(threads).max(1);
    let groups: Vec<&[DualPidConfig<f32>]> = configs
        .chunks(part)
        .flat_map(|part| part.chunks(LANES))
        .collect();
    groups
        .par_iter()
        .with_max_len(1)
        .flat_map_iter(|group| group_fitness(isa, scalar, plant, group, route))
        .collect()
}

/// One group of at most [`LANES`] configurations, on the narrowest lane count that holds it.
fn group_fitness(
    isa: LaneIsa,
    scalar: ScalarKind,
    plant: &AnyPlant,
    group: &[DualPidConfig<f32>],
    route: &Route,
) -> Vec<Fitness> {
    match group.len() {
        0 => Vec::new(),
        1 => on_scalar::<1>(isa, scalar, plant, group, route),
        2 => on_scalar::<2>(isa, scalar, plant, group, route),
        3 | 4 => on_scalar::<4>(isa, scalar, plant, group, route),
        _ => on_scalar::<LANES>(isa, scalar, plant, group, route),
    }
}

fn on_scalar<const L: usize>(
    isa: LaneIsa,
    scalar: ScalarKind,
    plant: &AnyPlant,
    group: &[DualPidConfig<f32>],
    route: &Route,
) -> Vec<Fitness> {
    match scalar {
        ScalarKind::F32 => on_plant::<f32, L>(isa, plant, group, route),
        ScalarKind::I16f16 => on_plant::<I16F16, L>(isa, plant, group, route),
    }
}

/// The plant's concrete type, so that its step inlines into the lockstep loop; `fopdt`'s
/// lanes as one structure of arrays ([`FopdtLanes`]).
fn on_plant<T: OnLanes, const L: usize>(
    isa: LaneIsa,
    plant: &AnyPlant,
    group: &[DualPidConfig<f32>],
    route: &Route,
) -> Vec<Fitness> {
    match plant {
        AnyPlant::Husky(p) => run::<T, _, L>(isa, [*p; L], group, route),
        AnyPlant::MorseLike(p) => run::<T, _, L>(isa, [*p; L], group, route),
        AnyPlant::Fopdt(p) => match FopdtLanes::from_rest(&[*p; L]) {
            Some(lanes) => run::<T, _, L>(isa, lanes, group, route),
            None => run::<T, _, L>(isa, [*p; L], group, route),
        },
        AnyPlant::Sopdt(p) => run::<T, _, L>(isa, [*p; L], group, route),
    }
}

/// `group` (at most `L`) in `L` lanes on `plants`; spare lanes repeat a valid controller
/// and are dropped, as are the lanes of configurations that do not build.
fn run<T: OnLanes, P: LanePlants<L>, const L: usize>(
    isa: LaneIsa,
    mut plants: P,
    group: &[DualPidConfig<f32>],
    route: &Route,
) -> Vec<Fitness> {
    let built: Vec<Option<DualPid<T>>> = group
        .iter()
        .map(|config| DualPid::new(config.map(T::from_f32)).ok())
        .collect();
    let Some(spare) = built.iter().flatten().next().copied() else {
        return vec![unfit(); group.len()];
    };
    let mut lanes = built.iter().map(|pid| pid.unwrap_or(spare));
    let mut controllers: [DualPid<T>; L] = core::array::from_fn(|_| lanes.next().unwrap_or(spare));
    let scores = match T::lanes(&controllers) {
        Some(mut lanes) => isa::run_episodes_ae(isa, &mut lanes, &mut plants, route),
        None => plant_model::run_episodes_ae(&mut controllers, &mut plants, route),
    };
    built
        .iter()
        .zip(&scores)
        .map(|(pid, ae)| match pid {
            Some(_) => Fitness {
                linear: ae.reported_linear(),
                angular: ae.reported_angular(),
            },
            None => unfit(),
        })
        .collect()
}

/// The controllers on vector lanes where the scalar type has them (`f32`), else `None`
/// (one controller after the other).
trait OnLanes: Scalar {
    fn lanes<const L: usize>(pids: &[DualPid<Self>; L]) -> Option<DualPidLanes<L>>;
}

impl OnLanes for f32 {
    fn lanes<const L: usize>(pids: &[DualPid<f32>; L]) -> Option<DualPidLanes<L>> {
        DualPidLanes::from_lanes(pids)
    }
}

impl OnLanes for I16F16 {
    fn lanes<const L: usize>(_: &[DualPid<I16F16>; L]) -> Option<DualPidLanes<L>> {
        None
    }
}

fn unfit() -> Fitness {
    Fitness {
        linear: UNFIT,
        angular: UNFIT,
    }
}
