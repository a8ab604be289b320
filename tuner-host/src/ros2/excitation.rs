//! The open-loop excitation of `ros2 excite`: a step sequence per channel, made for
//! `identify` and for a robot in a room.
//!
//! Each channel is a string of *doublets*: `+a` held `h`, `−a` held `h`, then zero held
//! `h0`, with the sign of the first half, the level `a` (a third, two thirds or all of
//! the amplitude, each level once per three doublets, in a seeded order) and the holds
//! drawn from the seed. A doublet's steps are `a`, `2a` and `a`, in both directions, so
//! the log holds changes of every size identify's gates count; and the two halves of a
//! linear doublet cancel, so the plan's straight-line travel never exceeds one half,
//! `a · h` (2.4 m at most at the defaults, 0.8 m/s for 3 s), wherever in the sequence it stops. The channels use
//! different holds (linear: 1, 1.5, 2, 3 × `--hold`; angular: 1.2, 1.7, 2.3, 2.8 ×), so
//! their steps seldom coincide and one channel's fit does not see the other's steps as
//! its own. The plan starts and ends with a second at rest.

use crate::search::optimizer::TunerRng;
use pid_nostd::Twist;
use plant_model::SAMPLE_TIME_S;
use rand_core::{RngCore, SeedableRng};

/// Holds of the linear channel, in units of `--hold`.
const LINEAR_HOLDS: [f32; 4] = [1.0, 1.5, 2.0, 3.0];
/// Holds of the angular channel, in units of `--hold`.
const ANGULAR_HOLDS: [f32; 4] = [1.2, 1.7, 2.3, 2.8];
/// Levels, as fractions of the amplitude.
const LEVELS: [f32; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];
/// At rest before the first step and after the last, s.
pub const REST_S: f32 = 1.0;

/// What the excitation is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// Length, s (the rests included).
    pub seconds: f32,
    /// Largest |command| per channel, m/s and rad/s.
    pub amplitude: Twist<f32>,
    /// Shortest hold, s.
    pub hold_s: f32,
    /// Seed of the levels' order, the signs and the holds.
    pub seed: u64,
}

impl Plan {
    /// The shortest plan `ros2 excite` runs: identify's held-out part (the last 30 %)
    /// needs three command changes per channel, and a doublet of the longest holds
    /// (3 × `--hold` each) takes 9 holds for its three; 36 holds make the held-out part
    /// 11 holds long.
    pub fn min_seconds(&self) -> f32 {
        2.0 * REST_S + 36.0 * self.hold_s
    }

    /// The commands, one per 20 ms period.
    pub fn commands(&self) -> Vec<Twist<f32>> {
        let periods = periods_of(self.seconds);
        let rest = periods.min(periods_of(REST_S));
        let inner = periods.saturating_sub(2 * rest);
        let mut rng = TunerRng::seed_from_u64(self.seed);
        let linear = channel(
            self.amplitude.linear,
            self.hold_s,
            &LINEAR_HOLDS,
            inner,
            &mut rng,
        );
        let angular = channel(
            self.amplitude.angular,
            self.hold_s,
            &ANGULAR_HOLDS,
            inner,
            &mut rng,
        );
        let zero = Twist::new(0.0, 0.0);
        let mut out = vec![zero; rest];
        out.extend(linear.iter().zip(&angular).map(|(&l, &a)| Twist::new(l, a)));
        out.resize(periods, zero);
        out
    }
}

/// The farthest the plan's linear command carries the robot from its start in a straight
/// line, m (the integral of the command; turning makes the real path no longer).
pub fn travel_m(commands: &[Twist<f32>]) -> f32 {
    let mut x = 0.0_f32;
    let mut far = 0.0_f32;
    for c in commands {
        x += c.linear * SAMPLE_TIME_S;
        far = far.max(x.abs());
    }
    far
}

fn periods_of(seconds: f32) -> usize {
    // A plan is at most minutes long: the cast cannot truncate a real value.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = (seconds / SAMPLE_TIME_S).round().max(0.0) as usize;
    n
}

/// A uniform index below `n` (n ≤ 4 here: the modulo bias is 2⁻⁶⁰).
fn pick(rng: &mut TunerRng, n: usize) -> usize {
    usize::try_from(rng.next_u64() % n as u64).unwrap_or(0)
}

/// One channel's doublets, `len` periods.
fn channel(
    amplitude: f32,
    hold_s: f32,
    holds: &[f32; 4],
    len: usize,
    rng: &mut TunerRng,
) -> Vec<f32> {
    let mut out = Vec::with_capacity(len + 1000);
    let mut order = LEVELS;
    while out.len() < len {
        // Each level once per three doublets, in a drawn order (Fisher–Yates).
        for i in (1..order.len()).rev() {
            order.swap(i, pick(rng, i + 1));
        }
        for level in order {
            let sign = if rng.next_u64() & 1 == 0 { 1.0 } else { -1.0 };
            let a = sign * level * amplitude;
            let hold = |rng: &mut TunerRng| {
                periods_of(holds.get(pick(rng, holds.len())).copied().unwrap_or(1.0) * hold_s)
                    .max(1)
            };
            let h = hold(rng);
            let h0 = hold(rng);
            out.extend(std::iter::repeat_n(a, h));
            out.extend(std::iter::repeat_n(-a, h));
            out.extend(std::iter::repeat_n(0.0, h0));
        }
    }
    out.truncate(len);
    out
}

#[cfg(test)]
#[allow(clippy::expect_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        Plan {
            seconds: 60.0,
            amplitude: Twist::new(0.8, 0.8),
            hold_s: 1.0,
            seed: 7,
        }
    }

    fn changes(u: &[f32], from: usize, to: usize) -> usize {
        u[from..to].windows(2).filter(|w| w[0] != w[1]).count()
    }

    #[test]
    fn the_plan_rests_at_both_ends_stays_within_its_amplitude_and_repeats() {
        let c = plan().commands();
        assert_eq!(c.len(), 3000);
        let rest = periods_of(REST_S);
        assert!(c[..rest]
            .iter()
            .chain(&c[c.len() - rest..])
            .all(|t| *t == Twist::new(0.0, 0.0)));
        assert!(c
            .iter()
            .all(|t| t.linear.abs() <= 0.8 && t.angular.abs() <= 0.8));
        assert_eq!(c, plan().commands());
        let other = Plan { seed: 8, ..plan() }.commands();
        assert_ne!(c, other);
    }

    #[test]
    fn both_parts_of_identify_split_see_steps_on_both_channels() {
        for seed in 0..20 {
            let p = Plan { seed, ..plan() };
            let c = p.commands();
            let split = c.len() * 7 / 10;
            for u in [
                c.iter().map(|t| t.linear).collect::<Vec<_>>(),
                c.iter().map(|t| t.angular).collect(),
            ] {
                assert!(changes(&u, 0, split) >= 6, "seed {seed}");
                assert!(changes(&u, split, u.len()) >= 3, "seed {seed}");
            }
            // Also at the shortest length it allows.
            let short = Plan {
                seconds: p.min_seconds(),
                ..p
            }
            .commands();
            let split = short.len() * 7 / 10;
            for u in [
                short.iter().map(|t| t.linear).collect::<Vec<_>>(),
                short.iter().map(|t| t.angular).collect(),
            ] {
                assert!(changes(&u, split, u.len()) >= 3, "seed {seed} short");
            }
        }
    }

    #[test]
    fn the_doublets_keep_the_robot_within_one_half_of_a_doublet() {
        for seed in 0..20 {
            let c = Plan { seed, ..plan() }.commands();
            // Longest half: 3 s at 0.8 m/s.
            assert!(travel_m(&c) <= 2.4 + 1e-3, "seed {seed}: {}", travel_m(&c));
        }
    }
}
