//! Controller update sequences: any configuration `Pid::new` accepts, any inputs (NaN and
//! infinities included), interleaved with gain changes, manual mode and resets, on `f32`,
//! `f64`, `I16F16`, `I32F32` and `I8F24` (whose wide integrators are `I32F32`, `I64F64`
//! and `I16F48`).
//!
//! What must hold after every call (else the fuzzer reports a crash):
//! - the output is within the configured limits (so finite), equals `last_output()` and
//!   `terms().output`;
//! - with a slew limit, no update moves the output by more than `rate · h`;
//! - held inputs with `e = r − y >= 0` never lower the output, `e <= 0` never raise it
//!   (when no filtered derivative state can decay meanwhile). A fixed-point integrator
//!   that wrapped instead of saturating would jump from one limit to the other here; a
//!   plain overflowing fixed-point operation panics outright (the build has debug
//!   assertions on);
//! - after `reset`, the controller behaves bit for bit as a new one with the same gains.
#![no_main]

use arbitrary::{Arbitrary, Unstructured};
use libfuzzer_sys::fuzz_target;
use pid_nostd::fixed::types::{I16F16, I32F32, I8F24};
use pid_nostd::{AntiWindup, DerivativeOn, Gains, Pid, PidConfig, Scalar};

/// An `f32` that is, by turns, any bit pattern, a small decimal, a small integer or a
/// value at an edge: raw bits alone would almost never give a configuration `new` accepts.
#[derive(Clone, Copy, Debug)]
struct Num(f32);

const EDGES: [f32; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.02,
    1.0e-5,
    f32::EPSILON,
    f32::MIN_POSITIVE,
    f32::MAX,
    f32::MIN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::NAN,
    32_767.0,
    -32_768.0,
    127.9,
];

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        Ok(Num(match u.int_in_range(0_u8..=3)? {
            0 => f32::from_bits(u.arbitrary()?),
            1 => f32::from(u.arbitrary::<i16>()?) / 1000.0,
            2 => f32::from(u.arbitrary::<i8>()?),
            _ => *u.choose(&EDGES)?,
        }))
    }
}

#[derive(Arbitrary, Debug)]
enum Windup {
    None,
    Conditional,
    BackCalculation(Num),
}

#[derive(Arbitrary, Debug)]
struct Config {
    gains: [Num; 3],
    sample_time_s: Num,
    output: [Num; 2],
    /// `None`: the defaults of `PidConfig::new` (the output limits).
    integral: Option<[Num; 2]>,
    windup: Windup,
    derivative_on_error: bool,
    derivative_filter_s: Num,
    setpoint_weight: Num,
    feed_forward: Num,
    output_rate_limit: Option<Num>,
}

impl Config {
    fn to_f32(&self) -> PidConfig<f32> {
        let [kp, ki, kd] = self.gains.map(|n| n.0);
        let mut c = PidConfig::new(
            Gains::new(kp, ki, kd),
            self.sample_time_s.0,
            self.output[0].0,
            self.output[1].0,
        );
        if let Some([lo, hi]) = self.integral {
            c.integral_min = lo.0;
            c.integral_max = hi.0;
        }
        c.anti_windup = match self.windup {
            Windup::None => AntiWindup::None,
            Windup::Conditional => AntiWindup::Conditional,
            Windup::BackCalculation(tt) => AntiWindup::BackCalculation {
                tracking_time_s: tt.0,
            },
        };
        if self.derivative_on_error {
            c.derivative_on = DerivativeOn::Error;
        }
        c.derivative_filter_s = self.derivative_filter_s.0;
        c.setpoint_weight = self.setpoint_weight.0;
        c.feed_forward = self.feed_forward.0;
        c.output_rate_limit = self.output_rate_limit.map(|n| n.0);
        c
    }
}

#[derive(Arbitrary, Debug)]
enum Op {
    Update(Num, Num),
    /// The measurement through `checked_from_f32` and `update_or_hold`, as fixed-point
    /// firmware reads a sensor that may drop frames.
    UpdateOrHold(Num, Num),
    /// The same setpoint and measurement for `2 + n` samples.
    Hold(Num, Num, u8),
    Manual(Num, Num, Num),
    SetGains([Num; 3]),
    Reset,
}

#[derive(Arbitrary, Debug)]
struct Input {
    config: Config,
    ops: Vec<Op>,
}

fn abs<T: Scalar>(x: T) -> T {
    if x < T::ZERO {
        x.neg_sat()
    } else {
        x
    }
}

/// Room for rounding in a comparison of outputs built from terms of these magnitudes:
/// a few ulps of f32 relative, a few I16F16 steps absolute. A wrap is a jump across
/// the whole range, far beyond it.
fn slack<T: Scalar>(magnitudes: &[T]) -> T {
    let sum = magnitudes
        .iter()
        .fold(T::ZERO, |acc, m| acc.add_sat(abs(*m)));
    sum.mul_sat(T::from_f32(1.0e-6))
        .add_sat(T::from_f32(1.0e-4))
}

/// The controller under test and, after a reset, a new controller that must stay equal.
struct Harness<T: Scalar> {
    config: PidConfig<T>,
    pid: Pid<T>,
    twin: Option<Pid<T>>,
    gains: Gains<T>,
    kd_ever: bool,
}

impl<T: Scalar> Harness<T> {
    fn check_output(&self, u: T, what: &str) {
        let c = &self.config;
        assert!(
            u >= c.output_min && u <= c.output_max,
            "{what}: output {u:?} outside [{:?}, {:?}]",
            c.output_min,
            c.output_max
        );
        assert!(u.to_f32().is_finite() || u.is_finite(), "{what}: {u:?}");
        assert_eq!(self.pid.last_output(), u, "{what}: last_output");
        assert_eq!(self.pid.terms().output, u, "{what}: terms().output");
    }

    fn update(&mut self, r: T, y: T) -> T {
        let before = self.pid.last_output();
        let u = self.pid.update(r, y);
        self.check_output(u, "update");
        if let Some(rate) = self.config.output_rate_limit {
            let max_step = rate.mul_sat(self.config.sample_time_s);
            let moved = abs(u.sub_sat(before));
            let room = max_step.add_sat(slack(&[before, u]));
            assert!(
                moved <= room,
                "slew: {before:?} -> {u:?} moves more than {max_step:?}"
            );
        }
        if let Some(twin) = self.twin.as_mut() {
            assert_eq!(twin.update(r, y), u, "reset is not a new controller");
        }
        u
    }

    fn hold(&mut self, r: T, y: T, extra: u8) {
        // The D term is 0 from the second held sample on when it has no decaying filter
        // state (no filter, or never any kd); a slew limit may still be catching up.
        let monotone = self.config.output_rate_limit.is_none()
            && (self.config.derivative_filter_s == T::ZERO || !self.kd_ever);
        let e = r.sub_sat(y);
        self.update(r, y);
        let mut previous = self.update(r, y);
        for _ in 0..extra {
            let u = self.update(r, y);
            if monotone {
                let t = self.pid.terms();
                let room = slack(&[
                    t.p,
                    t.i,
                    t.d,
                    t.ff,
                    self.pid.integral(),
                    self.config.output_min,
                    self.config.output_max,
                ]);
                if e >= T::ZERO {
                    assert!(
                        u.add_sat(room) >= previous,
                        "e = {e:?} >= 0 held, yet the output fell {previous:?} -> {u:?}"
                    );
                }
                if e <= T::ZERO {
                    assert!(
                        u.sub_sat(room) <= previous,
                        "e = {e:?} <= 0 held, yet the output rose {previous:?} -> {u:?}"
                    );
                }
            }
            previous = u;
        }
    }

    fn run(config: PidConfig<T>, ops: &[Op], to_t: impl Fn(f32) -> T) {
        let Ok(pid) = Pid::new(config) else {
            return;
        };
        let mut h = Harness {
            config,
            pid,
            twin: None,
            gains: config.gains,
            kd_ever: config.gains.kd != T::ZERO,
        };
        h.check_output(h.pid.last_output(), "new");
        for op in ops {
            match *op {
                Op::Update(r, y) => {
                    h.update(to_t(r.0), to_t(y.0));
                }
                Op::UpdateOrHold(r, y) => {
                    let measurement = T::checked_from_f32(y.0);
                    let (r, before) = (to_t(r.0), h.pid.last_output());
                    let u = h.pid.update_or_hold(r, measurement);
                    h.check_output(u, "update_or_hold");
                    if measurement.is_none() {
                        assert_eq!(u, before, "a missing measurement moved the output");
                    }
                    if let Some(twin) = h.twin.as_mut() {
                        assert_eq!(
                            twin.update_or_hold(r, measurement),
                            u,
                            "twin update_or_hold"
                        );
                    }
                }
                Op::Hold(r, y, n) => h.hold(to_t(r.0), to_t(y.0), n % 64),
                Op::Manual(r, y, m) => {
                    let (r, y, m) = (to_t(r.0), to_t(y.0), to_t(m.0));
                    let u = h.pid.track_manual(r, y, m);
                    h.check_output(u, "track_manual");
                    if let Some(twin) = h.twin.as_mut() {
                        assert_eq!(twin.track_manual(r, y, m), u, "twin track_manual");
                    }
                }
                Op::SetGains(g) => {
                    let [kp, ki, kd] = g.map(|n| to_t(n.0));
                    let gains = Gains::new(kp, ki, kd);
                    let before = h.pid.last_output();
                    let accepted = h.pid.set_gains(gains).is_ok();
                    assert_eq!(h.pid.last_output(), before, "set_gains moved the output");
                    if let Some(twin) = h.twin.as_mut() {
                        assert_eq!(twin.set_gains(gains).is_ok(), accepted, "twin set_gains");
                    }
                    if accepted {
                        h.gains = gains;
                        h.kd_ever |= kd != T::ZERO;
                    }
                }
                Op::Reset => {
                    h.pid.reset();
                    let fresh = Pid::new(PidConfig {
                        gains: h.gains,
                        ..h.config
                    });
                    assert!(fresh.is_ok(), "gains set_gains accepted are refused by new");
                    h.twin = fresh.ok();
                    h.check_output(h.pid.last_output(), "reset");
                }
            }
        }
    }
}

fuzz_target!(|input: Input| {
    let config = input.config.to_f32();
    Harness::<f32>::run(config, &input.ops, |x| x);
    Harness::<f64>::run(config.map(f64::from), &input.ops, f64::from);
    Harness::<I16F16>::run(config.map(I16F16::from_f32), &input.ops, I16F16::from_f32);
    Harness::<I32F32>::run(config.map(I32F32::from_f32), &input.ops, I32F32::from_f32);
    Harness::<I8F24>::run(config.map(I8F24::from_f32), &input.ops, I8F24::from_f32);
    // Choosing a fixed-point period never panics, whatever is asked.
    let _ = pid_nostd::sample_time::<I16F16>(input.config.sample_time_s.0);
    let _ = pid_nostd::sample_time::<I32F32>(input.config.sample_time_s.0);
});
