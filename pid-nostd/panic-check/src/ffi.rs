//! The C library (`pid-nostd-ffi`, with its `plant` feature): every `extern "C"` entry
//! point, each called through an `#[inline(never)]` wrapper on inputs the optimizer cannot
//! see, with storage that is initialised, zeroed or NULL as the input says. A panic
//! reachable from any of them fails the link as for the controller itself.

use crate::{word, Input};
use core::hint::black_box;
use core::ptr::{addr_of_mut, null, null_mut};
use pid_nostd_ffi::config::{
    DualPidConfigF32, PidConfigF32, PidGainsF32, PidTermsF32, PidTwistF32,
};
use pid_nostd_ffi::plant::{self, PidPlant};
use pid_nostd_ffi::{dual, error, pid, DualPidF32, PidF32};

/// Any `PidConfigF32` at all: every field from input words, enumerations included.
fn config(base: usize) -> PidConfigF32 {
    let v = |k: usize| f32::input(base + k);
    PidConfigF32 {
        gains: PidGainsF32 {
            kp: v(0),
            ki: v(1),
            kd: v(2),
        },
        sample_time_s: v(3),
        output_min: v(4),
        output_max: v(5),
        integral_min: v(6),
        integral_max: v(7),
        anti_windup: word(base + 8),
        tracking_time_s: v(9),
        derivative_on: word(base + 10),
        derivative_filter_s: v(11),
        setpoint_weight: v(12),
        feed_forward: v(13),
        output_rate_limit: v(14),
    }
}

fn twist(base: usize) -> PidTwistF32 {
    PidTwistF32 {
        linear: f32::input(base),
        angular: f32::input(base + 1),
    }
}

/// `p`, or NULL when the input says so.
fn maybe<T>(p: *mut T, i: usize) -> *mut T {
    if word(i) & 1 == 0 {
        p
    } else {
        null_mut()
    }
}

#[inline(never)]
#[no_mangle]
fn ffi_pid(storage: *mut PidF32, config: *const PidConfigF32, base: usize) -> i32 {
    let mut terms = PidTermsF32::default();
    let gains = PidGainsF32 {
        kp: f32::input(base),
        ki: f32::input(base + 1),
        kd: f32::input(base + 2),
    };
    // SAFETY: `storage` and `config` are NULL or point to live values no one else uses;
    // `terms` is a local. These are the C contracts of the functions.
    unsafe {
        let status = pid::pid_init(storage, config);
        black_box(pid::pid_update(
            storage,
            f32::input(base + 3),
            f32::input(base + 4),
        ));
        black_box(pid::pid_track_manual(
            storage,
            f32::input(base + 5),
            f32::input(base + 6),
            f32::input(base + 7),
        ));
        let gains_status = pid::pid_set_gains(storage, gains);
        let terms_status = pid::pid_terms(storage, maybe(addr_of_mut!(terms), base + 8));
        pid::pid_reset(storage);
        black_box(terms);
        status | gains_status | terms_status
    }
}

#[inline(never)]
#[no_mangle]
fn ffi_dual(storage: *mut DualPidF32, config: *const DualPidConfigF32, base: usize) -> i32 {
    // SAFETY: as in `ffi_pid`.
    unsafe {
        let status = dual::dual_pid_init(storage, config);
        black_box(dual::dual_pid_update(storage, twist(base), twist(base + 2)));
        dual::dual_pid_reset(storage);
        black_box(dual::dual_pid_update(
            storage,
            twist(base + 4),
            twist(base + 6),
        ));
        status
    }
}

#[inline(never)]
#[no_mangle]
fn ffi_plant(storage: *mut PidPlant, base: usize) -> i32 {
    const PRESETS: [&[u8]; 4] = [b"husky\0", b"morse-like\0", b"fopdt\0", b"\xff\0"];
    let preset = PRESETS
        .get(word(base) as usize % PRESETS.len())
        .map_or(null::<core::ffi::c_char>(), |p| p.as_ptr().cast());
    let route = word(base + 1);
    // SAFETY: `storage` is NULL or a live `PidPlant` no one else uses; `preset` is NULL or a
    // NUL-terminated constant.
    unsafe {
        let status = plant::pid_plant_init(storage, maybe(preset.cast_mut(), base + 2));
        plant::pid_plant_reset(storage);
        let r = plant::pid_route_setpoint(route, word(base + 3));
        black_box(plant::pid_plant_step(storage, r));
        black_box(plant::pid_plant_step(storage, twist(base + 4)));
        black_box(plant::pid_route_samples(route));
        status
    }
}

#[inline(never)]
#[no_mangle]
fn ffi_text(code: i32, x: f32, base: usize) -> usize {
    let mut buf = [0u8; 64];
    let capacity = word(base) as usize % (buf.len() + 1);
    let out = maybe(buf.as_mut_ptr().cast(), base + 1);
    // SAFETY: `out` is NULL or `buf`, valid for `capacity <= 64` bytes.
    let n = unsafe {
        error::pid_error_message(code, out, capacity) + plant::pid_format_f32(x, out, capacity)
    };
    black_box(buf);
    n
}

/// Every entry point, on storage chosen by the input: initialised, zeroed or NULL.
pub fn exercise(base: usize) {
    let mut one = PidF32::default();
    let mut two = DualPidF32::default();
    let mut preset = PidPlant::default();
    let single = config(base);
    let both = DualPidConfigF32 {
        linear: single,
        angular: config(base + 15),
    };
    let mut status = ffi_pid(maybe(addr_of_mut!(one), base), &single, base + 30);
    status |= ffi_pid(
        addr_of_mut!(one),
        maybe(&single as *const _ as *mut _, base + 1),
        base + 40,
    );
    status |= ffi_dual(maybe(addr_of_mut!(two), base + 2), &both, base + 50);
    status |= ffi_plant(maybe(addr_of_mut!(preset), base + 3), base + 20);
    black_box(ffi_text(status, f32::input(base + 5), base + 6));
    black_box((one, two, preset));
}
