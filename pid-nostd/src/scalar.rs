//! The numeric types a controller can run on.
//!
//! [`Scalar`] is sealed: it is implemented for `f32`, `f64` and, with the `fixed` feature,
//! for the `fixed` crate's `I16F16`, `I32F32`, `I8F24` and `I20F12`. Every operation the
//! controller uses is total: floating point follows IEEE 754 (the controller itself turns
//! non-finite results into a held output), fixed point saturates instead of overflowing,
//! and division is only ever `checked_div`, used once, when a configuration is validated.

use core::fmt::Debug;

mod sealed {
    pub trait Sealed {}
}

/// A number the controller can compute with. Sealed: see the [module docs](self).
///
/// The arithmetic methods are named `*_sat` because on fixed point they saturate at the
/// type's range; on floating point they are the plain IEEE operations.
///
/// ```
/// use pid_nostd::Scalar;
///
/// // Generic code crosses the f32 boundary with from_f32 / to_f32.
/// fn halve<T: Scalar>(x: T) -> T {
///     x.mul_sat(T::from_f32(0.5))
/// }
/// assert_eq!(halve(3.0_f32), 1.5);
/// # #[cfg(feature = "fixed")]
/// # {
/// use pid_nostd::fixed::types::I16F16;
/// assert_eq!(halve(I16F16::from_num(3)).to_f32(), 1.5);
/// // Fixed point saturates instead of overflowing, and has no NaN.
/// assert_eq!(<I16F16 as Scalar>::from_f32(1e9), I16F16::MAX);
/// assert_eq!(<I16F16 as Scalar>::from_f32(f32::NAN), I16F16::ZERO);
/// assert_eq!(I16F16::MAX.add_sat(I16F16::ONE), I16F16::MAX);
/// # }
/// ```
pub trait Scalar: Copy + PartialOrd + Debug + sealed::Sealed {
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;

    /// Converts from `f32`, saturating at the type's range; NaN becomes zero on fixed point.
    ///
    /// Not for sensor data that may be missing: on fixed point a NaN frame would become a
    /// real measurement of 0 and the controller would act on it. Convert measurements with
    /// [`checked_from_f32`](Scalar::checked_from_f32) and pass the `Option` to
    /// [`Pid::update_or_hold`](crate::Pid::update_or_hold).
    fn from_f32(value: f32) -> Self;
    /// Converts a measurement from `f32`: `None` for NaN and the infinities (no
    /// measurement: [`Pid::update_or_hold`](crate::Pid::update_or_hold) holds), otherwise
    /// [`from_f32`](Scalar::from_f32)'s value, rounded to nearest and, on fixed point,
    /// saturated at the type's range: a sensor reading beyond the range is still a
    /// reading, at the type's limit, so the loop keeps acting on it rather than holding.
    /// A finite *garbage* frame (a corrupted 1e9) is acted on as a full-scale reading too:
    /// firmware that can receive such frames checks their plausibility (range, rate of
    /// change) first and passes `None` for a rejected one.
    fn checked_from_f32(value: f32) -> Option<Self>;
    /// Converts to `f32` (rounding to nearest; fixed point always fits).
    fn to_f32(self) -> f32;
    /// `self + rhs`, saturating on fixed point.
    fn add_sat(self, rhs: Self) -> Self;
    /// `self - rhs`, saturating on fixed point.
    fn sub_sat(self, rhs: Self) -> Self;
    /// `self * rhs`, saturating on fixed point.
    fn mul_sat(self, rhs: Self) -> Self;
    /// `-self`, saturating on fixed point (`-MIN` is `MAX`).
    fn neg_sat(self) -> Self;
    /// `self / rhs`, or `None` when the divisor is zero or the quotient does not fit
    /// (is not finite, on floating point).
    fn checked_div(self, rhs: Self) -> Option<Self>;
    /// [`checked_div`](Scalar::checked_div) rounded to nearest (ties away from zero) on
    /// fixed point, where `checked_div` truncates; the same as `checked_div` on floating
    /// point, which rounds already.
    fn checked_div_nearest(self, rhs: Self) -> Option<Self>;
    /// `false` for NaN and the infinities; always `true` on fixed point.
    fn is_finite(self) -> bool;

    /// The type the controller's integral is accumulated in: the type itself on floating
    /// point, and on fixed point a 2×-wide type with twice the fractional bits (`I32F32`
    /// for `I16F16`, `I64F64` for `I32F32`, `I16F48` for `I8F24`, `I40F24` for `I20F12`).
    ///
    /// Why: an integral step `ki·h·e` is often far below one LSB of the scalar (ki = 2 at
    /// 50 Hz and e = 10⁻⁴ is 0.26 LSB of `I16F16`). Stored in the scalar itself, each step
    /// would be truncated (or rounded), so a slow integral stops short with a one-sided
    /// offset. In the wide type `ki·h` is exact and each step is rounded to 2⁻³² (for
    /// `I16F16`), so the integral moves by the true sum of its steps, as MCU DSP libraries
    /// accumulate in 64 bits. Its value never leaves the scalar's range (the integrator
    /// limits are scalars).
    type Accumulator: Copy + PartialOrd + Debug;
    /// `self` in the accumulator type (exact).
    fn to_accumulator(self) -> Self::Accumulator;
    /// An accumulator rounded to the nearest scalar (saturating on fixed point).
    fn from_accumulator(accumulator: Self::Accumulator) -> Self;
    /// `self * rhs` in the accumulator type: exact on fixed point, the plain product on
    /// floating point.
    fn mul_accumulate(self, rhs: Self) -> Self::Accumulator;
    /// `accumulator * rhs`, rounded to the accumulator's resolution and saturating on
    /// fixed point; the plain product on floating point.
    fn accumulator_mul(accumulator: Self::Accumulator, rhs: Self) -> Self::Accumulator;
    /// `a + b` in the accumulator type, saturating on fixed point.
    fn accumulator_add(a: Self::Accumulator, b: Self::Accumulator) -> Self::Accumulator;

    /// The smaller of two values (the first if they compare equal or are unordered).
    #[inline]
    fn min_of(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }

    /// The larger of two values (the first if they compare equal or are unordered).
    #[inline]
    fn max_of(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }

    /// `self` limited to `[lo, hi]`; never panics, even for `lo > hi` (then `hi` wins).
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        self.max_of(lo).min_of(hi)
    }
}

macro_rules! impl_float {
    ($t:ty) => {
        impl sealed::Sealed for $t {}
        impl Scalar for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline]
            fn from_f32(value: f32) -> Self {
                value as $t
            }
            #[inline]
            fn checked_from_f32(value: f32) -> Option<Self> {
                if value.is_finite() {
                    Some(value as $t)
                } else {
                    None
                }
            }
            #[inline]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline]
            fn add_sat(self, rhs: Self) -> Self {
                self + rhs
            }
            #[inline]
            fn sub_sat(self, rhs: Self) -> Self {
                self - rhs
            }
            #[inline]
            fn mul_sat(self, rhs: Self) -> Self {
                self * rhs
            }
            #[inline]
            fn neg_sat(self) -> Self {
                -self
            }
            #[inline]
            fn checked_div(self, rhs: Self) -> Option<Self> {
                let q = self / rhs;
                if q.is_finite() {
                    Some(q)
                } else {
                    None
                }
            }
            #[inline]
            fn checked_div_nearest(self, rhs: Self) -> Option<Self> {
                self.checked_div(rhs)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            // Floating point has no LSB to lose a step under: the integral stays in the
            // type itself, so its results are those of the plain formulas, bit for bit.
            type Accumulator = $t;
            #[inline]
            fn to_accumulator(self) -> Self {
                self
            }
            #[inline]
            fn from_accumulator(accumulator: Self) -> Self {
                accumulator
            }
            #[inline]
            fn mul_accumulate(self, rhs: Self) -> Self {
                self * rhs
            }
            #[inline]
            fn accumulator_mul(accumulator: Self, rhs: Self) -> Self {
                accumulator * rhs
            }
            #[inline]
            fn accumulator_add(a: Self, b: Self) -> Self {
                a + b
            }
        }
    };
}

impl_float!(f32);
impl_float!(f64);

/// `round(a·b / 2^shift)` (ties up), saturated to `i64`: one step of a 32-bit fixed-point
/// integrator, a 64-bit accumulator coefficient times a 32-bit error.
#[cfg(feature = "fixed")]
#[inline]
fn mul_round_shift_i64(a: i64, b: i32, shift: u32) -> i64 {
    // |a·b| < 2⁹⁵ and the rounding half is below 2³²: no overflow in i128.
    let product = i128::from(a) * i128::from(b) + (1i128 << (shift - 1));
    let shifted = product >> shift;
    shifted.max(i128::from(i64::MIN)).min(i128::from(i64::MAX)) as i64
}

/// `round(a·b / 2^32)` (ties up), saturated to `i128`: the same for a 128-bit
/// accumulator coefficient (`I64F64`) times a 64-bit error (`I32F32`), whose full product
/// needs 192 bits. Split `a = hi·2⁶⁴ + lo` with `lo` unsigned; each partial product fits.
#[cfg(feature = "fixed")]
#[inline]
fn mul_round_shift_i128(a: i128, b: i64) -> i128 {
    let hi = i128::from((a >> 64) as i64) * i128::from(b);
    let lo = i128::from(a as u64) * i128::from(b); // |lo| < 2¹²⁷
    let lo = (lo + (1i128 << 31)) >> 32;
    let saturated = if hi < 0 { i128::MIN } else { i128::MAX };
    hi.checked_mul(1i128 << 32)
        .and_then(|high| high.checked_add(lo))
        .unwrap_or(saturated)
}

#[cfg(feature = "fixed")]
macro_rules! impl_fixed {
    ($t:ty, $acc:ty, $bits:ty, $acc_bits:ty, $frac:expr, $mul:expr) => {
        impl sealed::Sealed for $t {}
        #[cfg_attr(docsrs, doc(cfg(feature = "fixed")))]
        impl Scalar for $t {
            const ZERO: Self = <$t>::ZERO;
            const ONE: Self = <$t>::ONE;
            #[inline]
            fn from_f32(value: f32) -> Self {
                // Not `saturating_from_num`: it panics on NaN, and even behind an
                // `is_nan` test the optimizer cannot prove that panic unreachable (the
                // panic-never link check fails). `checked_from_num` has no panic at all.
                match <$t>::checked_from_num(value) {
                    Some(fixed) => fixed,
                    None if value > 0.0 => <$t>::MAX,
                    None if value < 0.0 => <$t>::MIN,
                    None => <$t>::ZERO, // NaN has no fixed-point meaning
                }
            }
            #[inline]
            fn checked_from_f32(value: f32) -> Option<Self> {
                if value.is_finite() {
                    Some(Self::from_f32(value))
                } else {
                    None
                }
            }
            #[inline]
            fn to_f32(self) -> f32 {
                self.to_num::<f32>()
            }
            #[inline]
            fn add_sat(self, rhs: Self) -> Self {
                self.saturating_add(rhs)
            }
            #[inline]
            fn sub_sat(self, rhs: Self) -> Self {
                self.saturating_sub(rhs)
            }
            #[inline]
            fn mul_sat(self, rhs: Self) -> Self {
                self.saturating_mul(rhs)
            }
            #[inline]
            fn neg_sat(self) -> Self {
                self.saturating_neg()
            }
            #[inline]
            fn checked_div(self, rhs: Self) -> Option<Self> {
                <$t>::checked_div(self, rhs)
            }
            #[inline]
            fn checked_div_nearest(self, rhs: Self) -> Option<Self> {
                // In the wide integer type: |self| · 2^frac needs at most 2·bits − 1 bits.
                let n = <$acc_bits>::from(self.to_bits()) << $frac;
                let d = <$acc_bits>::from(rhs.to_bits());
                let (n_abs, d_abs) = (n.unsigned_abs(), d.unsigned_abs());
                // round(|n| / |d|) = (2|n| + |d|) / (2|d|), truncated; no overflow (the
                // wide type has a bit to spare), and `checked_div` refuses d = 0.
                let q = n_abs
                    .checked_mul(2)?
                    .checked_add(d_abs)?
                    .checked_div(d_abs.checked_mul(2)?)?;
                let q = <$acc_bits>::try_from(q).ok()?;
                let q = if (n < 0) != (d < 0) { -q } else { q };
                <$bits>::try_from(q).ok().map(<$t>::from_bits)
            }
            #[inline]
            fn is_finite(self) -> bool {
                true
            }
            type Accumulator = $acc;
            #[inline]
            fn to_accumulator(self) -> $acc {
                // Twice the bits and twice the fractional bits: the shift cannot overflow.
                <$acc>::from_bits(<$acc_bits>::from(self.to_bits()) << $frac)
            }
            #[inline]
            fn from_accumulator(accumulator: $acc) -> Self {
                let rounded = (accumulator.to_bits() >> ($frac - 1)).saturating_add(1) >> 1;
                let clamped = rounded
                    .max(<$acc_bits>::from(<$bits>::MIN))
                    .min(<$acc_bits>::from(<$bits>::MAX));
                <$t>::from_bits(clamped as $bits)
            }
            #[inline]
            fn mul_accumulate(self, rhs: Self) -> $acc {
                // |product| ≤ 2^(2·bits − 2): fits the wide type exactly.
                <$acc>::from_bits(
                    <$acc_bits>::from(self.to_bits()) * <$acc_bits>::from(rhs.to_bits()),
                )
            }
            #[inline]
            fn accumulator_mul(accumulator: $acc, rhs: Self) -> $acc {
                <$acc>::from_bits($mul(accumulator.to_bits(), rhs.to_bits()))
            }
            #[inline]
            fn accumulator_add(a: $acc, b: $acc) -> $acc {
                a.saturating_add(b)
            }
        }
    };
}

#[cfg(feature = "fixed")]
mod fixed_impls {
    use super::{mul_round_shift_i128, mul_round_shift_i64, sealed, Scalar};
    use fixed::types::{I16F16, I16F48, I20F12, I32F32, I40F24, I64F64, I8F24};

    impl_fixed!(I16F16, I32F32, i32, i64, 16, |a, b| mul_round_shift_i64(
        a, b, 16
    ));
    impl_fixed!(I32F32, I64F64, i64, i128, 32, mul_round_shift_i128);
    impl_fixed!(I8F24, I16F48, i32, i64, 24, |a, b| mul_round_shift_i64(
        a, b, 24
    ));
    impl_fixed!(I20F12, I40F24, i32, i64, 12, |a, b| mul_round_shift_i64(
        a, b, 12
    ));
}
