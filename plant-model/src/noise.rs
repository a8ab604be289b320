//! Seeded randomness without `std`: a SplitMix64 generator, a Box–Muller normal built on
//! `libm` (so host and firmware draw the same bits), and the sensor-noise setting the
//! plants share.

use pid_nostd::Twist;

/// SplitMix64 (Steele, Lea & Flood 2014; the seeding generator of xoshiro): 64 bits of
/// state, every seed is fine, the same seed gives the same stream on every platform.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`.
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, on the 2⁻²⁴ grid (every value exact in `f32`).
    pub fn next_f32(&mut self) -> f32 {
        // 24 bits: exactly representable, so the conversion does not round.
        (self.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0)
    }

    /// Uniform in `[lo, hi)` (or `lo` when `hi <= lo`).
    pub fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        let u = self.next_f32();
        if hi > lo {
            lo + (hi - lo) * u
        } else {
            lo
        }
    }

    /// Uniform integer in `0..=max`.
    pub fn below_or_equal(&mut self, max: u32) -> u32 {
        // Multiply-shift (Lemire) on 32 bits: bias below 2⁻³² for the small ranges used here.
        let span = u64::from(max) + 1;
        ((self.next_u64() >> 32).wrapping_mul(span) >> 32) as u32
    }
}

/// Standard normal draws N(0, 1) by Box–Muller, with `libm` so the bits are portable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian {
    rng: SplitMix64,
    spare: Option<f32>,
}

impl Gaussian {
    /// A normal source started from `seed`.
    pub const fn new(seed: u64) -> Self {
        Self {
            rng: SplitMix64::new(seed),
            spare: None,
        }
    }

    /// One N(0, 1) draw (standard deviation 1).
    pub fn sample(&mut self) -> f32 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1] keeps ln finite.
        let u1 = 1.0 - self.rng.next_f32();
        let u2 = self.rng.next_f32();
        let radius = libm::sqrtf(-2.0 * libm::logf(u1));
        let angle = core::f32::consts::TAU * u2;
        self.spare = Some(radius * libm::sinf(angle));
        radius * libm::cosf(angle)
    }
}

/// Additive white Gaussian noise on a plant's measurement. Off by default (both standard
/// deviations 0). A plant restarts the noise stream from `seed` on every `reset`, so an
/// episode is reproducible bit for bit; vary `seed` for a different realisation.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct SensorNoise {
    /// Standard deviation on the linear channel, m/s (>= 0).
    pub linear_std: f32,
    /// Standard deviation on the angular channel, rad/s (>= 0).
    pub angular_std: f32,
    /// Seed of the noise stream.
    pub seed: u64,
}

impl SensorNoise {
    /// Noise of the given standard deviations, from `seed`.
    pub const fn new(linear_std: f32, angular_std: f32, seed: u64) -> Self {
        Self {
            linear_std,
            angular_std,
            seed,
        }
    }

    /// Checks both standard deviations are finite and >= 0.
    ///
    /// # Errors
    /// [`PlantError`](crate::PlantError) naming `noise.linear_std` or `noise.angular_std`.
    pub fn validate(&self) -> Result<(), crate::PlantError> {
        crate::error::non_negative(self.linear_std, "noise.linear_std")?;
        crate::error::non_negative(self.angular_std, "noise.angular_std")?;
        Ok(())
    }
}

/// The running noise of one plant: the setting plus its generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct NoiseSource {
    setting: SensorNoise,
    gaussian: Gaussian,
}

impl NoiseSource {
    pub(crate) const fn new(setting: SensorNoise) -> Self {
        Self {
            setting,
            gaussian: Gaussian::new(setting.seed),
        }
    }

    /// No noise on either channel: [`apply`](Self::apply) returns its input.
    pub(crate) fn is_silent(&self) -> bool {
        // Validated finite and >= 0: not > 0 is == 0 (±0).
        self.setting.linear_std == 0.0 && self.setting.angular_std == 0.0
    }

    /// The setting the source draws from.
    pub(crate) const fn setting(&self) -> SensorNoise {
        self.setting
    }

    /// Back to the start of the stream.
    pub(crate) fn reset(&mut self) {
        self.gaussian = Gaussian::new(self.setting.seed);
    }

    /// `measurement` plus noise; untouched (and no draw) on a channel whose std is 0.
    #[inline]
    pub(crate) fn apply(&mut self, measurement: Twist<f32>) -> Twist<f32> {
        let mut out = measurement;
        if self.setting.linear_std > 0.0 {
            out.linear += self.setting.linear_std * self.gaussian.sample();
        }
        if self.setting.angular_std > 0.0 {
            out.angular += self.setting.angular_std * self.gaussian.sample();
        }
        out
    }
}
