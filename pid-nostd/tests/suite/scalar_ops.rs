//! The `Scalar` operations the update is written in: clamping with inverted bounds, and
//! the fixed-point types' saturation, conversion from `f32` and division by zero.
//! (Unit tests of `src/scalar.rs` before; here so that the library needs no test harness
//! of its own, which the mutation check would build once per mutant.)

use pid_nostd::Scalar;

#[test]
fn clamp_never_panics_on_inverted_bounds() {
    assert_eq!(5.0f32.clamp_to(3.0, 1.0), 1.0);
    assert!(f32::NAN.clamp_to(-1.0, 1.0).is_nan());
}

#[cfg(feature = "fixed")]
#[test]
fn fixed_saturates() {
    use pid_nostd::fixed::types::I16F16;
    assert_eq!(I16F16::MAX.add_sat(I16F16::ONE), I16F16::MAX);
    assert_eq!(I16F16::MIN.neg_sat(), I16F16::MAX);
    assert_eq!(I16F16::MAX.mul_sat(I16F16::MAX), I16F16::MAX);
    assert_eq!(<I16F16 as Scalar>::from_f32(f32::NAN), I16F16::ZERO);
    assert_eq!(<I16F16 as Scalar>::from_f32(1e9), I16F16::MAX);
    assert_eq!(<I16F16 as Scalar>::from_f32(f32::NEG_INFINITY), I16F16::MIN);
    assert_eq!(<I16F16 as Scalar>::from_f32(-0.75), I16F16::from_num(-0.75));
    // Same rounding as `saturating_from_num` (to nearest) for every in-range value.
    for bits in (0..u32::MAX).step_by(65_521) {
        let x = f32::from_bits(bits);
        if !x.is_nan() {
            assert_eq!(
                <I16F16 as Scalar>::from_f32(x),
                I16F16::saturating_from_num(x)
            );
        }
    }
    assert_eq!(I16F16::ONE.checked_div(I16F16::ZERO), None);
}
