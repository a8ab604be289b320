//! Dead time in samples, whole and fractional, and the input history the linear presets
//! read their delayed command from.

use crate::error::{non_negative, PlantError};
use crate::SAMPLE_TIME_S;

/// Inputs kept: the current one and the 63 before it.
pub(crate) const HISTORY_LEN: usize = 64;

/// Longest dead time of a linear preset, samples (1.26 s at 50 Hz).
pub const MAX_DEAD_TIME_SAMPLES: f32 = (HISTORY_LEN - 1) as f32;

/// How far a dead time may be from a whole number of samples and still count as whole
/// (f32 division is inexact: 0.06 / 0.02 is not exactly 3).
const WHOLE_SAMPLE_TOLERANCE: f32 = 1e-4;

/// A validated dead time: `whole + fraction` samples, `0 <= fraction < 1`, at most
/// [`MAX_DEAD_TIME_SAMPLES`] in all.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DeadTime {
    pub(crate) whole: usize,
    pub(crate) fraction: f32,
}

impl DeadTime {
    /// `dead_time_s` in samples.
    pub(crate) fn new(dead_time_s: f32) -> Result<Self, PlantError> {
        let theta = non_negative(dead_time_s, "dead_time_s")?;
        let samples = theta / SAMPLE_TIME_S;
        if samples > MAX_DEAD_TIME_SAMPLES + WHOLE_SAMPLE_TOLERANCE {
            return Err(PlantError::Invalid {
                name: "dead_time_s",
                reason: "must be at most 63 samples (1.26 s)",
            });
        }
        let nearest = libm::roundf(samples);
        let (whole, fraction) = if libm::fabsf(samples - nearest) <= WHOLE_SAMPLE_TOLERANCE {
            (nearest, 0.0)
        } else {
            let floor = libm::floorf(samples);
            (floor, samples - floor)
        };
        // `whole` is a whole number in 0..=63 here (checked above), so the cast is exact;
        // with a fraction it is at most 62, so `whole + 1` is still in the history.
        Ok(Self {
            whole: whole as usize,
            fraction,
        })
    }
}

/// The last [`HISTORY_LEN`] inputs, zero at first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct InputHistory {
    buffer: [f32; HISTORY_LEN],
    /// Index of the newest input.
    newest: usize,
}

impl InputHistory {
    pub(crate) const fn new() -> Self {
        Self {
            buffer: [0.0; HISTORY_LEN],
            newest: 0,
        }
    }

    pub(crate) fn reset(&mut self) {
        *self = Self::new();
    }

    #[inline(always)]
    pub(crate) fn push(&mut self, u: f32) {
        self.newest = (self.newest + 1) % HISTORY_LEN;
        if let Some(slot) = self.buffer.get_mut(self.newest) {
            *slot = u;
        }
    }

    /// The input pushed `samples` pushes before the newest (0: the newest); 0 beyond the
    /// history.
    #[inline(always)]
    pub(crate) fn back(&self, samples: usize) -> f32 {
        if samples >= HISTORY_LEN {
            return 0.0;
        }
        let index = (self.newest + HISTORY_LEN - samples) % HISTORY_LEN;
        self.buffer.get(index).copied().unwrap_or(0.0)
    }
}
