//! Panic-never check for `pid-nostd`: every public update and configuration path, on
//! `f32`, `f64`, `I16F16` and `I32F32`, called with inputs read through
//! `core::ptr::read_volatile`, so the optimizer knows nothing about them. The panic
//! handler calls a function that is defined nowhere: if the optimizer cannot prove every
//! panic unreachable, the release build fails to link (`run.sh`).
//!
//! The C library `pid-nostd-ffi` (every `extern "C"` function, `plant` feature included)
//! is checked the same way, in `ffi.rs`.
//!
//! Each library entry point is called through an `#[inline(never)]`, `#[no_mangle]`
//! wrapper (`pid_update_f32`, `dual_update_f32`, `pid_update_i16f16`, ...), so `sizes.sh`
//! can read the flash bytes of each path from the symbol table.
#![no_std]
#![no_main]

use core::fmt::{self, Write};
use core::hint::black_box;
use core::panic::PanicInfo;
use cortex_m_rt::entry;
use pid_nostd::fixed::types::{I16F16, I32F32};
mod ffi;

use pid_nostd::{
    AntiWindup, ConfigError, DerivativeOn, DualPid, DualPidConfig, DualPidLanes, Gains, Pid,
    PidConfig, PidLanes, Scalar, Terms, Twist,
};

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    extern "C" {
        /// Defined nowhere: referencing it from reachable code fails the link.
        fn pid_nostd_panic_is_reachable() -> !;
    }
    // SAFETY: never executed in a binary that links; the call exists to break the link.
    unsafe { pid_nostd_panic_is_reachable() }
}

/// Stand-in for sensor data, telemetry, configuration received at run time: the only
/// source of every input below.
const WORDS: usize = 64;
static mut INPUT: [u32; WORDS] = [0; WORDS];

/// Word `i` of the input, unknown to the optimizer.
#[inline(always)]
fn word(i: usize) -> u32 {
    let base = core::ptr::addr_of!(INPUT).cast::<u32>();
    // SAFETY: `i % WORDS` is in bounds of the static; a volatile read of a plain integer.
    unsafe { core::ptr::read_volatile(base.add(i % WORDS)) }
}

/// A scalar made from input words (any bit pattern: NaN, infinities, MIN, MAX, ...).
trait Input: Scalar {
    fn input(i: usize) -> Self;
}

impl Input for f32 {
    fn input(i: usize) -> Self {
        f32::from_bits(word(i))
    }
}

impl Input for f64 {
    fn input(i: usize) -> Self {
        f64::from_bits(u64::from(word(i)) << 32 | u64::from(word(i + 1)))
    }
}

impl Input for I16F16 {
    fn input(i: usize) -> Self {
        I16F16::from_bits(word(i) as i32)
    }
}

impl Input for I32F32 {
    fn input(i: usize) -> Self {
        I32F32::from_bits((u64::from(word(i)) << 32 | u64::from(word(i + 1))) as i64)
    }
}

/// Any configuration at all, valid or not, every option reachable.
fn config<T: Input>(base: usize) -> PidConfig<T> {
    let v = |k: usize| T::input(base + 2 * k);
    let gains = Gains::new(v(0), v(1), v(2));
    let defaults = PidConfig::new(gains, v(3), v(4), v(5));
    if word(base) & 1 == 0 {
        return defaults;
    }
    PidConfig {
        integral_min: v(6),
        integral_max: v(7),
        anti_windup: match word(base + 1) % 3 {
            0 => AntiWindup::None,
            1 => AntiWindup::Conditional,
            _ => AntiWindup::BackCalculation {
                tracking_time_s: v(8),
            },
        },
        derivative_on: if word(base + 2) & 1 == 0 {
            DerivativeOn::Measurement
        } else {
            DerivativeOn::Error
        },
        derivative_filter_s: v(9),
        setpoint_weight: v(10),
        feed_forward: v(11),
        output_rate_limit: if word(base + 3) & 1 == 0 {
            None
        } else {
            Some(v(12))
        },
        ..defaults
    }
}

/// A `fmt::Write` that throws the text away: `Display` and `Debug` of the error must not
/// panic either.
struct Discard;

impl Write for Discard {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        black_box(s);
        Ok(())
    }
}

#[inline(never)]
#[no_mangle]
fn config_error_display(error: &ConfigError) {
    let _ = write!(Discard, "{error}");
}

macro_rules! check {
    ($t:ty, $exercise:ident, $new:ident, $update:ident, $manual:ident, $gains:ident,
     $reset:ident, $terms:ident, $dual_new:ident, $dual_update:ident, $dual_reset:ident,
     $scalar:ident) => {
        #[inline(never)]
        #[no_mangle]
        fn $new(config: PidConfig<$t>) -> Result<Pid<$t>, ConfigError> {
            Pid::new(config)
        }
        #[inline(never)]
        #[no_mangle]
        fn $update(pid: &mut Pid<$t>, setpoint: $t, measurement: $t) -> $t {
            pid.update(setpoint, measurement)
        }
        #[inline(never)]
        #[no_mangle]
        fn $manual(pid: &mut Pid<$t>, setpoint: $t, measurement: $t, manual: $t) -> $t {
            pid.track_manual(setpoint, measurement, manual)
        }
        #[inline(never)]
        #[no_mangle]
        fn $gains(pid: &mut Pid<$t>, gains: Gains<$t>) -> Result<(), ConfigError> {
            pid.set_gains(gains)
        }
        #[inline(never)]
        #[no_mangle]
        fn $reset(pid: &mut Pid<$t>) {
            pid.reset()
        }
        #[inline(never)]
        #[no_mangle]
        fn $terms(pid: &Pid<$t>) -> (Terms<$t>, $t, $t) {
            (pid.terms(), pid.integral(), pid.last_output())
        }
        #[inline(never)]
        #[no_mangle]
        fn $dual_new(config: DualPidConfig<$t>) -> Result<DualPid<$t>, ConfigError> {
            DualPid::new(config)
        }
        #[inline(never)]
        #[no_mangle]
        fn $dual_update(
            pid: &mut DualPid<$t>,
            setpoint: Twist<$t>,
            measurement: Twist<$t>,
        ) -> Twist<$t> {
            pid.update(setpoint, measurement)
        }
        #[inline(never)]
        #[no_mangle]
        fn $dual_reset(pid: &mut DualPid<$t>) {
            pid.reset()
        }
        /// The scalar trait's own public surface.
        #[inline(never)]
        #[no_mangle]
        fn $scalar(a: $t, b: $t, x: f32) -> ($t, f32, Option<$t>, bool, $t, bool) {
            let sum = a.add_sat(b).sub_sat(b.mul_sat(a)).neg_sat();
            let limited = sum.clamp_to(a, b).min_of(a).max_of(b);
            let converted = <$t as Scalar>::from_f32(x)
                .add_sat(<$t>::ONE)
                .sub_sat(<$t>::ZERO);
            let checked = <$t as Scalar>::checked_from_f32(x).unwrap_or(a);
            let wide = <$t>::accumulator_add(
                <$t>::accumulator_mul(a.mul_accumulate(b), checked),
                b.to_accumulator(),
            );
            (
                limited.add_sat(converted),
                a.to_f32(),
                a.checked_div(b),
                Scalar::is_finite(a),
                <$t>::from_accumulator(wide),
                pid_nostd::sample_time::<$t>(x).is_ok(),
            )
        }

        fn $exercise(base: usize) {
            let input = |k: usize| <$t as Input>::input(base + 40 + 2 * k);
            let cfg = config::<$t>(base);
            match $new(cfg) {
                Ok(mut pid) => {
                    black_box($update(&mut pid, input(0), input(1)));
                    black_box($manual(&mut pid, input(2), input(3), input(4)));
                    black_box($update(&mut pid, input(5), input(6)));
                    if let Err(e) = $gains(&mut pid, Gains::new(input(7), input(8), input(9))) {
                        config_error_display(&e);
                    }
                    black_box($update(&mut pid, input(10), input(11)));
                    black_box($terms(&pid));
                    $reset(&mut pid);
                    black_box($update(&mut pid, input(12), input(13)));
                    let maybe = <$t as Scalar>::checked_from_f32(f32::input(base + 1));
                    black_box(pid.update_or_hold(input(14), maybe));
                    black_box(pid);
                }
                Err(e) => config_error_display(&e),
            }
            let dual = DualPidConfig {
                linear: cfg,
                angular: config::<$t>(base + 7),
            };
            match $dual_new(dual) {
                Ok(mut pid) => {
                    let r = Twist::new(input(0), input(1));
                    let y = Twist::new(input(2), input(3));
                    black_box($dual_update(&mut pid, r, y));
                    black_box($dual_update(&mut pid, y, r));
                    let maybe =
                        Twist::new(None, <$t as Scalar>::checked_from_f32(f32::input(base)));
                    black_box(pid.update_or_hold(r, maybe));
                    $dual_reset(&mut pid);
                    black_box(pid.linear.terms());
                    black_box(pid);
                }
                Err(e) => config_error_display(&e),
            }
            black_box($scalar(input(4), input(5), f32::input(base)));
        }
    };
}

check!(
    f32,
    exercise_f32,
    pid_new_f32,
    pid_update_f32,
    pid_track_manual_f32,
    pid_set_gains_f32,
    pid_reset_f32,
    pid_terms_f32,
    dual_new_f32,
    dual_update_f32,
    dual_reset_f32,
    scalar_f32
);
check!(
    f64,
    exercise_f64,
    pid_new_f64,
    pid_update_f64,
    pid_track_manual_f64,
    pid_set_gains_f64,
    pid_reset_f64,
    pid_terms_f64,
    dual_new_f64,
    dual_update_f64,
    dual_reset_f64,
    scalar_f64
);
check!(
    I16F16,
    exercise_i16f16,
    pid_new_i16f16,
    pid_update_i16f16,
    pid_track_manual_i16f16,
    pid_set_gains_i16f16,
    pid_reset_i16f16,
    pid_terms_i16f16,
    dual_new_i16f16,
    dual_update_i16f16,
    dual_reset_i16f16,
    scalar_i16f16
);
check!(
    I32F32,
    exercise_i32f32,
    pid_new_i32f32,
    pid_update_i32f32,
    pid_track_manual_i32f32,
    pid_set_gains_i32f32,
    pid_reset_i32f32,
    pid_terms_i32f32,
    dual_new_i32f32,
    dual_update_i32f32,
    dual_reset_i32f32,
    scalar_i32f32
);

/// The lanes (`PidLanes`, `DualPidLanes`: the tuner's population, one controller per
/// lane), four lanes of `f32` controllers built from the same inputs as the scalar ones.
#[inline(never)]
#[no_mangle]
fn lanes_update_f32(
    lanes: &mut DualPidLanes<4>,
    r: Twist<[f32; 4]>,
    y: Twist<[f32; 4]>,
) -> Twist<[f32; 4]> {
    lanes.update(r, y)
}

fn exercise_lanes(base: usize) {
    let one = |k: usize| {
        let config = DualPidConfig {
            linear: config::<f32>(base),
            angular: config::<f32>(base + 7),
        };
        // The gains differ per lane, the options are shared (what from_lanes asks).
        let mut config = config;
        config.linear.gains.kp = f32::input(base + 60 + k);
        DualPid::new(config)
    };
    let (Ok(a), Ok(b), Ok(c), Ok(d)) = (one(0), one(1), one(2), one(3)) else {
        return;
    };
    if let Some(mut lanes) = DualPidLanes::from_lanes(&[a, b, c, d]) {
        let input = |k: usize| [0, 1, 2, 3].map(|i| f32::input(base + 70 + 4 * k + i));
        let r = Twist::new(input(0), input(1));
        let y = Twist::new(input(2), input(3));
        black_box(lanes_update_f32(&mut lanes, r, y));
        black_box(lanes.linear.last_outputs());
        black_box(lanes.linear.integrals());
        black_box(lanes.angular.saturated());
        lanes.reset();
        black_box(lanes_update_f32(&mut lanes, y, r));
        black_box(lanes);
    }
    if let Ok(single) = Pid::new(config::<f32>(base)) {
        if let Some(mut lanes) = PidLanes::from_lanes(&[single; 4]) {
            black_box(lanes.update(
                [0, 1, 2, 3].map(|i| f32::input(base + 90 + i)),
                [0, 1, 2, 3].map(|i| f32::input(base + 94 + i)),
            ));
        }
    }
}

#[entry]
fn main() -> ! {
    loop {
        exercise_f32(0);
        exercise_f64(1);
        exercise_i16f16(2);
        exercise_i32f32(3);
        ffi::exercise(4);
        exercise_lanes(5);
    }
}
