//! Choosing a plant preset on the command line and loading its parameters from TOML.

use crate::failure::Failure;
use plant_model::{
    AnyPlant, Fopdt, FopdtParams, Husky, HuskyParams, MorseLike, MorseLikeParams, SensorNoise,
    Sopdt, SopdtParams,
};
use std::path::Path;

/// The plant-model presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PlantName {
    /// Physical skid-steer model of a Clearpath Husky (motor effort in, encoder velocity out).
    Husky,
    /// MORSE's kinematic actuator with the command accumulating the PID output (the paper).
    MorseLike,
    /// First order plus dead time per channel.
    Fopdt,
    /// Second order (two lags) plus dead time per channel.
    Sopdt,
}

impl PlantName {
    /// Every preset.
    pub const ALL: [PlantName; 4] = [
        PlantName::Husky,
        PlantName::MorseLike,
        PlantName::Fopdt,
        PlantName::Sopdt,
    ];

    /// The preset name, as in `PLANT` and in `plant_model::AnyPlant::name`.
    pub fn name(self) -> &'static str {
        match self {
            PlantName::Husky => "husky",
            PlantName::MorseLike => "morse-like",
            PlantName::Fopdt => "fopdt",
            PlantName::Sopdt => "sopdt",
        }
    }

    /// The preset called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// `--plant-config` for `fopdt`: one table per channel, the measurement noise, and the
/// ±2σ intervals `identify` writes (`--robust` samples within them).
#[derive(Debug, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub(super) struct FopdtConfig {
    linear: FopdtParams,
    angular: FopdtParams,
    noise: SensorNoise,
    #[serde(skip_serializing_if = "Option::is_none")]
    interval: Option<Intervals>,
}

/// `--plant-config` for `sopdt`: as [`FopdtConfig`].
#[derive(Debug, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub(super) struct SopdtConfig {
    linear: SopdtParams,
    angular: SopdtParams,
    noise: SensorNoise,
    #[serde(skip_serializing_if = "Option::is_none")]
    interval: Option<Intervals>,
}

/// The `[interval]` table of an identified `fopdt`/`sopdt` plant: per channel the half
/// widths of the ±2σ intervals of its parameters (`identify` writes them; `--robust N`
/// draws N plants uniformly within them).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Intervals {
    /// The linear channel's half widths.
    pub linear: HalfWidths,
    /// The angular channel's half widths.
    pub angular: HalfWidths,
}

/// Half widths (2σ) of one channel's parameters, in the parameters' units (0: known
/// exactly). `time_constant2_s` is `sopdt`'s second lag, 0 for `fopdt`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct HalfWidths {
    /// Of the gain, output unit per command unit.
    pub gain: f32,
    /// Of the time constant, s.
    pub time_constant_s: f32,
    /// Of the second time constant, s (`sopdt` only).
    #[serde(skip_serializing_if = "is_zero")]
    pub time_constant2_s: f32,
    /// Of the dead time, s.
    pub dead_time_s: f32,
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_zero(v: &f32) -> bool {
    *v == 0.0
}

impl Intervals {
    fn validate(&self) -> Result<(), String> {
        for (channel, h) in [("linear", self.linear), ("angular", self.angular)] {
            for (key, v) in [
                ("gain", h.gain),
                ("time_constant_s", h.time_constant_s),
                ("time_constant2_s", h.time_constant2_s),
                ("dead_time_s", h.dead_time_s),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(format!(
                        "interval.{channel}.{key} = {v}: a half width must be finite and >= 0"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// [`load`] and [`intervals`] together: the plant and the half widths `--robust` draws
/// its variants within.
///
/// # Errors
/// As [`load`] and [`intervals`].
pub fn load_with_intervals(
    name: PlantName,
    config: Option<&Path>,
) -> Result<(AnyPlant, Option<Intervals>), Failure> {
    Ok((load(name, config)?, intervals(name, config)?))
}

/// The `[interval]` table of a `fopdt`/`sopdt` `--plant-config` file, if it has one
/// (`None` for the other presets and without a file).
///
/// # Errors
/// The file cannot be read or parsed, or a half width is negative or not finite.
pub fn intervals(name: PlantName, config: Option<&Path>) -> Result<Option<Intervals>, Failure> {
    let Some(path) = config else {
        return Ok(None);
    };
    let (text, _) = read_text(path)?;
    let found = match name {
        PlantName::Fopdt => read_toml::<FopdtConfig>(path, &text, name)?.interval,
        PlantName::Sopdt => read_toml::<SopdtConfig>(path, &text, name)?.interval,
        PlantName::Husky | PlantName::MorseLike => None,
    };
    if let Some(i) = &found {
        i.validate()
            .map_err(|e| Failure::new(format!("--plant-config {}: {e}", path.display())))?;
    }
    Ok(found)
}

/// How the first line of a `PLANT.toml` written by `identify` starts and ends around its
/// preset's name: `# Parameters of the `fopdt` plant preset, ...`.
pub(crate) const PRESET_LINE_START: &str = "# Parameters of the `";
/// See [`PRESET_LINE_START`].
pub(crate) const PRESET_LINE_END: &str = "` plant preset";

/// The preset a file's first line names, if it is `identify`'s.
fn preset_named_in(text: &str) -> Option<&str> {
    let rest = text.lines().next()?.strip_prefix(PRESET_LINE_START)?;
    rest.split_once(PRESET_LINE_END).map(|(name, _)| name)
}

/// The presets other than `name` whose parameters `text` reads as.
fn other_presets_reading(text: &str, name: PlantName) -> Vec<&'static str> {
    fn reads<T: serde::de::DeserializeOwned>(text: &str) -> bool {
        toml::from_str::<T>(text).is_ok()
    }
    PlantName::ALL
        .into_iter()
        .filter(|p| *p != name)
        .filter(|p| match p {
            PlantName::Husky => reads::<HuskyParams>(text),
            PlantName::MorseLike => reads::<MorseLikeParams>(text),
            PlantName::Fopdt => reads::<FopdtConfig>(text),
            PlantName::Sopdt => reads::<SopdtConfig>(text),
        })
        .map(PlantName::name)
        .collect()
}

/// The file's text: the preset's parameters and its `[controller]` section apart (see
/// [`super::controller_toml::split`]).
fn read_text(path: &Path) -> Result<(String, String), Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::new(format!("--plant-config {}: {e}", path.display())))?;
    Ok(super::controller_toml::split(&text))
}

fn read_toml<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
    name: PlantName,
) -> Result<T, Failure> {
    let text = text.to_string();
    // The parameters of one preset can read as another's (sopdt's keys include fopdt's,
    // every key has a default): a file that says whose it is must be given to that one.
    if let Some(named) = preset_named_in(&text).filter(|n| *n != name.name()) {
        return Err(Failure::new(format!(
            "--plant-config {}: its first line says it holds `{}` parameters, not `{}`'s; use --plant {}",
            path.display(),
            crate::identify::one_line(named.to_string()),
            name.name(),
            crate::identify::one_line(named.to_string()),
        )));
    }
    toml::from_str(&text).map_err(|e| {
        // A file of another preset fails on its first key this one lacks: say whose it is.
        let hint = match other_presets_reading(&text, name).as_slice() {
            [] => String::new(),
            others => format!(
                "; these are parameters of {} (--plant {}), not of {}",
                others.join(" or "),
                others.join(" or --plant "),
                name.name()
            ),
        };
        let line = e
            .span()
            .map(|s| {
                text.get(..s.start)
                    .map_or(1, |t| t.matches('\n').count() + 1)
            })
            .map_or_else(String::new, |l| format!(" (line {l})"));
        Failure::new(format!(
            "--plant-config {}: {}{line}{hint}",
            path.display(),
            e.message().trim().replace('\n', " ")
        ))
    })
}

/// The preset `name`, with its default parameters or those of the TOML file `config`.
///
/// # Errors
/// The file cannot be read or parsed, has an unknown key, or its values are invalid
/// (the message names the parameter).
pub fn load(name: PlantName, config: Option<&Path>) -> Result<AnyPlant, Failure> {
    let bad = |e: plant_model::PlantError| {
        let origin = config.map_or_else(
            || "default parameters".to_string(),
            |p| format!("--plant-config {}", p.display()),
        );
        Failure::new(format!("{origin}: {e}"))
    };
    let texts = config.map(read_text).transpose()?;
    let file = config.zip(texts.as_ref());
    let plant = match name {
        PlantName::Husky => {
            let params: HuskyParams = match file {
                Some((p, (t, _))) => read_toml(p, t, name)?,
                None => HuskyParams::default(),
            };
            AnyPlant::Husky(Husky::new(params).map_err(bad)?)
        }
        PlantName::MorseLike => {
            let params: MorseLikeParams = match file {
                Some((p, (t, _))) => read_toml(p, t, name)?,
                None => MorseLikeParams::default(),
            };
            AnyPlant::MorseLike(MorseLike::new(params).map_err(bad)?)
        }
        PlantName::Fopdt => {
            let params: FopdtConfig = match file {
                Some((p, (t, _))) => read_toml(p, t, name)?,
                None => FopdtConfig::default(),
            };
            let plant = Fopdt::new(params.linear, params.angular).map_err(bad)?;
            AnyPlant::Fopdt(plant.with_noise(params.noise).map_err(bad)?)
        }
        PlantName::Sopdt => {
            let params: SopdtConfig = match file {
                Some((p, (t, _))) => read_toml(p, t, name)?,
                None => SopdtConfig::default(),
            };
            let plant = Sopdt::new(params.linear, params.angular).map_err(bad)?;
            AnyPlant::Sopdt(plant.with_noise(params.noise).map_err(bad)?)
        }
    };
    let Some((path, (_, controller))) = file else {
        return Ok(plant);
    };
    let setup = super::controller_toml::read(controller, plant.controller_setup(), path)?;
    plant.with_controller(setup).map_err(|e| {
        Failure::new(format!(
            "--plant-config {}: [controller] {e}",
            path.display()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::PlantName;
    use plant_model::AnyPlant;

    #[test]
    fn every_name_is_the_plant_model_preset_of_that_name() {
        for name in PlantName::ALL {
            let plant = AnyPlant::preset(name.name()).expect("a preset of that name");
            assert_eq!(plant.name(), name.name());
            assert_eq!(PlantName::from_name(name.name()), Some(name));
        }
        assert_eq!(AnyPlant::PRESETS.len(), PlantName::ALL.len());
    }
}
