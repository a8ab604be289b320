//! The signal-level checks of the verdict, on the samples of one step's window.

/// A sustained oscillation found in a window of measurements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillation {
    /// Half the peak-to-peak of the measurement over the window (channel unit).
    pub amplitude: f32,
    /// Swings through the window's mean (from above the band to below it, or back).
    pub swings: usize,
}

/// Finds a sustained oscillation (limit cycle) in `measured`, the last second of a step.
///
/// How: the deviation `d = y − mean(y)` over the window must swing through a band of
/// ±`band / 2` around the mean at least [`MIN_SWINGS`] times (a full period, at least;
/// measurement quantization and noise stay inside the band), its half peak-to-peak must
/// exceed `band`, and it must not be dying out: the largest |d| of the window's second half
/// is at least half that of its first half. A response still settling decays; one that
/// limit-cycles does not.
pub fn oscillation(measured: &[f32], band: f32) -> Option<Oscillation> {
    if measured.len() < 4 || band.is_nan() || band <= 0.0 {
        return None;
    }
    let mean = measured.iter().sum::<f32>() / measured.len() as f32;
    let hysteresis = band / 2.0;
    let mut side = 0_i8;
    let mut swings = 0;
    for &y in measured {
        let d = y - mean;
        let now = if d > hysteresis {
            1
        } else if d < -hysteresis {
            -1
        } else {
            continue;
        };
        if side != 0 && now != side {
            swings += 1;
        }
        side = now;
    }
    let (lo, hi) = measured
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &y| {
            (lo.min(y), hi.max(y))
        });
    let amplitude = (hi - lo) / 2.0;
    let half = measured.len() / 2;
    let peak = |part: &[f32]| part.iter().fold(0.0_f32, |m, &y| m.max((y - mean).abs()));
    let (first, second) = measured.split_at(half);
    let sustained = peak(second) >= 0.5 * peak(first);
    (swings >= MIN_SWINGS && amplitude > band && sustained)
        .then_some(Oscillation { amplitude, swings })
}

/// Swings through the mean that make an oscillation: one full period in the window.
pub const MIN_SWINGS: usize = 2;

/// `true` if every command of the window sits at one of its limits `[min, max]` (within
/// 0.1 % of the range): the plant gets all the controller can give.
pub fn held_at_limit(commands: &[f32], min: f32, max: f32) -> bool {
    let tolerance = 1e-3 * (max - min).abs();
    !commands.is_empty()
        && (commands.iter().all(|&u| u >= max - tolerance)
            || commands.iter().all(|&u| u <= min + tolerance))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(f: impl Fn(f32) -> f32) -> Vec<f32> {
        (0..50).map(|k| f(k as f32 * 0.02)).collect()
    }

    #[test]
    fn a_limit_cycle_is_found_with_its_amplitude() {
        // 0.3 m/s setpoint, the robot cycling ±0.2 around 0.2 at 6 Hz.
        let y = window(|t| 0.2 + 0.2 * (std::f32::consts::TAU * 6.0 * t).sin());
        let found = oscillation(&y, 0.01).expect("a limit cycle");
        assert!((found.amplitude - 0.2).abs() < 0.01, "{found:?}");
        assert!(found.swings >= 10, "{found:?}");
    }

    #[test]
    fn a_decaying_ring_and_quantization_noise_are_not_limit_cycles() {
        let ring =
            window(|t| 0.3 + 0.1 * (-6.0 * t).exp() * (std::f32::consts::TAU * 3.0 * t).sin());
        assert_eq!(oscillation(&ring, 0.01), None);
        // One encoder count (0.0025 m/s) of flicker around the setpoint.
        let noise = window(|t| {
            0.3 + if (t * 50.0) as i32 % 2 == 0 {
                0.0025
            } else {
                0.0
            }
        });
        assert_eq!(oscillation(&noise, 0.01), None);
        assert_eq!(oscillation(&window(|_| 0.3), 0.01), None);
    }

    #[test]
    fn a_slow_drift_is_not_an_oscillation() {
        let drift = window(|t| 0.1 + 0.2 * t);
        assert_eq!(oscillation(&drift, 0.01), None);
    }

    #[test]
    fn held_means_every_sample_at_the_same_limit() {
        assert!(held_at_limit(&[1.0, 0.9995, 1.0], -1.0, 1.0));
        assert!(held_at_limit(&[-1.0, -1.0], -1.0, 1.0));
        assert!(!held_at_limit(&[1.0, -1.0], -1.0, 1.0));
        assert!(!held_at_limit(&[1.0, 0.9], -1.0, 1.0));
        assert!(!held_at_limit(&[], -1.0, 1.0));
    }
}
