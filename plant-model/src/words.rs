//! A plant's parameters as a flat list of 32-bit words, the form an emitted gains file
//! carries them in (`PLANT_PARAMS: &[u32]`): exact (an `f32` is its bits), readable
//! without a parser or an allocator, so firmware rebuilds the very plant the gains were
//! tuned on. [`AnyPlant::word_names`] says what each word is.

use crate::command::{ChannelLimits, CommandForm};
use crate::controller_setup::{AntiWindupKind, ControllerSetup, DerivativeSource};
use crate::noise::SensorNoise;
use crate::{
    AnyPlant, Fopdt, FopdtParams, Husky, HuskyParams, MorseLike, MorseLikeParams, PlantError,
    Sopdt, SopdtParams,
};

/// The most words a preset's parameters take (the Husky's, with a controller setup).
pub const MAX_WORDS: usize = 32;

/// A plant's parameters as words, see [`AnyPlant::to_words`].
pub type Words = heapless::Vec<u32, MAX_WORDS>;

const FOPDT_NAMES: [&str; 6] = [
    "linear.gain",
    "linear.time_constant_s",
    "linear.dead_time_s",
    "angular.gain",
    "angular.time_constant_s",
    "angular.dead_time_s",
];

const SOPDT_NAMES: [&str; 8] = [
    "linear.gain",
    "linear.time_constant_s",
    "linear.time_constant2_s",
    "linear.dead_time_s",
    "angular.gain",
    "angular.time_constant_s",
    "angular.time_constant2_s",
    "angular.dead_time_s",
];

const MORSE_NAMES: [&str; 8] = [
    "lag_time_constant_s",
    "extra_delay_samples",
    "max_linear_accel_m_s2",
    "max_angular_accel_rad_s2",
    "noise.linear_std",
    "noise.angular_std",
    "noise.seed (low 32 bits)",
    "noise.seed (high 32 bits)",
];

const HUSKY_NAMES: [&str; 20] = [
    "mass_kg",
    "yaw_inertia_kg_m2",
    "wheel_radius_m",
    "track_m",
    "wheelbase_m",
    "battery_voltage_v",
    "gear_ratio",
    "torque_constant_nm_per_a",
    "winding_resistance_ohm",
    "rolling_resistance_coeff",
    "drivetrain_friction_nm",
    "lateral_friction_coeff",
    "lateral_slip_angle_ref_rad",
    "encoder_counts_per_m",
    "extra_delay_samples",
    "substeps",
    "noise.linear_std",
    "noise.angular_std",
    "noise.seed (low 32 bits)",
    "noise.seed (high 32 bits)",
];

/// The words of a `fopdt` or `sopdt` plant's sensor noise, after the channels' words when
/// the plant has noise (any of its fields not 0): a plant without noise keeps the words
/// it had before the presets took a `[noise]` table.
pub const NOISE_WORD_NAMES: [&str; 4] = [
    "noise.linear_std",
    "noise.angular_std",
    "noise.seed (low 32 bits)",
    "noise.seed (high 32 bits)",
];

/// The words of a controller setup, after the preset's when it is not the preset's own.
/// An enum is its index in the list the name gives.
pub const CONTROLLER_WORD_NAMES: [&str; 12] = [
    "controller.command (0 effort, 1 velocity)",
    "controller.sample_time_s",
    "controller.anti_windup (0 none, 1 conditional, 2 back-calculation)",
    "controller.tracking_time_s",
    "controller.derivative_on (0 measurement, 1 error)",
    "controller.derivative_filter_s",
    "controller.linear.output_min",
    "controller.linear.output_max",
    "controller.linear.rate_limit",
    "controller.angular.output_min",
    "controller.angular.output_max",
    "controller.angular.rate_limit",
];

/// Reads words in order; a missing word reads as an error naming the field.
struct Reader<'a> {
    words: core::slice::Iter<'a, u32>,
    names: core::slice::Iter<'static, &'static str>,
}

impl Reader<'_> {
    fn word(&mut self) -> Result<u32, PlantError> {
        let name = self.names.next().copied().unwrap_or("PLANT_PARAMS");
        self.words.next().copied().ok_or(PlantError::Invalid {
            name,
            reason: "missing from PLANT_PARAMS (too few words for the preset)",
        })
    }

    fn f32(&mut self) -> Result<f32, PlantError> {
        self.word().map(f32::from_bits)
    }

    fn small<T: TryFrom<u32>>(&mut self) -> Result<T, PlantError> {
        let name = self.names.clone().next().copied().unwrap_or("PLANT_PARAMS");
        T::try_from(self.word()?).map_err(|_| PlantError::Invalid {
            name,
            reason: "out of range for its integer type",
        })
    }

    fn noise(&mut self) -> Result<SensorNoise, PlantError> {
        let linear = self.f32()?;
        let angular = self.f32()?;
        let low = u64::from(self.word()?);
        let high = u64::from(self.word()?);
        Ok(SensorNoise::new(linear, angular, low | (high << 32)))
    }

    /// The noise block of a `fopdt` or `sopdt` plant, when the words left hold one.
    fn optional_noise(&mut self, name: &str) -> Result<Option<SensorNoise>, PlantError> {
        if !has_noise_block(name, self.words.len()) {
            return Ok(None);
        }
        self.names = NOISE_WORD_NAMES.iter();
        self.noise().map(Some)
    }

    fn controller(&mut self) -> Result<ControllerSetup, PlantError> {
        let command = match self.small::<u8>()? {
            0 => CommandForm::Effort,
            1 => CommandForm::Velocity,
            _ => return Err(bad_enum("controller.command")),
        };
        let sample_time_s = self.f32()?;
        let anti_windup = match self.small::<u8>()? {
            0 => AntiWindupKind::None,
            1 => AntiWindupKind::Conditional,
            2 => AntiWindupKind::BackCalculation,
            _ => return Err(bad_enum("controller.anti_windup")),
        };
        let tracking_time_s = self.f32()?;
        let derivative_on = match self.small::<u8>()? {
            0 => DerivativeSource::Measurement,
            1 => DerivativeSource::Error,
            _ => return Err(bad_enum("controller.derivative_on")),
        };
        let derivative_filter_s = self.f32()?;
        let mut channel = || -> Result<ChannelLimits, PlantError> {
            Ok(ChannelLimits {
                output_min: self.f32()?,
                output_max: self.f32()?,
                rate_limit: self.f32()?,
            })
        };
        let (linear, angular) = (channel()?, channel()?);
        Ok(ControllerSetup {
            command,
            sample_time_s,
            anti_windup,
            tracking_time_s,
            derivative_on,
            derivative_filter_s,
            linear,
            angular,
        })
    }

    fn finish(mut self) -> Result<(), PlantError> {
        match self.words.next() {
            None => Ok(()),
            Some(_) => Err(PlantError::Invalid {
                name: "PLANT_PARAMS",
                reason: "has more words than the preset's parameters",
            }),
        }
    }
}

fn bad_enum(name: &'static str) -> PlantError {
    PlantError::Invalid {
        name,
        reason: "is not one of the values its name lists",
    }
}

fn push_controller(out: &mut Words, s: &ControllerSetup) {
    let command = match s.command {
        CommandForm::Effort => 0,
        CommandForm::Velocity => 1,
    };
    let anti_windup = match s.anti_windup {
        AntiWindupKind::None => 0,
        AntiWindupKind::Conditional => 1,
        AntiWindupKind::BackCalculation => 2,
    };
    let derivative_on = match s.derivative_on {
        DerivativeSource::Measurement => 0,
        DerivativeSource::Error => 1,
    };
    for word in [
        command,
        s.sample_time_s.to_bits(),
        anti_windup,
        s.tracking_time_s.to_bits(),
        derivative_on,
        s.derivative_filter_s.to_bits(),
    ] {
        let _ = out.push(word);
    }
    for c in [s.linear, s.angular] {
        for v in [c.output_min, c.output_max, c.rate_limit] {
            let _ = out.push(v.to_bits());
        }
    }
}

/// Whether `rest` words after a preset's own words start with a noise block: `fopdt` and
/// `sopdt` only, with or without a controller block after it.
fn has_noise_block(name: &str, rest: usize) -> bool {
    matches!(name, "fopdt" | "sopdt")
        && (rest == NOISE_WORD_NAMES.len()
            || rest == NOISE_WORD_NAMES.len() + CONTROLLER_WORD_NAMES.len())
}

fn push_noise(out: &mut Words, noise: &SensorNoise) {
    let _ = out.push(noise.linear_std.to_bits());
    let _ = out.push(noise.angular_std.to_bits());
    let _ = out.push(noise.seed as u32);
    let _ = out.push((noise.seed >> 32) as u32);
}

/// The noise of a `fopdt` or `sopdt` plant (none for another preset).
fn p_noise(plant: &AnyPlant) -> SensorNoise {
    match plant {
        AnyPlant::Fopdt(p) => p.noise(),
        AnyPlant::Sopdt(p) => p.noise(),
        AnyPlant::Husky(_) | AnyPlant::MorseLike(_) => SensorNoise::default(),
    }
}

/// The noise block, when the noise is not all 0.
fn push_optional_noise(out: &mut Words, noise: SensorNoise) {
    if noise != SensorNoise::default() {
        push_noise(out, &noise);
    }
}

impl AnyPlant {
    /// What each of [`AnyPlant::to_words`]'s words is, for the preset `name` (empty for
    /// another name).
    ///
    /// A controller setup other than the preset's follows these words, as
    /// [`CONTROLLER_WORD_NAMES`] lists them; [`AnyPlant::word_name`] names any word.
    pub fn word_names(name: &str) -> &'static [&'static str] {
        match name {
            "fopdt" => &FOPDT_NAMES,
            "sopdt" => &SOPDT_NAMES,
            "morse-like" => &MORSE_NAMES,
            "husky" => &HUSKY_NAMES,
            _ => &[],
        }
    }

    /// What the `i`-th word of preset `name`'s [`AnyPlant::to_words`] is, for words
    /// without the optional noise block of `fopdt` and `sopdt` (see
    /// [`AnyPlant::word_name_in`]).
    pub fn word_name(name: &str, i: usize) -> &'static str {
        Self::word_name_in(name, 0, i)
    }

    /// What the `i`-th of `count` words of preset `name`'s [`AnyPlant::to_words`] is:
    /// the count says whether a `fopdt` or `sopdt` plant's words carry its noise
    /// ([`NOISE_WORD_NAMES`]).
    pub fn word_name_in(name: &str, count: usize, i: usize) -> &'static str {
        let own = Self::word_names(name);
        if let Some(n) = own.get(i) {
            return n;
        }
        let mut rest = i - own.len();
        if has_noise_block(name, count.saturating_sub(own.len())) {
            if let Some(n) = NOISE_WORD_NAMES.get(rest) {
                return n;
            }
            rest -= NOISE_WORD_NAMES.len();
        }
        CONTROLLER_WORD_NAMES
            .get(rest)
            .copied()
            .unwrap_or("(extra word)")
    }

    /// This plant's parameters as words: each `f32` as its bits, each integer as itself, a
    /// 64-bit seed as two words (low first), in the order of [`AnyPlant::word_names`].
    /// A plant's noise comes along: for `husky` and `morse-like` always (their parameters
    /// hold it), for `fopdt` and `sopdt` after the channels' words when it is not all 0
    /// ([`NOISE_WORD_NAMES`]), so a plant without noise has the words it always had.
    pub fn to_words(&self) -> Words {
        let mut out = Words::new();
        // Every preset's words fit in MAX_WORDS, so no push below can fail.
        match self {
            Self::Fopdt(p) => {
                let p = p.params();
                for c in [p.linear, p.angular] {
                    for v in [c.gain, c.time_constant_s, c.dead_time_s] {
                        let _ = out.push(v.to_bits());
                    }
                }
                push_optional_noise(&mut out, p_noise(self));
            }
            Self::Sopdt(p) => {
                let p = p.params();
                for c in [p.linear, p.angular] {
                    for v in [c.gain, c.time_constant_s, c.time_constant2_s, c.dead_time_s] {
                        let _ = out.push(v.to_bits());
                    }
                }
                push_optional_noise(&mut out, p_noise(self));
            }
            Self::MorseLike(p) => {
                let p = p.params();
                let _ = out.push(p.lag_time_constant_s.to_bits());
                let _ = out.push(u32::from(p.extra_delay_samples));
                let _ = out.push(p.max_linear_accel_m_s2.to_bits());
                let _ = out.push(p.max_angular_accel_rad_s2.to_bits());
                push_noise(&mut out, &p.noise);
            }
            Self::Husky(h) => {
                let p = h.params();
                for v in [
                    p.mass_kg,
                    p.yaw_inertia_kg_m2,
                    p.wheel_radius_m,
                    p.track_m,
                    p.wheelbase_m,
                    p.battery_voltage_v,
                    p.gear_ratio,
                    p.torque_constant_nm_per_a,
                    p.winding_resistance_ohm,
                    p.rolling_resistance_coeff,
                    p.drivetrain_friction_nm,
                    p.lateral_friction_coeff,
                    p.lateral_slip_angle_ref_rad,
                    p.encoder_counts_per_m,
                ] {
                    let _ = out.push(v.to_bits());
                }
                let _ = out.push(u32::from(p.extra_delay_samples));
                let _ = out.push(u32::from(p.substeps));
                push_noise(&mut out, &p.noise);
            }
        }
        let setup = self.controller_setup();
        if ControllerSetup::preset(self.name()) != Some(setup) {
            push_controller(&mut out, &setup);
        }
        out
    }

    /// The preset `name` with the parameters `words` (as [`AnyPlant::to_words`] wrote
    /// them), validated as its constructor validates.
    ///
    /// # Errors
    /// An unknown preset (`name` is `"PLANT"`), too few or too many words, or a parameter
    /// the preset refuses (named).
    pub fn from_words(name: &str, words: &[u32]) -> Result<AnyPlant, PlantError> {
        let mut r = Reader {
            words: words.iter(),
            names: Self::word_names(name).iter(),
        };
        let plant = match name {
            "fopdt" => {
                let mut channel = || -> Result<FopdtParams, PlantError> {
                    Ok(FopdtParams {
                        gain: r.f32()?,
                        time_constant_s: r.f32()?,
                        dead_time_s: r.f32()?,
                    })
                };
                let (linear, angular) = (channel()?, channel()?);
                let plant = Fopdt::new(linear, angular)?;
                AnyPlant::Fopdt(match r.optional_noise(name)? {
                    Some(noise) => plant.with_noise(noise)?,
                    None => plant,
                })
            }
            "sopdt" => {
                let mut channel = || -> Result<SopdtParams, PlantError> {
                    Ok(SopdtParams {
                        gain: r.f32()?,
                        time_constant_s: r.f32()?,
                        time_constant2_s: r.f32()?,
                        dead_time_s: r.f32()?,
                    })
                };
                let (linear, angular) = (channel()?, channel()?);
                let plant = Sopdt::new(linear, angular)?;
                AnyPlant::Sopdt(match r.optional_noise(name)? {
                    Some(noise) => plant.with_noise(noise)?,
                    None => plant,
                })
            }
            "morse-like" => AnyPlant::MorseLike(MorseLike::new(MorseLikeParams {
                lag_time_constant_s: r.f32()?,
                extra_delay_samples: r.small()?,
                max_linear_accel_m_s2: r.f32()?,
                max_angular_accel_rad_s2: r.f32()?,
                noise: r.noise()?,
            })?),
            "husky" => AnyPlant::Husky(Husky::new(HuskyParams {
                mass_kg: r.f32()?,
                yaw_inertia_kg_m2: r.f32()?,
                wheel_radius_m: r.f32()?,
                track_m: r.f32()?,
                wheelbase_m: r.f32()?,
                battery_voltage_v: r.f32()?,
                gear_ratio: r.f32()?,
                torque_constant_nm_per_a: r.f32()?,
                winding_resistance_ohm: r.f32()?,
                rolling_resistance_coeff: r.f32()?,
                drivetrain_friction_nm: r.f32()?,
                lateral_friction_coeff: r.f32()?,
                lateral_slip_angle_ref_rad: r.f32()?,
                encoder_counts_per_m: r.f32()?,
                extra_delay_samples: r.small()?,
                substeps: r.small()?,
                noise: r.noise()?,
            })?),
            _ => {
                return Err(PlantError::Invalid {
                    name: "PLANT",
                    reason: "is not a plant-model preset",
                })
            }
        };
        // Exactly a controller block, or nothing more.
        if r.words.len() != CONTROLLER_WORD_NAMES.len() {
            r.finish()?;
            return Ok(plant);
        }
        r.names = CONTROLLER_WORD_NAMES.iter();
        let setup = r.controller()?;
        r.finish()?;
        plant.with_controller(setup)
    }
}
