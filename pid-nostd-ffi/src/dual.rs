//! Both loops of a skid-steer base: `pid-nostd`'s `DualPid<f32>` (two `Pid<f32>` updated
//! together), as two `PidF32` the caller can also reach one by one
//! (`pid_terms(&dual.angular, ...)`, `pid_set_gains(&dual.linear, ...)`).
#![allow(unsafe_code)] // `#[no_mangle]`; every pointer goes through `crate::storage`.

use crate::config::{DualPidConfigF32, PidTwistF32};
use crate::error::{self, PID_CHANNEL_ANGULAR, PID_FIELD_CONFIG, PID_FIELD_STORAGE};
use crate::storage::{self, Refused};
use crate::PidF32;
use core::mem::offset_of;
use pid_nostd::Pid;

/// Storage for the dual controller: two `PidF32`, `linear` and `angular`, each usable
/// with the `pid_*` functions. Same rules as `PidF32` (caller-owned, zero is "not
/// initialised", copyable).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DualPidF32 {
    /// The linear-velocity loop.
    pub linear: PidF32,
    /// The angular-velocity loop.
    pub angular: PidF32,
}

/// Not initialised (all zero), as a C `static` starts; for Rust callers.
impl Default for DualPidF32 {
    fn default() -> Self {
        Self {
            linear: PidF32::default(),
            angular: PidF32::default(),
        }
    }
}

/// The places of the two loops in `dual`, once it is known not to be NULL and to be
/// aligned (so that the places are too).
fn places(dual: *mut DualPidF32) -> Result<(*mut PidF32, *mut PidF32), Refused> {
    if dual.is_null() {
        return Err(Refused::Null);
    }
    if !dual.is_aligned() {
        return Err(Refused::Misaligned);
    }
    let at = |offset: usize| dual.cast::<u8>().wrapping_add(offset).cast::<PidF32>();
    Ok((
        at(offset_of!(DualPidF32, linear)),
        at(offset_of!(DualPidF32, angular)),
    ))
}

/// Both loops, or why the storage was refused.
///
/// # Safety
/// `dual` is NULL, or points to a `DualPidF32` (zeroed or initialised) that nothing else
/// uses for `'a`.
unsafe fn loops<'a>(
    dual: *mut DualPidF32,
) -> Result<(&'a mut Pid<f32>, &'a mut Pid<f32>), Refused> {
    let (linear, angular) = places(dual)?;
    // SAFETY: two disjoint fields of a valid `DualPidF32` that nothing else uses for `'a`
    // (the contract).
    let linear = unsafe { storage::get_mut(linear) }?;
    // SAFETY: as above.
    let angular = unsafe { storage::get_mut(angular) }?;
    Ok((linear, angular))
}

/// Both controllers at rest from `config` into `dual`. Returns `PID_OK`, or the code of
/// the first bad field, linear before angular (then with `PID_CHANNEL_ANGULAR` set); on
/// an error neither loop is changed.
///
/// # Safety
/// `dual` is NULL or points to a `DualPidF32` that nothing else uses during the call;
/// `config` is NULL or points to a `DualPidConfigF32`.
#[no_mangle]
pub unsafe extern "C" fn dual_pid_init(
    dual: *mut DualPidF32,
    config: *const DualPidConfigF32,
) -> i32 {
    // SAFETY: `config` is NULL or points to a `DualPidConfigF32` (the contract): `float`
    // and `uint32_t` fields, any bits valid.
    let config = unsafe { storage::read_in(config) };
    error::status((|| {
        let config = config
            .map_err(|r| error::refused(r, PID_FIELD_CONFIG))?
            .to_rust()?;
        // One loop at a time, so an error says which channel.
        let linear = Pid::new(config.linear).map_err(error::config_error)?;
        let angular =
            Pid::new(config.angular).map_err(|e| error::config_error(e) | PID_CHANNEL_ANGULAR)?;
        let storage_refused = |r| error::refused(r, PID_FIELD_STORAGE);
        let (l, a) = places(dual).map_err(storage_refused)?;
        // SAFETY: disjoint fields of a `DualPidF32` nothing else uses during the call.
        unsafe { storage::init(l, linear) }.map_err(storage_refused)?;
        // SAFETY: as above.
        unsafe { storage::init(a, angular) }.map_err(storage_refused)
    })())
}

/// One step of both loops: each channel's output for its setpoint and measurement
/// (`pid_update` on each). Returns zeros when `dual` is refused.
///
/// # Safety
/// `dual` is NULL, or points to a `DualPidF32` that is zeroed or was passed to
/// `dual_pid_init`, and that nothing else uses during the call.
#[no_mangle]
pub unsafe extern "C" fn dual_pid_update(
    dual: *mut DualPidF32,
    setpoint: PidTwistF32,
    measurement: PidTwistF32,
) -> PidTwistF32 {
    // SAFETY: the caller's contract is `loops`'s, for the duration of this call.
    match unsafe { loops(dual) } {
        // What `DualPid::update` does, on the loops in place (no copy of the pair).
        Ok((linear, angular)) => PidTwistF32 {
            linear: linear.update(setpoint.linear, measurement.linear),
            angular: angular.update(setpoint.angular, measurement.angular),
        },
        Err(_) => PidTwistF32::default(),
    }
}

/// Both loops back to rest (`pid_reset` on each). Does nothing when `dual` is refused.
///
/// # Safety
/// As for `dual_pid_update`.
#[no_mangle]
pub unsafe extern "C" fn dual_pid_reset(dual: *mut DualPidF32) {
    // SAFETY: the caller's contract is `loops`'s, for the duration of this call.
    if let Ok((linear, angular)) = unsafe { loops(dual) } {
        linear.reset();
        angular.reset();
    }
}
