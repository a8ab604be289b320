//! `L` values of `f32` operated on together, lane by lane: the plants' arithmetic written
//! once for one plant (`L = 1`) and for the lanes of [`run_episodes`](crate::run_episodes).
//! Every operation is the scalar IEEE operation on each lane (no fused multiply-add, no
//! reassociation), so a lane's bits are those of the scalar code; each one is a loop over a
//! fixed-size array that the compiler turns into vector instructions.

use core::ops::{Add, Mul, Sub};

/// `L` lanes of `f32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct F32s<const L: usize>(pub(crate) [f32; L]);

/// `L` lanes of a condition.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mask<const L: usize>([bool; L]);

impl<const L: usize> F32s<L> {
    /// Every lane `x`.
    #[inline(always)]
    pub(crate) const fn splat(x: f32) -> Self {
        Self([x; L])
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f32) -> f32) -> Self {
        Self(self.0.map(f))
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut out = self.0;
        for (o, b) in out.iter_mut().zip(other.0) {
            *o = f(*o, b);
        }
        Self(out)
    }

    #[inline(always)]
    fn test(self, other: Self, f: impl Fn(f32, f32) -> bool) -> Mask<L> {
        let mut out = [false; L];
        for ((o, a), b) in out.iter_mut().zip(self.0).zip(other.0) {
            *o = f(a, b);
        }
        Mask(out)
    }

    /// `|x|` (`libm::fabsf`: clears the sign bit).
    #[inline(always)]
    pub(crate) fn abs(self) -> Self {
        self.map(|x| f32::from_bits(x.to_bits() & 0x7fff_ffff))
    }

    /// `1 / x`.
    #[inline(always)]
    pub(crate) fn recip(self) -> Self {
        self.map(|x| 1.0 / x)
    }

    /// The square root, correctly rounded as IEEE 754 requires of every implementation, so
    /// the same bits everywhere. On the host (feature `std`) it is `f32::sqrt`, which
    /// vectorises; `libm::sqrtf` is an opaque `sqrtss` there.
    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        #[cfg(feature = "std")]
        {
            self.map(f32::sqrt)
        }
        #[cfg(not(feature = "std"))]
        {
            self.map(libm::sqrtf)
        }
    }

    /// `f32::clamp` on each lane (NaN stays NaN).
    #[inline(always)]
    pub(crate) fn clamp(self, lo: f32, hi: f32) -> Self {
        self.map(|x| x.clamp(lo, hi))
    }

    /// `magnitude` with the sign of `self` (`libm::copysignf`, a bit operation).
    #[inline(always)]
    pub(crate) fn sign_onto(self, magnitude: Self) -> Self {
        magnitude.zip(self, |m, s| {
            f32::from_bits((m.to_bits() & 0x7fff_ffff) | (s.to_bits() & 0x8000_0000))
        })
    }

    #[inline(always)]
    pub(crate) fn eq(self, other: Self) -> Mask<L> {
        self.test(other, |a, b| a == b)
    }

    #[inline(always)]
    pub(crate) fn le(self, other: Self) -> Mask<L> {
        self.test(other, |a, b| a <= b)
    }

    #[inline(always)]
    pub(crate) fn lt(self, other: Self) -> Mask<L> {
        self.test(other, |a, b| a < b)
    }

    #[inline(always)]
    pub(crate) fn gt(self, other: Self) -> Mask<L> {
        self.test(other, |a, b| a > b)
    }
}

impl<const L: usize> Mask<L> {
    /// `if mask { yes } else { no }`, lane by lane.
    #[inline(always)]
    pub(crate) fn select(self, yes: F32s<L>, no: F32s<L>) -> F32s<L> {
        let mut out = no.0;
        for ((o, m), y) in out.iter_mut().zip(self.0).zip(yes.0) {
            if m {
                *o = y;
            }
        }
        F32s(out)
    }

    /// Both conditions.
    #[inline(always)]
    pub(crate) fn and(self, other: Self) -> Self {
        let mut out = self.0;
        for (o, b) in out.iter_mut().zip(other.0) {
            *o &= b;
        }
        Mask(out)
    }
}

impl<const L: usize> Add for F32s<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, rhs: Self) -> Self {
        self.zip(rhs, |a, b| a + b)
    }
}

impl<const L: usize> Sub for F32s<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, rhs: Self) -> Self {
        self.zip(rhs, |a, b| a - b)
    }
}

impl<const L: usize> Mul for F32s<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, rhs: Self) -> Self {
        self.zip(rhs, |a, b| a * b)
    }
}

/// `scalar · lanes` (the scalar on the left, as in the formulas).
impl<const L: usize> Mul<F32s<L>> for f32 {
    type Output = F32s<L>;
    #[inline(always)]
    fn mul(self, rhs: F32s<L>) -> F32s<L> {
        F32s::splat(self) * rhs
    }
}

/// `lanes · scalar`.
impl<const L: usize> Mul<f32> for F32s<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, rhs: f32) -> Self {
        self * F32s::splat(rhs)
    }
}

/// `lanes + scalar`.
impl<const L: usize> Add<f32> for F32s<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, rhs: f32) -> Self {
        self + F32s::splat(rhs)
    }
}

/// `scalar − lanes`.
impl<const L: usize> Sub<F32s<L>> for f32 {
    type Output = F32s<L>;
    #[inline(always)]
    fn sub(self, rhs: F32s<L>) -> F32s<L> {
        F32s::splat(self) - rhs
    }
}

/// `if on { yes } else { no }` on each lane, as a blend of the two values' bits (a vector
/// blend, where a branch per lane would not vectorise): exactly one of them.
#[inline(always)]
pub(crate) fn blend<const L: usize>(on: &[bool; L], yes: &[f32; L], no: &mut [f32; L]) {
    for ((no, &yes), &on) in no.iter_mut().zip(yes).zip(on) {
        let mask = 0u32.wrapping_sub(u32::from(on));
        *no = f32::from_bits(no.to_bits() ^ ((no.to_bits() ^ yes.to_bits()) & mask));
    }
}
