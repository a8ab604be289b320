//! The text of `format!("{v:?}")` for an `f32`, written faster: the output files hold
//! every number in that form (shortest round trip), and at a population of 2000 over 10
//! generations `generations.csv` alone is 240 000 of them, formatted by `core` in about a
//! fifth of the run.
//!
//! Both `core` and [ryu] print the shortest digits that read back as the same `f32`, the
//! closest to it of those. They differ in two things:
//! - where they switch to an exponent: `core` below 10⁻⁴ and from 10¹⁶ on (by value), ryu
//!   below 10⁻⁶ and from 10¹³ on (by the decimal exponent of those digits). From 10⁻⁴ to
//!   2²⁴ (16 777 216: the rest are integers, few in these files) both lay the digits out
//!   the same way (`0.0001`, `12.5`, `1.0`, `16777215.0`, a `-` in front; zero too, `-0.0`
//!   included);
//! - a tie, where the value lies exactly halfway between the two closest shortest digit
//!   strings: `core` takes the one farther from zero, ryu the even one (23.1328125, an
//!   `f32`: `core` writes 23.132813, ryu 23.132812). The value must then end one decimal
//!   digit after them, so its exact decimal expansion has at most 10 significant digits
//!   (shortest digits of an `f32` are at most 9): such values (few: 23.1328125 is 9
//!   digits, 17 × 2⁻⁷ + 23) go to `core`.
//!
//! So ryu's text is taken in that range except for such values, `core`'s everywhere else.
//! A test compares the two on a sample of every bit pattern, and an ignored one on every
//! value of the range (`cargo test --release -p tuner-host --lib -- --ignored float_text`).
//!
//! [ryu]: https://docs.rs/ryu

use std::fmt::{self, Write};

/// Where ryu's text is taken if no tie can be: `1e-4 <= |v| < 2²⁴`, or zero. Both lay out
/// such values alike; from 2²⁴ on every `f32` is an integer, left to `core`.
fn same_layout(v: f32) -> bool {
    let a = v.abs();
    (1e-4..16_777_216.0).contains(&a) || a == 0.0
}

/// Whether the shortest digits of `v` (normal, below 2²⁴) may end at a tie: its exact
/// decimal expansion has at most 10 significant digits.
fn may_tie(v: f32) -> bool {
    debug_assert!(v.is_normal() && v.abs() < 16_777_216.0);
    let bits = v.to_bits() & 0x7fff_ffff;
    // v = m · 2^e, m odd.
    let m = (bits & 0x007f_ffff) | 0x0080_0000;
    let zeros = m.trailing_zeros();
    let m = u64::from(m >> zeros);
    let e = i64::from(bits >> 23) - 150 + i64::from(zeros);
    if e >= 0 {
        // An integer below 2²⁴: every one is an `f32` and its shortest digits are itself
        // (any shorter string is at least 1 away, more than half a step): no tie.
        return false;
    }
    // m · 2^e = m · 5^-e · 10^e: the significant digits are those of m · 5^-e (odd, so
    // no trailing zero), at least 5^15 > 10^10 from -e = 15 on.
    let n = u32::try_from(e.unsigned_abs()).unwrap_or(u32::MAX);
    n < 15 && m * 5u64.pow(n) < 10_000_000_000
}

/// Writes `v` to `out` as `write!(out, "{v:?}")` does, the same bytes.
///
/// # Errors
/// Those of `out`.
pub fn write_debug_f32<W: Write>(out: &mut W, buffer: &mut ryu::Buffer, v: f32) -> fmt::Result {
    if same_layout(v) && (v == 0.0 || !may_tie(v)) {
        out.write_str(buffer.format_finite(v))
    } else {
        write!(out, "{v:?}")
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn check(v: f32, buffer: &mut ryu::Buffer, text: &mut String) {
        text.clear();
        write_debug_f32(text, buffer, v).unwrap();
        assert_eq!(*text, format!("{v:?}"), "bits {:#010x}", v.to_bits());
    }

    /// The edges of the range and of both layouts, each with its neighbours.
    #[test]
    fn edges_are_the_text_of_core() {
        let mut buffer = ryu::Buffer::new();
        let mut text = String::new();
        let edges = [
            0.0,
            1e-7,
            1e-6,
            1e-5,
            1e-4,
            1e-3,
            0.1,
            1.0,
            12.5,
            1e7,
            1e9,
            1e12,
            1e13,
            1e16,
            f32::MIN_POSITIVE,
            f32::MAX,
            f32::EPSILON,
            f32::INFINITY,
            f32::NAN,
        ];
        for edge in edges {
            for sign in [1.0f32, -1.0] {
                let v = sign * edge;
                for bits in v.to_bits().saturating_sub(64)..=v.to_bits().saturating_add(64) {
                    check(f32::from_bits(bits), &mut buffer, &mut text);
                }
            }
        }
        // Ties: values halfway between two shortest digit strings (23 + 17/128 =
        // 23.1328125, the one seen in a run), and short expansions (2^-13).
        for v in [
            23.0 + 17.0 / 128.0,
            0.5,
            0.25,
            0.125,
            1.5,
            2.5,
            1234.5,
            1.0 / 8192.0f32,
        ] {
            check(v, &mut buffer, &mut text);
            check(-v, &mut buffer, &mut text);
        }
        // Every value with a short exact expansion (2^-14 ..= 2^-1 steps of small odd
        // numerators): where ties are.
        for exponent in 1..=14 {
            for numerator in (1..20_000u32).step_by(2) {
                let v = numerator as f32 / (1u32 << exponent) as f32;
                check(v, &mut buffer, &mut text);
            }
        }
        // Values whose shortest digits round up to the next power of ten.
        for p in -5..=13 {
            let v = 10f32.powi(p);
            let below = f32::from_bits(v.to_bits() - 1);
            check(below, &mut buffer, &mut text);
            check(-below, &mut buffer, &mut text);
        }
    }

    /// Every 1021st bit pattern (4.2 million values, both signs, every binade).
    #[test]
    fn a_sample_of_all_bit_patterns_is_the_text_of_core() {
        let mut buffer = ryu::Buffer::new();
        let mut text = String::new();
        for bits in (0..=u32::MAX).step_by(1021) {
            check(f32::from_bits(bits), &mut buffer, &mut text);
        }
    }

    /// Every `f32` where ryu's text may be taken (0.63 billion, minutes in a release build).
    #[test]
    #[ignore = "minutes: run with --release -- --ignored"]
    fn every_value_in_the_range_is_the_text_of_core() {
        let mut buffer = ryu::Buffer::new();
        let mut text = String::new();
        let lo = 1e-4f32.to_bits();
        let hi = 16_777_216f32.to_bits();
        for bits in lo..hi {
            for v in [f32::from_bits(bits), -f32::from_bits(bits)] {
                check(v, &mut buffer, &mut text);
            }
        }
    }
}
