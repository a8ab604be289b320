//! The arithmetic [`Pid::update`](crate::Pid::update) is written once over: one value of
//! a [`Scalar`] (its conditions are `bool`), or `L` controllers' `f32` values side by side
//! ([`F32Lanes`], conditions one per lane), so that [`PidLanes`](crate::PidLanes) runs the
//! very same update code on `L` controllers at once.
//!
//! Every operation of [`F32Lanes`] is `f32`'s [`Scalar`] operation on each lane (no fused
//! multiply-add, no reassociation), and every choice is made per lane by a select, so a
//! lane's bits are those of the scalar controller with that lane's coefficients and inputs.

use crate::Scalar;
use core::fmt::Debug;

/// What the update needs of its numbers. Sealed in effect: crate-private.
pub(crate) trait Arith: Copy + Debug {
    /// The integral's type ([`Scalar::Accumulator`]).
    type Acc: Copy + Debug;
    /// A condition: `bool`, or one per lane.
    type Mask: Copy + Debug;
    const ZERO: Self;
    const ALL: Self::Mask;
    const NONE: Self::Mask;

    fn plus(self, rhs: Self) -> Self;
    fn minus(self, rhs: Self) -> Self;
    fn times(self, rhs: Self) -> Self;
    fn negated(self) -> Self;
    fn finite_mask(self) -> Self::Mask;
    fn gt_mask(self, rhs: Self) -> Self::Mask;
    fn lt_mask(self, rhs: Self) -> Self::Mask;
    fn ne_mask(self, rhs: Self) -> Self::Mask;
    /// [`Scalar::min_of`].
    fn lane_min(self, other: Self) -> Self;
    /// [`Scalar::max_of`].
    fn lane_max(self, other: Self) -> Self;
    /// [`Scalar::clamp_to`].
    fn limited(self, lo: Self, hi: Self) -> Self;

    fn to_acc(self) -> Self::Acc;
    fn from_acc(acc: Self::Acc) -> Self;
    fn mul_acc(self, rhs: Self) -> Self::Acc;
    fn acc_mul(acc: Self::Acc, rhs: Self) -> Self::Acc;
    fn acc_add(a: Self::Acc, b: Self::Acc) -> Self::Acc;
    fn acc_gt(a: Self::Acc, b: Self::Acc) -> Self::Mask;
    fn acc_lt(a: Self::Acc, b: Self::Acc) -> Self::Mask;
    fn acc_ne(a: Self::Acc, b: Self::Acc) -> Self::Mask;

    /// `a && b`: on a scalar `b` is computed only if `a` holds (the firmware's code skips
    /// the work, as a branch would); on lanes both are.
    fn and_then(a: Self::Mask, b: impl FnOnce() -> Self::Mask) -> Self::Mask;
    /// `a || b`, `b` computed only if needed on a scalar (see [`Arith::and_then`]).
    fn or_else(a: Self::Mask, b: impl FnOnce() -> Self::Mask) -> Self::Mask;
    /// `if mask { yes() } else { no() }`: on a scalar one side is computed, on lanes both.
    fn select_with(mask: Self::Mask, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self)
        -> Self;
    /// [`Arith::select_with`] for the accumulator.
    fn acc_select_with(
        mask: Self::Mask,
        yes: impl FnOnce() -> Self::Acc,
        no: impl FnOnce() -> Self::Acc,
    ) -> Self::Acc;
    fn mask_select(mask: Self::Mask, yes: Self::Mask, no: Self::Mask) -> Self::Mask;
    /// Every lane set (the one value, for a scalar).
    fn all(mask: Self::Mask) -> bool;
    /// Some lane set (the one value, for a scalar).
    fn any(mask: Self::Mask) -> bool;
}

/// One scalar: the [`Scalar`] operations themselves, conditions as `bool`.
impl<T: Scalar> Arith for T {
    type Acc = T::Accumulator;
    type Mask = bool;
    const ZERO: Self = T::ZERO;
    const ALL: bool = true;
    const NONE: bool = false;

    #[inline(always)]
    fn plus(self, rhs: Self) -> Self {
        self.add_sat(rhs)
    }
    #[inline(always)]
    fn minus(self, rhs: Self) -> Self {
        self.sub_sat(rhs)
    }
    #[inline(always)]
    fn times(self, rhs: Self) -> Self {
        self.mul_sat(rhs)
    }
    #[inline(always)]
    fn negated(self) -> Self {
        self.neg_sat()
    }
    #[inline(always)]
    fn finite_mask(self) -> bool {
        self.is_finite()
    }
    #[inline(always)]
    fn gt_mask(self, rhs: Self) -> bool {
        self > rhs
    }
    #[inline(always)]
    fn lt_mask(self, rhs: Self) -> bool {
        self < rhs
    }
    #[inline(always)]
    fn ne_mask(self, rhs: Self) -> bool {
        self != rhs
    }
    #[inline(always)]
    fn lane_min(self, other: Self) -> Self {
        Scalar::min_of(self, other)
    }
    #[inline(always)]
    fn lane_max(self, other: Self) -> Self {
        Scalar::max_of(self, other)
    }
    #[inline(always)]
    fn limited(self, lo: Self, hi: Self) -> Self {
        Scalar::clamp_to(self, lo, hi)
    }
    #[inline(always)]
    fn to_acc(self) -> T::Accumulator {
        self.to_accumulator()
    }
    #[inline(always)]
    fn from_acc(acc: T::Accumulator) -> Self {
        T::from_accumulator(acc)
    }
    #[inline(always)]
    fn mul_acc(self, rhs: Self) -> T::Accumulator {
        self.mul_accumulate(rhs)
    }
    #[inline(always)]
    fn acc_mul(acc: T::Accumulator, rhs: Self) -> T::Accumulator {
        T::accumulator_mul(acc, rhs)
    }
    #[inline(always)]
    fn acc_add(a: T::Accumulator, b: T::Accumulator) -> T::Accumulator {
        T::accumulator_add(a, b)
    }
    #[inline(always)]
    fn acc_gt(a: T::Accumulator, b: T::Accumulator) -> bool {
        a > b
    }
    #[inline(always)]
    fn acc_lt(a: T::Accumulator, b: T::Accumulator) -> bool {
        a < b
    }
    #[inline(always)]
    fn acc_ne(a: T::Accumulator, b: T::Accumulator) -> bool {
        a != b
    }
    #[inline(always)]
    fn and_then(a: bool, b: impl FnOnce() -> bool) -> bool {
        a && b()
    }
    #[inline(always)]
    fn or_else(a: bool, b: impl FnOnce() -> bool) -> bool {
        a || b()
    }
    #[inline(always)]
    fn select_with(mask: bool, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self {
        if mask {
            yes()
        } else {
            no()
        }
    }
    #[inline(always)]
    fn acc_select_with(
        mask: bool,
        yes: impl FnOnce() -> T::Accumulator,
        no: impl FnOnce() -> T::Accumulator,
    ) -> T::Accumulator {
        if mask {
            yes()
        } else {
            no()
        }
    }
    #[inline(always)]
    fn mask_select(mask: bool, yes: bool, no: bool) -> bool {
        if mask {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
}

/// `L` lanes of `f32`, one controller's value in each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct F32Lanes<const L: usize>(pub(crate) [f32; L]);

/// A lane's condition: all bits set (true) or none (false), so that a select is a bitwise
/// blend of the two values' bits, exactly one of them, in vector registers.
const SET: u32 = u32::MAX;

/// All bits of a lane set if `condition`.
#[inline(always)]
fn bits(condition: bool) -> u32 {
    0u32.wrapping_sub(u32::from(condition))
}

impl<const L: usize> F32Lanes<L> {
    #[inline(always)]
    fn zip(self, rhs: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut out = self.0;
        for (o, b) in out.iter_mut().zip(rhs.0) {
            *o = f(*o, b);
        }
        Self(out)
    }

    /// Lane by lane `yes` where `mask` is set, else `no`: a blend of their bits.
    #[inline(always)]
    fn select(mask: [u32; L], yes: Self, no: Self) -> Self {
        let mut out = no.0;
        for ((o, m), y) in out.iter_mut().zip(mask).zip(yes.0) {
            // `no` with the bits where it differs from `yes` flipped in the set lanes.
            *o = f32::from_bits(o.to_bits() ^ ((o.to_bits() ^ y.to_bits()) & m));
        }
        Self(out)
    }

    #[inline(always)]
    fn test(self, rhs: Self, f: impl Fn(f32, f32) -> bool) -> [u32; L] {
        let mut out = [0; L];
        for ((o, a), b) in out.iter_mut().zip(self.0).zip(rhs.0) {
            *o = bits(f(a, b));
        }
        out
    }
}

#[inline(always)]
fn masks<const L: usize>(a: [u32; L], b: [u32; L], f: impl Fn(u32, u32) -> u32) -> [u32; L] {
    let mut out = a;
    for (o, b) in out.iter_mut().zip(b) {
        *o = f(*o, b);
    }
    out
}

impl<const L: usize> Arith for F32Lanes<L> {
    type Acc = Self;
    type Mask = [u32; L];
    const ZERO: Self = Self([0.0; L]);
    const ALL: [u32; L] = [SET; L];
    const NONE: [u32; L] = [0; L];

    #[inline(always)]
    fn plus(self, rhs: Self) -> Self {
        self.zip(rhs, Scalar::add_sat)
    }
    #[inline(always)]
    fn minus(self, rhs: Self) -> Self {
        self.zip(rhs, Scalar::sub_sat)
    }
    #[inline(always)]
    fn times(self, rhs: Self) -> Self {
        self.zip(rhs, Scalar::mul_sat)
    }
    #[inline(always)]
    fn negated(self) -> Self {
        Self(self.0.map(Scalar::neg_sat))
    }
    #[inline(always)]
    fn finite_mask(self) -> [u32; L] {
        self.0.map(|x| bits(x.is_finite()))
    }
    #[inline(always)]
    fn gt_mask(self, rhs: Self) -> [u32; L] {
        self.test(rhs, |a, b| a > b)
    }
    #[inline(always)]
    fn lt_mask(self, rhs: Self) -> [u32; L] {
        self.test(rhs, |a, b| a < b)
    }
    #[inline(always)]
    fn ne_mask(self, rhs: Self) -> [u32; L] {
        self.test(rhs, |a, b| a != b)
    }
    #[inline(always)]
    fn lane_min(self, other: Self) -> Self {
        Self::select(other.lt_mask(self), other, self)
    }
    #[inline(always)]
    fn lane_max(self, other: Self) -> Self {
        Self::select(other.gt_mask(self), other, self)
    }
    #[inline(always)]
    fn limited(self, lo: Self, hi: Self) -> Self {
        self.lane_max(lo).lane_min(hi)
    }
    #[inline(always)]
    fn to_acc(self) -> Self {
        self
    }
    #[inline(always)]
    fn from_acc(acc: Self) -> Self {
        acc
    }
    #[inline(always)]
    fn mul_acc(self, rhs: Self) -> Self {
        self.zip(rhs, Scalar::mul_accumulate)
    }
    #[inline(always)]
    fn acc_mul(acc: Self, rhs: Self) -> Self {
        acc.zip(rhs, f32::accumulator_mul)
    }
    #[inline(always)]
    fn acc_add(a: Self, b: Self) -> Self {
        a.zip(b, f32::accumulator_add)
    }
    #[inline(always)]
    fn acc_gt(a: Self, b: Self) -> [u32; L] {
        a.gt_mask(b)
    }
    #[inline(always)]
    fn acc_lt(a: Self, b: Self) -> [u32; L] {
        a.lt_mask(b)
    }
    #[inline(always)]
    fn acc_ne(a: Self, b: Self) -> [u32; L] {
        a.ne_mask(b)
    }
    #[inline(always)]
    fn and_then(a: [u32; L], b: impl FnOnce() -> [u32; L]) -> [u32; L] {
        masks(a, b(), |a, b| a & b)
    }
    #[inline(always)]
    fn or_else(a: [u32; L], b: impl FnOnce() -> [u32; L]) -> [u32; L] {
        masks(a, b(), |a, b| a | b)
    }
    #[inline(always)]
    fn select_with(mask: [u32; L], yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self {
        Self::select(mask, yes(), no())
    }
    #[inline(always)]
    fn acc_select_with(
        mask: [u32; L],
        yes: impl FnOnce() -> Self,
        no: impl FnOnce() -> Self,
    ) -> Self {
        Self::select(mask, yes(), no())
    }
    #[inline(always)]
    fn mask_select(mask: [u32; L], yes: [u32; L], no: [u32; L]) -> [u32; L] {
        let mut out = no;
        for ((o, m), y) in out.iter_mut().zip(mask).zip(yes) {
            *o ^= (*o ^ y) & m;
        }
        out
    }
    #[inline(always)]
    fn all(mask: [u32; L]) -> bool {
        mask.iter().fold(SET, |all, &m| all & m) == SET
    }
    #[inline(always)]
    fn any(mask: [u32; L]) -> bool {
        mask.iter().fold(0, |any, &m| any | m) != 0
    }
}
