//! A fixed-capacity delay line: what goes in comes out `len` pushes later.

use pid_nostd::Twist;

/// Longest delay a [`Delay`] holds, in samples.
pub(crate) const MAX_DELAY_SAMPLES: usize = 64;

/// Pushing `x` returns the value pushed `len` pushes ago (`zero` at first); `len == 0` is
/// a wire.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Delay<V> {
    buffer: [V; MAX_DELAY_SAMPLES],
    zero: V,
    len: usize,
    next: usize,
}

/// The delay of both channels of a plant.
pub(crate) type DelayLine = Delay<Twist<f32>>;

impl<V: Copy> Delay<V> {
    /// A delay of `len` samples, at most [`MAX_DELAY_SAMPLES`] (longer is cut to it; the
    /// constructors validate before), holding `zero` until filled.
    pub(crate) const fn with_zero(len: usize, zero: V) -> Self {
        Self {
            buffer: [zero; MAX_DELAY_SAMPLES],
            zero,
            len: if len > MAX_DELAY_SAMPLES {
                MAX_DELAY_SAMPLES
            } else {
                len
            },
            next: 0,
        }
    }

    /// All `zero` again.
    pub(crate) fn reset(&mut self) {
        self.buffer = [self.zero; MAX_DELAY_SAMPLES];
        self.next = 0;
    }

    /// Puts `value` in, returns the value from `len` pushes ago.
    #[inline]
    pub(crate) fn push(&mut self, value: V) -> V {
        match self.buffer.get_mut(self.next) {
            Some(slot) if self.len > 0 => {
                let out = *slot;
                *slot = value;
                self.next = if self.next + 1 >= self.len {
                    0
                } else {
                    self.next + 1
                };
                out
            }
            _ => value,
        }
    }
}

impl DelayLine {
    /// A delay of `len` samples of twists, zero at first.
    pub(crate) const fn new(len: usize) -> Self {
        Self::with_zero(len, Twist::new(0.0, 0.0))
    }
}
