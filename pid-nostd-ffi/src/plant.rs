//! Feature `plant`: what the C firmware's closed-loop proof needs besides the controller —
//! the `plant-model` presets, the paper's two routes or a gains file's own
//! (`GAINS_ROUTES`), and the Rust firmware's float formatter — so that a C program can run the episode `tuner-host evaluate` runs and
//! print the same line, byte for byte.
#![allow(unsafe_code)] // `#[no_mangle]`; every pointer goes through `crate::storage`.

use crate::config::PidTwistF32;
use crate::error::{
    self, PID_ERROR_MISALIGNED, PID_ERROR_NULL, PID_ERROR_OTHER, PID_ERROR_UNKNOWN_VALUE,
    PID_FIELD_PLANT_PARAMS, PID_FIELD_PRESET, PID_FIELD_ROUTE, PID_FIELD_ROUTES, PID_FIELD_STORAGE,
};
use crate::storage::{self, fits, magic, Storage};
use core::fmt::{self, Write};
use core::mem::{size_of, MaybeUninit};
use plant_model::{AnyPlant, Plant, Route};

#[path = "../../examples/firmware/src/shortest.rs"]
mod shortest; // one formatter for both firmwares; its host check covers both

/// 64-bit words of a `PidPlant`: the largest preset (about 800 bytes on x86-64, its controller setup included) and the word
/// that marks it initialised, with room to grow.
pub const PID_PLANT_WORDS: usize = 128;

/// Storage for a plant-model preset (caller-owned; zero is "not initialised"), aligned
/// to 8 bytes (the noise generator's state is 64-bit).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct PidPlant {
    // `MaybeUninit`: the value written here has padding bytes, which a Rust copy of
    // plain integers would read as if initialised.
    opaque: [MaybeUninit<u64>; PID_PLANT_WORDS],
}

// SAFETY: an array of `MaybeUninit<u64>` and nothing else; the size and alignment are asserted below.
unsafe impl Storage for PidPlant {
    type Value = AnyPlant;
    const MAGIC: u32 = magic(*b"PLNT", size_of::<AnyPlant>());
}
const _: () = assert!(
    fits::<PidPlant, AnyPlant>(),
    "AnyPlant outgrew PID_PLANT_WORDS"
);

/// Not initialised (all zero), as a C `static` starts; for Rust callers.
impl Default for PidPlant {
    fn default() -> Self {
        Self {
            opaque: [MaybeUninit::new(0); PID_PLANT_WORDS],
        }
    }
}

/// The paper's training route: −0.3 for 3 s, then 0.3 for 3 s, on both channels.
pub const PID_ROUTE_TRAIN: u32 = 0;
/// The paper's test route: 0.1 for 3 s, then 0.7 for 3 s.
pub const PID_ROUTE_TEST: u32 = 1;

/// A measurement beyond this magnitude (or a non-finite one) means the loop diverged
/// (`plant_model::DIVERGENCE_LIMIT`).
pub const PID_DIVERGENCE_LIMIT: f32 = 1.0e6;
/// The error scored for every sample from divergence on (`plant_model::DIVERGED_ERROR`).
pub const PID_DIVERGED_ERROR: f32 = 1.0e6;
const _: () = assert!(PID_DIVERGENCE_LIMIT == plant_model::DIVERGENCE_LIMIT);
const _: () = assert!(PID_DIVERGED_ERROR == plant_model::DIVERGED_ERROR);

/// 64-bit words of a `PidRoute`: a route of up to 32 segments (about 800 bytes on
/// x86-64, 660 on a Cortex-M) and the word that marks it initialised.
pub const PID_ROUTE_WORDS: usize = 112;

/// Storage for one route (caller-owned; zero is "not initialised"): the paper's
/// (`pid_route_init`) or one of a gains file's (`pid_route_init_words`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct PidRoute {
    // `MaybeUninit`: as for `PidPlant`, the value written here has padding bytes.
    opaque: [MaybeUninit<u64>; PID_ROUTE_WORDS],
}

// SAFETY: an array of `MaybeUninit<u64>` and nothing else; the size and alignment are asserted below.
unsafe impl Storage for PidRoute {
    type Value = Route;
    const MAGIC: u32 = magic(*b"ROUT", size_of::<Route>());
}
const _: () = assert!(fits::<PidRoute, Route>(), "Route outgrew PID_ROUTE_WORDS");

/// Not initialised (all zero), as a C `static` starts; for Rust callers.
impl Default for PidRoute {
    fn default() -> Self {
        Self {
            opaque: [MaybeUninit::new(0); PID_ROUTE_WORDS],
        }
    }
}

/// Most words `pid_route_init_words` reads: the train route's segment count, then 4 words
/// for each of up to 32 segments of both routes (`plant_model::MAX_ROUTES_WORDS`).
pub const PID_ROUTES_MAX_WORDS: usize = 257;
const _: () = assert!(PID_ROUTES_MAX_WORDS == plant_model::MAX_ROUTES_WORDS);

fn route(route: u32) -> Option<Route> {
    match route {
        PID_ROUTE_TRAIN => Some(Route::train()),
        PID_ROUTE_TEST => Some(Route::test()),
        _ => None,
    }
}

/// The preset `preset` (`"husky"`, `"morse-like"`, `"fopdt"`: the `PLANT` of a gains
/// file) at rest into `plant`. Returns `PID_OK`, or `PID_ERROR_UNKNOWN_VALUE |
/// PID_FIELD_PRESET`, or the code of a refused pointer.
///
/// # Safety
/// `plant` is NULL or points to a `PidPlant` nothing else uses during the call; `preset`
/// is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn pid_plant_init(
    plant: *mut PidPlant,
    preset: *const core::ffi::c_char,
) -> i32 {
    // SAFETY: `preset` is NULL or NUL-terminated, unchanged during the call (the contract).
    let name = unsafe { storage::read_c_str(preset) };
    error::status((|| {
        let name = name.map_err(|r| error::refused(r, PID_FIELD_PRESET))?;
        let value = AnyPlant::preset(name).ok_or(PID_ERROR_UNKNOWN_VALUE | PID_FIELD_PRESET)?;
        // SAFETY: `plant` is NULL or a `PidPlant` nothing else uses (the contract).
        unsafe { storage::init(plant, value) }.map_err(|r| error::refused(r, PID_FIELD_STORAGE))
    })())
}

/// The preset `preset` with the parameters `words` (`count` of them: a gains file's
/// `GAINS_PLANT_PARAMS`, as `plant_model::AnyPlant::to_words` wrote them, its
/// `[controller]` section included) at rest into `plant`: the very plant the gains were
/// tuned on. Returns `PID_OK`, `PID_ERROR_UNKNOWN_VALUE | PID_FIELD_PRESET`,
/// `PID_ERROR_OTHER | PID_FIELD_PLANT_PARAMS` for words the preset refuses, or the code of
/// a refused pointer.
///
/// # Safety
/// As for `pid_plant_init`; `words` is NULL or valid for reads of `count` words.
#[no_mangle]
pub unsafe extern "C" fn pid_plant_init_words(
    plant: *mut PidPlant,
    preset: *const core::ffi::c_char,
    words: *const u32,
    count: usize,
) -> i32 {
    // SAFETY: `preset` is NULL or NUL-terminated, unchanged during the call (the contract).
    let name = unsafe { storage::read_c_str(preset) };
    error::status((|| {
        let name = name.map_err(|r| error::refused(r, PID_FIELD_PRESET))?;
        if AnyPlant::preset(name).is_none() {
            return Err(PID_ERROR_UNKNOWN_VALUE | PID_FIELD_PRESET);
        }
        if words.is_null() {
            return Err(PID_ERROR_NULL | PID_FIELD_PLANT_PARAMS);
        }
        if !words.is_aligned() {
            return Err(PID_ERROR_MISALIGNED | PID_FIELD_PLANT_PARAMS);
        }
        // More words than any preset takes is a wrong count (a `sizeof` in bytes), not a
        // plant: refused before the slice is made.
        if count > plant_model::MAX_WORDS {
            return Err(PID_ERROR_OTHER | PID_FIELD_PLANT_PARAMS);
        }
        // SAFETY: not NULL, aligned, valid for `count` reads (the contract).
        let words = unsafe { core::slice::from_raw_parts(words, count) };
        let value = AnyPlant::from_words(name, words)
            .map_err(|_| PID_ERROR_OTHER | PID_FIELD_PLANT_PARAMS)?;
        // SAFETY: `plant` is NULL or a `PidPlant` nothing else uses (the contract).
        unsafe { storage::init(plant, value) }.map_err(|r| error::refused(r, PID_FIELD_STORAGE))
    })())
}

/// Back to rest: velocities 0, delay lines empty. Does nothing when `plant` is refused.
///
/// # Safety
/// `plant` is NULL, or points to a `PidPlant` that is zeroed or was passed to
/// `pid_plant_init`, and that nothing else uses during the call.
#[no_mangle]
pub unsafe extern "C" fn pid_plant_reset(plant: *mut PidPlant) {
    // SAFETY: the caller's contract is `get_mut`'s, for the duration of this call.
    if let Ok(plant) = unsafe { storage::get_mut(plant) } {
        plant.reset();
    }
}

/// Holds `command` for one 50 Hz period and returns the measurement at its end. Returns
/// zeros when `plant` is refused.
///
/// # Safety
/// As for `pid_plant_reset`.
#[no_mangle]
pub unsafe extern "C" fn pid_plant_step(plant: *mut PidPlant, command: PidTwistF32) -> PidTwistF32 {
    // SAFETY: the caller's contract is `get_mut`'s, for the duration of this call.
    match unsafe { storage::get_mut(plant) } {
        Ok(plant) => plant.step(command.into()).into(),
        Err(_) => PidTwistF32::default(),
    }
}

/// Samples of `route` (`PID_ROUTE_TRAIN` or `PID_ROUTE_TEST`): 300 (6 s at 50 Hz); 0 for
/// another value.
#[no_mangle]
pub extern "C" fn pid_route_samples(route: u32) -> u32 {
    self::route(route).map_or(0, |r| u32::try_from(r.len()).unwrap_or(u32::MAX))
}

/// The setpoint of `route` at sample `k` (the last one held past the end; zeros for an
/// unknown route).
#[no_mangle]
pub extern "C" fn pid_route_setpoint(route: u32, k: u32) -> PidTwistF32 {
    self::route(route).map_or(PidTwistF32::default(), |r| {
        r.setpoint(usize::try_from(k).unwrap_or(usize::MAX)).into()
    })
}

/// The paper's route `which` (`PID_ROUTE_TRAIN` or `PID_ROUTE_TEST`) into `route`. Returns
/// `PID_OK`, `PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ROUTE`, or the code of a refused pointer.
///
/// # Safety
/// `route` is NULL or points to a `PidRoute` nothing else uses during the call.
#[no_mangle]
pub unsafe extern "C" fn pid_route_init(route: *mut PidRoute, which: u32) -> i32 {
    error::status((|| {
        let value = self::route(which).ok_or(PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ROUTE)?;
        // SAFETY: `route` is NULL or a `PidRoute` nothing else uses (the contract).
        unsafe { storage::init(route, value) }.map_err(|r| error::refused(r, PID_FIELD_STORAGE))
    })())
}

/// Route `which` (`PID_ROUTE_TRAIN` or `PID_ROUTE_TEST`) of the routes in `words` (`count`
/// of them: a gains file's `GAINS_ROUTES`, as `plant_model::routes_to_words` wrote them,
/// for a file tuned on `--routes`) into `route`: the very route the gains were tuned or
/// tested on. Returns `PID_OK`, `PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ROUTE`,
/// `PID_ERROR_OTHER | PID_FIELD_ROUTES` for words that are not two routes (more than
/// `PID_ROUTES_MAX_WORDS` included), or the code of a refused pointer.
///
/// # Safety
/// As for `pid_route_init`; `words` is NULL or valid for reads of `count` words.
#[no_mangle]
pub unsafe extern "C" fn pid_route_init_words(
    route: *mut PidRoute,
    which: u32,
    words: *const u32,
    count: usize,
) -> i32 {
    error::status((|| {
        if which != PID_ROUTE_TRAIN && which != PID_ROUTE_TEST {
            return Err(PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ROUTE);
        }
        if words.is_null() {
            return Err(PID_ERROR_NULL | PID_FIELD_ROUTES);
        }
        if !words.is_aligned() {
            return Err(PID_ERROR_MISALIGNED | PID_FIELD_ROUTES);
        }
        // A wrong count (a `sizeof` in bytes, say) is refused before the slice is made.
        if count > PID_ROUTES_MAX_WORDS {
            return Err(PID_ERROR_OTHER | PID_FIELD_ROUTES);
        }
        // SAFETY: not NULL, aligned, valid for `count` reads (the contract).
        let words = unsafe { core::slice::from_raw_parts(words, count) };
        let (train, test) = plant_model::routes_from_words(words)
            .map_err(|_| PID_ERROR_OTHER | PID_FIELD_ROUTES)?;
        let value = if which == PID_ROUTE_TRAIN {
            train
        } else {
            test
        };
        // SAFETY: `route` is NULL or a `PidRoute` nothing else uses (the contract).
        unsafe { storage::init(route, value) }.map_err(|r| error::refused(r, PID_FIELD_STORAGE))
    })())
}

/// Samples of the route in `route` (50 Hz); 0 when `route` is refused.
///
/// # Safety
/// `route` is NULL, or points to a `PidRoute` that is zeroed or was passed to
/// `pid_route_init` or `pid_route_init_words`, and that nothing writes during the call.
#[no_mangle]
pub unsafe extern "C" fn pid_route_len(route: *const PidRoute) -> u32 {
    // SAFETY: the caller's contract is `get`'s, for the duration of this call.
    match unsafe { storage::get(route) } {
        Ok(route) => u32::try_from(route.len()).unwrap_or(u32::MAX),
        Err(_) => 0,
    }
}

/// The setpoint of the route in `route` at sample `k` (the last one held past the end);
/// zeros when `route` is refused.
///
/// # Safety
/// As for `pid_route_len`.
#[no_mangle]
pub unsafe extern "C" fn pid_route_at(route: *const PidRoute, k: u32) -> PidTwistF32 {
    // SAFETY: the caller's contract is `get`'s, for the duration of this call.
    match unsafe { storage::get(route) } {
        Ok(route) => route
            .setpoint(usize::try_from(k).unwrap_or(usize::MAX))
            .into(),
        Err(_) => PidTwistF32::default(),
    }
}

/// A fixed buffer that `fmt::Write` fills (an `f32` never needs more than 32 bytes).
struct Text {
    bytes: [u8; 32],
    len: usize,
}

impl Write for Text {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        let slot = self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?;
        slot.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Writes `x` as Rust's `{:?}` writes it (the shortest decimal that reads back to the
/// same `float`: `0.011970844`, `1e-5`, `3.4028235e38`, `NaN`, `inf`), which is how
/// `tuner-host` prints every AE, into `buf` as `snprintf` would. Returns the length of
/// the text; 32 bytes hold any `float`.
///
/// # Safety
/// `buf` is NULL or valid for writes of `capacity` bytes.
#[no_mangle]
pub unsafe extern "C" fn pid_format_f32(
    x: f32,
    buf: *mut core::ffi::c_char,
    capacity: usize,
) -> usize {
    let mut text = Text {
        bytes: [0; 32],
        len: 0,
    };
    let _ = write!(text, "{}", shortest::ShortestF32(x));
    let s = text
        .bytes
        .get(..text.len)
        .and_then(|b| core::str::from_utf8(b).ok())
        .unwrap_or("");
    // SAFETY: the caller's contract is `write_c_text`'s; `c_char` and `u8` are the same size.
    unsafe { storage::write_c_text(buf.cast::<u8>(), capacity, &[s]) }
}
