//! `Scalar::accumulator_mul` on fixed point: the product rounded to the nearest step of
//! the wide accumulator (ties up), saturating — the rule that makes the fixed-point
//! integral the exact sum of its steps. Checked against the exact integer product.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use pid_nostd::fixed::types::{I16F16, I16F48, I32F32, I64F64, I8F24};
use pid_nostd::Scalar;
use proptest::prelude::*;

/// `got · 2^shift − exact` is within `[−2^(shift−1), 2^(shift−1))`: nearest, ties up.
fn rounds_to_nearest(exact: i128, got: i128, shift: u32) -> bool {
    let d = got * (1i128 << shift) - exact;
    let half = 1i128 << (shift - 1);
    (-half..half).contains(&d)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn i16f16_steps_round_to_nearest_ties_up(a in any::<i64>(), b in any::<i32>()) {
        let got = I16F16::accumulator_mul(I32F32::from_bits(a), I16F16::from_bits(b)).to_bits();
        let exact = i128::from(a) * i128::from(b);
        let rounded = (exact + (1 << 15)) >> 16;
        if rounded > i128::from(i64::MAX) {
            prop_assert_eq!(got, i64::MAX);
        } else if rounded < i128::from(i64::MIN) {
            prop_assert_eq!(got, i64::MIN);
        } else {
            prop_assert!(rounds_to_nearest(exact, i128::from(got), 16), "{a} · {b} -> {got}");
        }
    }

    #[test]
    fn i8f24_steps_round_to_nearest_ties_up(a in any::<i64>(), b in any::<i32>()) {
        let got = I8F24::accumulator_mul(I16F48::from_bits(a), I8F24::from_bits(b)).to_bits();
        let exact = i128::from(a) * i128::from(b);
        let rounded = (exact + (1 << 23)) >> 24;
        if (i128::from(i64::MIN)..=i128::from(i64::MAX)).contains(&rounded) {
            prop_assert!(rounds_to_nearest(exact, i128::from(got), 24), "{a} · {b} -> {got}");
        }
    }

    /// Accumulators within ±2^63 LSB (|value| < 2^−1 for I64F64), so the exact product
    /// fits an i128; both signs of the high half of the accumulator are exercised.
    #[test]
    fn i32f32_steps_round_to_nearest_ties_up(a in any::<i64>(), b in any::<i64>()) {
        let got = I32F32::accumulator_mul(I64F64::from_bits(i128::from(a)), I32F32::from_bits(b));
        let exact = i128::from(a) * i128::from(b);
        prop_assert!(rounds_to_nearest(exact, got.to_bits(), 32), "{a} · {b} -> {got:?}");
    }
}

#[test]
fn ties_round_up_and_big_products_saturate() {
    // Half an accumulator LSB: 2^−64 · 0.5 rounds up to 2^−64, and −2^−64 · 0.5 up to 0.
    let half = I32F32::from_num(0.5);
    let lsb = I64F64::from_bits(1);
    assert_eq!(I32F32::accumulator_mul(lsb, half), lsb);
    assert_eq!(I32F32::accumulator_mul(-lsb, half), I64F64::ZERO);
    assert_eq!(
        I32F32::accumulator_mul(lsb, I32F32::from_num(0.25)),
        I64F64::ZERO
    );
    let half16 = I16F16::from_num(0.5);
    assert_eq!(
        I16F16::accumulator_mul(I32F32::from_bits(1), half16),
        I32F32::from_bits(1)
    );
    assert_eq!(
        I16F16::accumulator_mul(I32F32::from_bits(-1), half16),
        I32F32::ZERO
    );
    // Products beyond the accumulator saturate, on the side of their sign.
    for (a, b, want) in [
        (I64F64::MAX, I32F32::MAX, I64F64::MAX),
        (I64F64::MIN, I32F32::MAX, I64F64::MIN),
        (I64F64::MAX, I32F32::MIN, I64F64::MIN),
        (I64F64::MIN, I32F32::MIN, I64F64::MAX),
    ] {
        assert_eq!(I32F32::accumulator_mul(a, b), want, "{a:?} · {b:?}");
    }
    // A large accumulator (high half far from 0 or −1) still multiplies exactly.
    let big = I64F64::from_num(1_000_000);
    assert_eq!(
        I32F32::accumulator_mul(big, I32F32::from_num(3)),
        I64F64::from_num(3_000_000)
    );
    assert_eq!(
        I32F32::accumulator_mul(-big, I32F32::from_num(0.5)),
        I64F64::from_num(-500_000)
    );
    assert_eq!(
        I16F16::accumulator_mul(I32F32::MAX, I16F16::MAX),
        I32F32::MAX
    );
    assert_eq!(
        I16F16::accumulator_mul(I32F32::MIN, I16F16::MAX),
        I32F32::MIN
    );
}
