//! The episode runner a search uses: `L` episodes from rest in lockstep scored by their AE
//! alone, every lane's values kept as a structure of arrays (one array per channel), so
//! that scoring, the divergence check and the hand-over to the controllers and plants are
//! vector operations across the lanes. Each lane does exactly what `episode.rs`'s runner
//! does for it (the same divergence test, the same sums in the same order), so its AE is
//! bit for bit the one [`run_episode`](crate::run_episode)'s report gives.

use crate::episode::valid;
use crate::lanes::blend;
use crate::metrics::{mean, AverageError};
use crate::{LaneControllers, LanePlants, Route, DIVERGED_ERROR};
use pid_nostd::Twist;

/// `L` episodes from rest in lockstep, as [`run_episodes`](crate::run_episodes), scored by
/// their AE only: for each lane, the `ae` and `diverged` of the report
/// [`run_episodes`](crate::run_episodes) gives, bit for bit (the same sums in the same
/// order), without the other metrics. What a search needs per candidate, at a fraction of
/// the scoring work. The controllers are `L` [`DualPid`](pid_nostd::DualPid)s or, faster,
/// a [`DualPidLanes`](pid_nostd::DualPidLanes) (the same update on all lanes at once); the
/// plants are `L` [`Plant`](crate::Plant)s (`[P; L]`) or a structure of arrays stepping
/// them all at once ([`FopdtLanes`](crate::FopdtLanes)); see [`LanePlants`].
// Inlined into the caller (as are the controllers' and plants' lane steps) so that a
// caller compiled for wider vectors (the tuner's AVX2 instance) compiles the whole loop
// for them; there is one caller per instance.
#[inline(always)]
pub fn run_episodes_ae<C: LaneControllers<L>, P: LanePlants<L>, const L: usize>(
    controllers: &mut C,
    plants: &mut P,
    route: &Route,
) -> [AverageError; L] {
    plants.reset_lanes();
    controllers.reset();
    let mut y = Twist::new([0.0; L], [0.0; L]);
    let mut sum_abs = Twist::new([0.0; L], [0.0; L]);
    let mut diverged = [false; L];
    let mut count = 0usize;
    let mut next = Twist::new([0.0; L], [0.0; L]);

    for (_, r) in route.setpoints() {
        // `y_k` checked for divergence (once diverged, a lane stays so), then scored: as
        // `r_k + DIVERGED_ERROR` after divergence.
        let lanes = diverged.iter_mut().zip(&y.linear).zip(&y.angular);
        for ((diverged, &linear), &angular) in lanes {
            *diverged |= !valid(Twist::new(linear, angular));
        }
        score(&mut sum_abs.linear, r.linear, &y.linear, &diverged);
        score(&mut sum_abs.angular, r.angular, &y.angular, &diverged);
        count += 1;

        let active = diverged.map(|d| !d);
        let commands = controllers.update_lanes(r, &y, &active);
        plants.step_lanes_soa(&commands, &active, &mut next);
        blend(&active, &next.linear, &mut y.linear);
        blend(&active, &next.angular, &mut y.angular);
    }
    let mut out = [AverageError {
        linear: 0.0,
        angular: 0.0,
        diverged: false,
    }; L];
    let lanes = out.iter_mut().zip(diverged).zip(sum_abs.linear);
    for (i, (((ae, diverged), linear), angular)) in lanes.zip(sum_abs.angular).enumerate() {
        let at = |lanes: &[f32; L]| lanes.get(i).copied().unwrap_or(0.0);
        let last = Twist::new(at(&y.linear), at(&y.angular));
        *ae = AverageError {
            linear: mean(linear, count),
            angular: mean(angular, count),
            diverged: diverged || !valid(last),
        };
    }
    out
}

/// One channel's `Σ|r − y|` on every lane, `y` counted as `r + DIVERGED_ERROR` on a
/// diverged lane.
#[inline(always)]
fn score<const L: usize>(sum: &mut [f32; L], r: f32, y: &[f32; L], diverged: &[bool; L]) {
    let mut scored = *y;
    blend(diverged, &[r + DIVERGED_ERROR; L], &mut scored);
    for (sum, &y) in sum.iter_mut().zip(&scored) {
        *sum += libm::fabsf(r - y);
    }
}
