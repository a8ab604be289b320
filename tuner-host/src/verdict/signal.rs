//! The signal-level checks of the verdict, on the samples of one step's window, and the
//! window itself: [`LastSecond`] is the one test of a sustained oscillation (and of the RMS
//! error) that both the verdict (a step's last second) and the live abort of `ros2`
//! (every sample's last second) apply.

/// Samples in one second at 50 Hz: the window both the verdict and the live abort judge.
pub const LAST_SECOND_SAMPLES: usize = 50;

/// The last second of one signal (at most [`LAST_SECOND_SAMPLES`] values), sliding one
/// sample at a time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LastSecond {
    values: Vec<f32>,
}

impl LastSecond {
    /// An empty window.
    pub fn new() -> Self {
        Self {
            values: Vec::with_capacity(LAST_SECOND_SAMPLES),
        }
    }

    /// The last second of `values`.
    pub fn of(values: impl IntoIterator<Item = f32>) -> Self {
        let mut window = Self::new();
        for v in values {
            window.push(v);
        }
        window
    }

    /// Takes the next sample; the oldest leaves once the window holds one second.
    pub fn push(&mut self, value: f32) {
        if self.values.len() == LAST_SECOND_SAMPLES {
            self.values.remove(0);
        }
        self.values.push(value);
    }

    /// The window holds a whole second.
    pub fn is_full(&self) -> bool {
        self.values.len() == LAST_SECOND_SAMPLES
    }

    /// Its samples, oldest first.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// A sustained oscillation in the window (see [`oscillation`]).
    pub fn oscillation(&self, band: f32) -> Option<Oscillation> {
        oscillation(&self.values, band)
    }

    /// The root mean square of the window's values (NaN if one is NaN, 0 if empty).
    pub fn rms(&self) -> f32 {
        if self.values.is_empty() {
            return 0.0;
        }
        let sum: f32 = self.values.iter().map(|v| v * v).sum();
        (sum / self.values.len() as f32).sqrt()
    }
}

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
/// ±`band / 2` around the mean at least [`MIN_SWINGS`] times (a period and a half;
/// measurement quantization and noise stay inside the band), its half peak-to-peak must
/// exceed `band`, and it must not be dying out: over the complete half-periods between
/// swings, the peak |d| shrinks by a factor of at most [`MIN_PEAK_RATIO`] per
/// half-period (geometric mean from the first to the last), and it must be periodic
/// ([`MIN_PERIODICITY`]: the deviation correlates with itself a few samples later). A
/// lightly damped response still ringing (ζ = 0.1: 0.73 per half-period) decays; sensor
/// noise crosses the band at random; a limit cycle does neither.
/// With a one-second window, oscillations slower than about 1.5 Hz are not judged.
pub fn oscillation(measured: &[f32], band: f32) -> Option<Oscillation> {
    if measured.len() < 4 || band.is_nan() || band <= 0.0 {
        return None;
    }
    let mean = measured.iter().sum::<f32>() / measured.len() as f32;
    let hysteresis = band / 2.0;
    let mut side = 0_i8;
    let mut swings = 0;
    // The peak |d| of each complete half-period (between two swings), and of the one
    // under way.
    let mut peaks = Vec::new();
    let mut peak = 0.0_f32;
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
            if swings > 0 {
                peaks.push(peak);
            }
            swings += 1;
            peak = 0.0;
        }
        peak = peak.max(d.abs());
        side = now;
    }
    let (lo, hi) = measured
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &y| {
            (lo.min(y), hi.max(y))
        });
    let amplitude = (hi - lo) / 2.0;
    let sustained = match (peaks.first(), peaks.last()) {
        (Some(&first), Some(&last)) if peaks.len() >= 2 && first > 0.0 => {
            let per_half_period = (last / first).powf(1.0 / (peaks.len() - 1) as f32);
            per_half_period >= MIN_PEAK_RATIO
        }
        _ => false,
    };
    let regular = periodicity(measured, mean) >= MIN_PERIODICITY;
    (swings >= MIN_SWINGS && amplitude > band && sustained && regular)
        .then_some(Oscillation { amplitude, swings })
}

/// The largest |autocorrelation| of `d = y − mean` at lags of 1 to 8 samples: near 1 for
/// a periodic signal at any frequency the 50 Hz samples can show (the lag closest to a
/// half or a whole period: at 12.5 Hz lag 2, at 25 Hz lag 1), and for the quasi-periodic
/// cycles of a saturating fixed-point loop (0.69 on the `I16F16` Husky at lag 7); near 0
/// for white noise (over 50 samples its largest stayed under 0.5 in 2000 trials).
pub fn periodicity(measured: &[f32], mean: f32) -> f32 {
    let d: Vec<f32> = measured.iter().map(|y| y - mean).collect();
    let energy: f32 = d.iter().map(|x| x * x).sum();
    if energy <= 0.0 {
        return 0.0;
    }
    (1..=8)
        .map(|lag| {
            let sum: f32 = d.iter().zip(d.iter().skip(lag)).map(|(a, b)| a * b).sum();
            (sum / energy).abs()
        })
        .fold(0.0, f32::max)
}

/// The least [`periodicity`] of a sustained oscillation: sensor noise as large as the
/// band crosses it often and keeps its size, but is not periodic (sinusoids from 1.5 to
/// 25 Hz under that noise score 0.75 and more, white noise under 0.5).
pub const MIN_PERIODICITY: f32 = 0.55;

/// Swings through the mean that make an oscillation: a period and a half in the window,
/// so that at least two complete half-periods compare their peaks.
pub const MIN_SWINGS: usize = 3;

/// The least ratio of successive half-period peaks (geometric mean over the window) of a
/// sustained oscillation: a linear response decaying with damping ratio ζ has
/// `exp(−πζ/√(1−ζ²))`, so 0.9 tells a limit cycle from any ring with ζ above about 0.034.
pub const MIN_PEAK_RATIO: f32 = 0.9;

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

    /// Review of issue 10: with two swings and a 0.5 amplitude ratio a lightly damped ring
    /// (ζ = 0.1) passed for a limit cycle.
    #[test]
    fn a_lightly_damped_ring_is_not_a_limit_cycle() {
        for (zeta, hz) in [(0.1_f32, 1.0_f32), (0.1, 3.0), (0.1, 6.0), (0.05, 6.0)] {
            let wn = std::f32::consts::TAU * hz / (1.0 - zeta * zeta).sqrt();
            let ring = window(|t| {
                0.3 + 0.1 * (-zeta * wn * t).exp() * (std::f32::consts::TAU * hz * t).sin()
            });
            assert_eq!(oscillation(&ring, 0.01), None, "zeta {zeta} at {hz} Hz");
        }
        // The same 3 Hz ring undamped is one.
        let cycle = window(|t| 0.3 + 0.1 * (std::f32::consts::TAU * 3.0 * t).sin());
        assert!(oscillation(&cycle, 0.01).is_some());
    }

    /// Sensor noise several times the band (the unseen Husky variants' 0.01 rad/s) crosses
    /// it often and keeps its size, but at random: not a limit cycle.
    #[test]
    fn sensor_noise_is_not_a_limit_cycle() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 40) as f32 / (1u64 << 24) as f32 - 0.5
        };
        for seed in 0..20 {
            for _ in 0..seed {
                uniform();
            }
            // Sum of three uniforms: near Gaussian, std 0.01.
            let noise: Vec<f32> = (0..50)
                .map(|_| 0.3 + 0.02 * (uniform() + uniform() + uniform()))
                .collect();
            assert_eq!(oscillation(&noise, 0.01), None, "seed {seed}");
        }
        // A 9 Hz limit cycle with that noise on top is still one.
        let cycle: Vec<f32> = (0..50)
            .map(|k| {
                let t = k as f32 * 0.02;
                0.3 + 0.1 * (std::f32::consts::TAU * 9.0 * t).sin()
                    + 0.02 * (uniform() + uniform() + uniform())
            })
            .collect();
        assert!(oscillation(&cycle, 0.01).is_some());
    }

    #[test]
    fn a_slow_drift_is_not_an_oscillation() {
        let drift = window(|t| 0.1 + 0.2 * t);
        assert_eq!(oscillation(&drift, 0.01), None);
    }

    #[test]
    fn the_window_keeps_the_last_second_and_its_rms() {
        let window = LastSecond::of((0..120).map(|k| k as f32));
        assert!(window.is_full());
        assert_eq!(window.values().first(), Some(&70.0));
        assert_eq!(window.values().last(), Some(&119.0));
        // ±0.9 square wave: RMS 0.9.
        let square = LastSecond::of((0..50).map(|k| if k % 10 < 5 { 0.9 } else { -0.9 }));
        assert!((square.rms() - 0.9).abs() < 1e-6);
        assert!(LastSecond::of([0.1, f32::NAN]).rms().is_nan());
        assert!(!LastSecond::of([0.1; 49]).is_full());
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
