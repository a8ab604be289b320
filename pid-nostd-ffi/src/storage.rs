//! Rust values in memory the C program owns.
//!
//! C sees an opaque struct of integer words (`PidF32`, `PidPlant`) whose size and
//! alignment are fixed constants of the header, so a `static` or a stack variable is all
//! the storage a controller needs. Inside, the words hold a [`Slot`]: a magic number that
//! says "initialised, and of this type", then the value. Reading the magic first is what
//! makes a call on storage that was zeroed but never initialised (a `static`, or
//! `memset` stack memory), or holds another type (a `PidPlant` passed where a `PidF32` is
//! expected), a refused call instead of undefined behaviour: the words are plain integers,
//! any bit pattern is a valid `u32`, and only after the magic matches are they read as
//! the value, which `init` wrote there. (Memory never written at all, a stack variable
//! left uninitialised, cannot be told from anything: C zeroes or initialises it first.)
//!
//! All of the crate's pointer handling is here; the ABI modules only call these
//! functions.
#![allow(unsafe_code)]

use core::mem::{align_of, size_of};

/// A value of type `T` in caller memory, behind the magic word of its type.
#[repr(C)]
pub(crate) struct Slot<T> {
    magic: u32,
    value: T,
}

/// Why a pointer from C was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Refused {
    /// The pointer is NULL.
    Null,
    /// The pointer is not aligned for the storage type.
    Misaligned,
    /// The storage was never initialised (or holds another type).
    NotInitialized,
}

/// C storage of `WORDS` words that can hold a `Slot<T>`. Implemented by the opaque
/// structs of the header, whose layout (an array of `u32`) this relies on.
///
/// # Safety
/// `Self` must be `#[repr(C)]` and consist of `MaybeUninit<u32>` or `MaybeUninit<u64>`
/// words only (so a Rust copy of the padding bytes of the value inside is no read of
/// uninitialised integers; the first four bytes, the magic, are written by [`init`] or
/// zeroed by the caller, and any bit pattern of them is a valid `u32`),
/// with `size_of::<Slot<Self::Value>>() <= size_of::<Self>()` and
/// `align_of::<Slot<Self::Value>>() <= align_of::<Self>()` (checked by [`fits`] in a
/// `const` assertion next to each implementation).
pub(crate) unsafe trait Storage: Sized {
    /// The Rust value kept in it.
    type Value;
    /// Marks an initialised slot of this type.
    const MAGIC: u32;
}

/// The version of the layouts kept in storage: bump it whenever `Pid<f32>` or `AnyPlant`
/// (pid-nostd, plant-model) change the order or meaning of their fields at the same size —
/// the size is mixed into the magic anyway (see [`magic`]).
pub(crate) const LAYOUT_VERSION: u32 = 1;

/// The magic word of a storage type: its four-letter tag mixed with the size of the value
/// it holds and [`LAYOUT_VERSION`], so storage initialised by a build with another layout
/// of the value (memory kept across a firmware update, say) reads as not initialised
/// rather than as a value. A size change is caught by itself; a reorder at the same size
/// only through the version.
pub(crate) const fn magic(tag: [u8; 4], value_size: usize) -> u32 {
    u32::from_be_bytes(tag) ^ ((value_size as u32) << 8).rotate_left(13) ^ (LAYOUT_VERSION << 28)
}

/// Whether `Slot<T>` fits in `S`: for the `const` assertions of the [`Storage`] impls.
pub(crate) const fn fits<S, T>() -> bool {
    size_of::<Slot<T>>() <= size_of::<S>() && align_of::<Slot<T>>() <= align_of::<S>()
}

/// Null and alignment checks.
fn check<S>(storage: *const S) -> Result<(), Refused> {
    if storage.is_null() {
        Err(Refused::Null)
    } else if !storage.is_aligned() {
        Err(Refused::Misaligned)
    } else {
        Ok(())
    }
}

/// Writes `value` into `storage`, which holds a valid value from then on.
///
/// # Safety
/// `storage` is NULL, or points to memory valid for writes of `size_of::<S>()` bytes that
/// no other reference aliases during the call.
pub(crate) unsafe fn init<S: Storage>(storage: *mut S, value: S::Value) -> Result<(), Refused> {
    check(storage)?;
    let slot = storage.cast::<Slot<S::Value>>();
    // SAFETY: not NULL and aligned (checked), for `S` and so for `Slot` (its alignment is at
    // most `S`'s, `Storage`'s contract); in bounds, as `Slot` is no larger than `S`; and
    // writable with no alias, by this function's contract. `write` drops nothing, so the
    // old bytes need not be a valid value.
    unsafe {
        slot.write(Slot {
            magic: S::MAGIC,
            value,
        });
    }
    Ok(())
}

/// The value in `storage`, when it was initialised.
///
/// # Safety
/// `storage` is NULL, or points to initialised memory (e.g. zeroed, or passed to [`init`]
/// before) valid for reads and writes of `size_of::<S>()` bytes that nothing else
/// accesses for `'a`.
pub(crate) unsafe fn get_mut<'a, S: Storage>(storage: *mut S) -> Result<&'a mut S::Value, Refused> {
    check(storage)?;
    let slot = storage.cast::<Slot<S::Value>>();
    // SAFETY: aligned, in bounds and initialised memory (as above); the magic is the first
    // four bytes of `S`, an array of integers, so any bits are a valid value to read.
    let magic = unsafe { (*slot).magic };
    if magic != S::MAGIC {
        return Err(Refused::NotInitialized);
    }
    // SAFETY: the magic says `init` wrote a `Slot<S::Value>` here (a copy made by C, e.g.
    // by `memcpy` or struct assignment, is a valid copy too: the values are `Copy` data
    // without pointers); nothing else accesses it for `'a` (the contract).
    Ok(unsafe { &mut (*slot).value })
}

/// The value in `storage`, when it was initialised (read only).
///
/// # Safety
/// As for [`get_mut`], except that reads suffice and others may read at the same time.
pub(crate) unsafe fn get<'a, S: Storage>(storage: *const S) -> Result<&'a S::Value, Refused> {
    check(storage)?;
    let slot = storage.cast::<Slot<S::Value>>();
    // SAFETY: as in `get_mut`: aligned, in bounds, initialised, and a `u32` at the front.
    let magic = unsafe { (*slot).magic };
    if magic != S::MAGIC {
        return Err(Refused::NotInitialized);
    }
    // SAFETY: as in `get_mut`; shared access only.
    Ok(unsafe { &(*slot).value })
}

/// `*out = value`, unless `out` is NULL or misaligned.
///
/// # Safety
/// `out` is NULL or valid for a write of a `T`.
pub(crate) unsafe fn write_out<T>(out: *mut T, value: T) -> Result<(), Refused> {
    check(out)?;
    // SAFETY: not NULL, aligned, and valid for writes (the contract); `T` is plain data
    // here, nothing to drop.
    unsafe { out.write(value) };
    Ok(())
}

/// `*input`, unless `input` is NULL or misaligned.
///
/// # Safety
/// `input` is NULL or valid for a read of a `T` whose every bit pattern C can write is a
/// valid `T` (the ABI's structs of `float` and `uint32_t`).
pub(crate) unsafe fn read_in<T: Copy>(input: *const T) -> Result<T, Refused> {
    check(input)?;
    // SAFETY: not NULL, aligned and valid for reads of an initialised `T` (the contract).
    Ok(unsafe { input.read() })
}

/// Copies `text` into the C buffer `buf` of `capacity` bytes, truncated to
/// `capacity − 1` bytes and NUL-terminated (nothing is written when `capacity` is 0 or
/// `buf` is NULL), and returns the length of the whole text, as `snprintf` does.
///
/// # Safety
/// `buf` is NULL or valid for writes of `capacity` bytes.
pub(crate) unsafe fn write_c_text(buf: *mut u8, capacity: usize, text: &[&str]) -> usize {
    let total = text.iter().map(|part| part.len()).sum();
    if buf.is_null() || capacity == 0 {
        return total;
    }
    // Bytes are written through the raw pointer, never through a `&mut [u8]`: the
    // caller's buffer may be uninitialised, which a slice of `u8` must not be.
    let mut written = 0;
    for byte in text.iter().flat_map(|part| part.bytes()) {
        // Leave room for the NUL.
        if written + 1 >= capacity {
            break;
        }
        // SAFETY: `written < capacity - 1`: the offset stays inside the buffer the
        // contract makes valid for writes.
        let slot = unsafe { buf.add(written) };
        // SAFETY: in the buffer (above); `u8` has alignment 1.
        unsafe { slot.write(byte) };
        written += 1;
    }
    // SAFETY: `written <= capacity - 1`: inside the buffer.
    let end = unsafe { buf.add(written) };
    // SAFETY: in the buffer (above).
    unsafe { end.write(0) };
    total
}

/// The NUL-terminated C string at `text`, when it is UTF-8.
#[cfg(feature = "plant")]
///
/// # Safety
/// `text` is NULL or points to a NUL-terminated string that stays unchanged for `'a`.
pub(crate) unsafe fn read_c_str<'a>(text: *const core::ffi::c_char) -> Result<&'a str, Refused> {
    if text.is_null() {
        return Err(Refused::Null);
    }
    // SAFETY: not NULL and NUL-terminated, unchanged for `'a` (the contract).
    let c_str = unsafe { core::ffi::CStr::from_ptr(text) };
    // Not UTF-8: no preset has that name, and the empty name says so.
    Ok(c_str.to_str().unwrap_or(""))
}
