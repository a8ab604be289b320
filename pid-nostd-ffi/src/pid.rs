//! One loop: `pid-nostd`'s `Pid<f32>` in a `PidF32` the caller owns.
#![allow(unsafe_code)] // `#[no_mangle]`; every pointer goes through `crate::storage`.

use crate::config::{PidConfigF32, PidGainsF32, PidTermsF32};
use crate::error::{self, PID_FIELD_CONFIG, PID_FIELD_OUT, PID_FIELD_STORAGE};
use crate::storage::{self, fits, magic, Storage};
use core::mem::{size_of, MaybeUninit};
use pid_nostd::{Pid, PidConfig};

/// Words of a `PidF32`: the controller (92 bytes today) and a word that marks it
/// initialised, with room to grow without changing the C ABI.
pub const PID_F32_WORDS: usize = 26;

/// Storage for one PID loop: a `static` or a local, of this size and `uint32_t`
/// alignment (4 bytes). Opaque: only the `pid_*` functions look inside. Zero
/// (a `static`) is "not initialised", which every function refuses until `pid_init`.
/// It may be copied (`memcpy`, assignment): the copy is an independent controller.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct PidF32 {
    // `MaybeUninit`: the value written here has padding bytes, which a Rust copy of
    // plain integers would read as if initialised.
    opaque: [MaybeUninit<u32>; PID_F32_WORDS],
}

// SAFETY: an array of `MaybeUninit<u32>` and nothing else; the size and alignment are asserted below.
unsafe impl Storage for PidF32 {
    type Value = Pid<f32>;
    const MAGIC: u32 = magic(*b"PIDF", size_of::<Pid<f32>>());
}
const _: () = assert!(fits::<PidF32, Pid<f32>>(), "Pid<f32> outgrew PID_F32_WORDS");

/// Not initialised (all zero), as a C `static` starts; for Rust callers.
impl Default for PidF32 {
    fn default() -> Self {
        Self {
            opaque: [MaybeUninit::new(0); PID_F32_WORDS],
        }
    }
}

/// `pid-nostd`'s `PidConfig::new`: the given gains, sample time and output limits, every
/// other field at its default (conditional anti-windup, integral limited to the output
/// range, D on measurement without filter, setpoint weight 1, no feed-forward, no slew
/// limit). Nothing is checked here; `pid_init` does.
#[no_mangle]
pub extern "C" fn pid_config_new(
    gains: PidGainsF32,
    sample_time_s: f32,
    output_min: f32,
    output_max: f32,
) -> PidConfigF32 {
    PidConfig::new(gains.into(), sample_time_s, output_min, output_max).into()
}

/// A controller at rest from `config` into `pid`.
///
/// Returns `PID_OK`, or a code naming the first bad field (see `pid_error_message`);
/// then `pid` is left as it was.
///
/// # Safety
/// `pid` is NULL or points to a `PidF32` that nothing else uses during the call; `config`
/// is NULL or points to a `PidConfigF32`.
#[no_mangle]
pub unsafe extern "C" fn pid_init(pid: *mut PidF32, config: *const PidConfigF32) -> i32 {
    // SAFETY: `config` is NULL or points to a `PidConfigF32` (the contract), whose
    // fields are `float` and `uint32_t`: any bits are valid.
    let config = unsafe { storage::read_in(config) };
    error::status((|| {
        let config = config.map_err(|r| error::refused(r, PID_FIELD_CONFIG))?;
        let controller = Pid::new(config.try_into()?).map_err(error::config_error)?;
        // SAFETY: `pid` is NULL or a `PidF32` nothing else uses (the contract).
        unsafe { storage::init(pid, controller) }.map_err(|r| error::refused(r, PID_FIELD_STORAGE))
    })())
}

/// One control step: the output for `setpoint` and `measurement`, within the limits.
/// Call it every `sample_time_s`. A NaN or infinite input returns the last output and
/// changes nothing. Returns 0 when `pid` is NULL, misaligned or not initialised.
///
/// # Safety
/// `pid` is NULL, or points to a `PidF32` that is zeroed or was passed to `pid_init`, and
/// that nothing else uses during the call.
#[no_mangle]
pub unsafe extern "C" fn pid_update(pid: *mut PidF32, setpoint: f32, measurement: f32) -> f32 {
    // SAFETY: the caller's contract is `get_mut`'s, for the duration of this call.
    match unsafe { storage::get_mut(pid) } {
        Ok(pid) => pid.update(setpoint, measurement),
        Err(_) => 0.0,
    }
}

/// Bumpless manual → automatic transfer: while the actuator is driven by hand with
/// `manual_output`, call this instead of `pid_update` every sample; it returns
/// `manual_output` (limited) and keeps the integral where switching back to `pid_update`
/// continues from that output without a jump. Returns 0 when `pid` is refused.
///
/// # Safety
/// As for `pid_update`.
#[no_mangle]
pub unsafe extern "C" fn pid_track_manual(
    pid: *mut PidF32,
    setpoint: f32,
    measurement: f32,
    manual_output: f32,
) -> f32 {
    // SAFETY: the caller's contract is `get_mut`'s, for the duration of this call.
    match unsafe { storage::get_mut(pid) } {
        Ok(pid) => pid.track_manual(setpoint, measurement, manual_output),
        Err(_) => 0.0,
    }
}

/// Back to rest (integral 0 within its limits, no previous sample, previous output 0
/// within the limits); gains and options are kept. Does nothing when `pid` is refused.
///
/// # Safety
/// As for `pid_update`.
#[no_mangle]
pub unsafe extern "C" fn pid_reset(pid: *mut PidF32) {
    // SAFETY: the caller's contract is `get_mut`'s, for the duration of this call.
    if let Ok(pid) = unsafe { storage::get_mut(pid) } {
        pid.reset();
    }
}

/// New gains without a bump in the output (the integral absorbs the change of the P
/// term). Returns `PID_OK`, or the code of the bad gain, and then nothing changed.
///
/// # Safety
/// As for `pid_update`.
#[no_mangle]
pub unsafe extern "C" fn pid_set_gains(pid: *mut PidF32, gains: PidGainsF32) -> i32 {
    // SAFETY: the caller's contract is `get_mut`'s, for the duration of this call.
    let pid = unsafe { storage::get_mut(pid) };
    error::status((|| {
        let pid = pid.map_err(|r| error::refused(r, PID_FIELD_STORAGE))?;
        pid.set_gains(gains.into()).map_err(error::config_error)
    })())
}

/// The terms behind the last output, into `out`. Returns `PID_OK`, or the code of the
/// refused argument (then `out` is not written).
///
/// # Safety
/// `pid` as for `pid_update` (read only); `out` is NULL or points to a `PidTermsF32`.
#[no_mangle]
pub unsafe extern "C" fn pid_terms(pid: *const PidF32, out: *mut PidTermsF32) -> i32 {
    // SAFETY: the caller's contract is `get`'s, for the duration of this call.
    let pid = unsafe { storage::get(pid) };
    error::status((|| {
        let pid = pid.map_err(|r| error::refused(r, PID_FIELD_STORAGE))?;
        let terms = PidTermsF32::new(pid.terms(), pid.integral());
        // SAFETY: `out` is NULL or points to a `PidTermsF32` (the contract).
        unsafe { storage::write_out(out, terms) }.map_err(|r| error::refused(r, PID_FIELD_OUT))
    })())
}
