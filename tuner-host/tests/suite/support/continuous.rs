//! Logs from a plant simulated in continuous time, sharing nothing with the tool's own
//! discretisation: a first-order lag with dead time per channel, integrated exactly
//! (the exponential solution) between breakpoints on a 1 ms grid, every delayed command
//! change and every measurement time; the input optionally clamped (a saturating
//! actuator) and disturbed (an Ornstein–Uhlenbeck input disturbance on the 1 ms grid).
#![allow(dead_code, clippy::unwrap_used, clippy::indexing_slicing)]

use pid_nostd::Twist;
use std::fmt::Write as _;

/// One channel's truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lag {
    pub gain: f64,
    pub time_constant_s: f64,
    pub dead_time_s: f64,
}

/// The review's truth (issue 27): linear K 0.95, τ 0.25 s, θ 70 ms; angular K 0.80,
/// τ 0.15 s, θ 50 ms.
pub const TRUTH: Twist<Lag> = Twist {
    linear: Lag {
        gain: 0.95,
        time_constant_s: 0.25,
        dead_time_s: 0.07,
    },
    angular: Lag {
        gain: 0.80,
        time_constant_s: 0.15,
        dead_time_s: 0.05,
    },
};

/// Seeded normal numbers (Box–Muller on SplitMix64).
pub struct Normal(plant_model::noise::SplitMix64);

impl Normal {
    pub fn new(seed: u64) -> Self {
        Self(plant_model::noise::SplitMix64::new(seed))
    }
    pub fn sample(&mut self) -> f64 {
        let u1 = ((self.0.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        let u2 = (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The plant: both channels, advanced on demand.
pub struct Robot {
    truth: Twist<Lag>,
    /// |input| limit after the disturbance (saturation), if any.
    pub limit: Option<f64>,
    /// Input disturbance: (std, correlation time s), if any.
    pub disturbance: Option<(f64, f64)>,
    rng: Normal,
    d: Twist<f64>,
    now: f64,
    state: Twist<f64>,
    /// Command changes `(t, u)`; before the first, `pre`.
    commands: Vec<(f64, Twist<f64>)>,
    pre: Twist<f64>,
}

impl Robot {
    /// At rest at t = 0 under `pre` held forever before (steady: a cruising robot).
    pub fn new(truth: Twist<Lag>, pre: Twist<f64>, seed: u64) -> Self {
        Self {
            truth,
            limit: None,
            disturbance: None,
            rng: Normal::new(seed),
            d: Twist::new(0.0, 0.0),
            now: 0.0,
            state: Twist::new(
                truth.linear.gain * pre.linear,
                truth.angular.gain * pre.angular,
            ),
            commands: Vec::new(),
            pre,
        }
    }

    /// The command from `t` (>= every earlier command's time) on.
    pub fn command(&mut self, t: f64, u: Twist<f64>) {
        let last = self.commands.last().map_or(self.pre, |c| c.1);
        if last != u {
            self.commands.push((t, u));
        }
    }

    fn input_at(&self, t: f64, linear: bool) -> f64 {
        let theta = if linear {
            self.truth.linear.dead_time_s
        } else {
            self.truth.angular.dead_time_s
        };
        let at = t - theta;
        let i = self.commands.partition_point(|c| c.0 <= at);
        let u = i
            .checked_sub(1)
            .and_then(|i| self.commands.get(i))
            .map_or(self.pre, |c| c.1);
        let (u, d) = if linear {
            (u.linear, self.d.linear)
        } else {
            (u.angular, self.d.angular)
        };
        let v = u + d;
        self.limit.map_or(v, |l| v.clamp(-l, l))
    }

    /// Integrates exactly to `t`.
    pub fn advance_to(&mut self, t: f64) {
        while self.now < t - 1e-12 {
            // The next whole millisecond (a time a hair under one counts as on it: no
            // zero-length step).
            let grid = ((self.now * 1e3 + 1e-6).floor() + 1.0) * 1e-3;
            let mut next = grid.min(t);
            for theta in [
                self.truth.linear.dead_time_s,
                self.truth.angular.dead_time_s,
            ] {
                let i = self
                    .commands
                    .partition_point(|c| c.0 + theta <= self.now + 1e-12);
                if let Some(c) = self.commands.get(i) {
                    next = next.min(c.0 + theta);
                }
            }
            let mid = 0.5 * (self.now + next);
            let h = next - self.now;
            for linear in [true, false] {
                let lag = if linear {
                    self.truth.linear
                } else {
                    self.truth.angular
                };
                let target = lag.gain * self.input_at(mid, linear);
                let x = if linear {
                    &mut self.state.linear
                } else {
                    &mut self.state.angular
                };
                *x = target + (*x - target) * (-h / lag.time_constant_s).exp();
            }
            self.now = next;
            if (self.now * 1e3 - (self.now * 1e3).round()).abs() < 1e-6 {
                if let Some((std, tau)) = self.disturbance {
                    let a = (-1e-3 / tau).exp();
                    let s = std * (1.0 - a * a).sqrt();
                    self.d.linear = a * self.d.linear + s * self.rng.sample();
                    self.d.angular = a * self.d.angular + s * self.rng.sample();
                }
            }
        }
    }

    /// The output now, noise-free.
    pub fn output(&self) -> Twist<f64> {
        self.state
    }
}

/// One row of a log: time, command from that time, measurement at that time.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    pub t: f64,
    pub command: Twist<f64>,
    pub measured: Twist<f64>,
}

/// Open loop: each row's command applied at `command_time(row t)`, its measurement taken
/// at the row's time (before that command), noise of `noise_std` from `seed`.
pub fn open_loop(
    robot: &mut Robot,
    times: &[f64],
    commands: &dyn Fn(f64) -> Twist<f64>,
    noise_std: f64,
    seed: u64,
) -> Vec<Row> {
    let mut noise = Normal::new(seed ^ 0x5eed);
    times
        .iter()
        .map(|&t| {
            robot.advance_to(t);
            let y = robot.output();
            let u = commands(t);
            robot.command(t, u);
            Row {
                t,
                command: u,
                measured: Twist::new(
                    y.linear + noise_std * noise.sample(),
                    y.angular + noise_std * noise.sample(),
                ),
            }
        })
        .collect()
}

/// Steps on both channels, levels uniform in ±`amplitude`, held 1–3 s, after 1 s at
/// `start`: the excitation SPEC §7 asks for; deterministic in `seed`.
pub fn steps(
    seconds: f64,
    seed: u64,
    amplitude: Twist<f64>,
    start: Twist<f64>,
) -> impl Fn(f64) -> Twist<f64> {
    let mut rng = plant_model::noise::SplitMix64::new(seed);
    let mut levels = Vec::new();
    for linear in [true, false] {
        let a = if linear {
            amplitude.linear
        } else {
            amplitude.angular
        };
        let mut t = 1.0;
        let mut v = Vec::new();
        while t < seconds + 3.0 {
            v.push((t, a * f64::from(rng.uniform(-1.0, 1.0))));
            t += 1.0 + 2.0 * f64::from(rng.uniform(0.0, 1.0));
        }
        levels.push(v);
    }
    move |t: f64| {
        let at = |v: &Vec<(f64, f64)>, s: f64| v.iter().rev().find(|l| l.0 <= t).map_or(s, |l| l.1);
        Twist::new(at(&levels[0], start.linear), at(&levels[1], start.angular))
    }
}

/// 50 Hz times over `seconds`.
pub fn grid(seconds: f64, hz: f64) -> Vec<f64> {
    (0..=(seconds * hz).round() as usize)
        .map(|k| k as f64 / hz)
        .collect()
}

/// The CSV text of `rows` (columns of SPEC §7, an extra one as the tuner's files have).
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "t,setpoint_linear,command_linear,measured_linear,command_angular,measured_angular\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},0,{},{},{},{}",
            r.t, r.command.linear, r.measured.linear, r.command.angular, r.measured.angular
        );
    }
    s
}
