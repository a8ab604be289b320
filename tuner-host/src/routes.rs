//! Routes of the user's own (`--routes FILE`): a TOML file naming a `train` and a `test`
//! route, each a list of setpoint segments, that replace the paper's two routes for the
//! whole run (docs/routes.md).
//!
//! The run's routes are installed once per process
//! ([`install`](crate::routes::install)) and read back by
//! [`train`](crate::routes::train) and [`test`](crate::routes::test) wherever the paper's
//! `Route::train()` / `Route::test()` were used: the objective, the from-rest
//! re-measurement, the verdict, the report, the plots and `evaluate`. Threading them as a
//! value through all of those (the `Copy` `ClosedLoop` among them) would touch every
//! output module for one optional setting.

use crate::failure::Failure;
use plant_model::route::{Segment, SEGMENT_WORDS};
use plant_model::{AnyPlant, Route};
use std::path::Path;
use std::sync::OnceLock;

/// A train and a test route.
#[derive(Clone, Debug, PartialEq)]
pub struct Routes {
    /// The route the search scores candidates on (`--route train`).
    pub train: Route,
    /// The route the winner is tested on (`--route test`).
    pub test: Route,
}

/// The file's layout: unknown keys are errors.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RoutesToml {
    train: Vec<Segment>,
    test: Vec<Segment>,
}

impl Routes {
    /// The paper's train and test routes.
    pub fn paper() -> Self {
        Self {
            train: Route::train(),
            test: Route::test(),
        }
    }

    /// Reads a routes file.
    ///
    /// # Errors
    /// A usage failure naming the file and the bad key or value.
    pub fn load(path: &Path) -> Result<Self, Failure> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Failure::usage(format!("--routes {}: {e}", path.display())))?;
        Self::parse(&text).map_err(|e| Failure::usage(format!("--routes {}: {e}", path.display())))
    }

    /// Reads the text of a routes file.
    ///
    /// # Errors
    /// One line naming the bad key, or the route, segment and value that is bad.
    pub fn parse(text: &str) -> Result<Self, String> {
        let file: RoutesToml =
            toml::from_str(text).map_err(|e| e.message().trim().replace('\n', " "))?;
        Ok(Self {
            train: route_of("train", &file.train)?,
            test: route_of("test", &file.test)?,
        })
    }

    /// The routes as words for a gains file (`ROUTES`): the train route's segment count,
    /// then per segment (train's, then test's) its duration, linear and angular setpoint
    /// as `f32` bits and its shape (0 step, 1 ramp); [`plant_model::routes_to_words`],
    /// whose reader [`plant_model::routes_from_words`] the firmwares replay them with.
    pub fn to_words(&self) -> Vec<u32> {
        plant_model::routes_to_words(&self.train, &self.test).to_vec()
    }

    /// What word `index` of [`Routes::to_words`] of `words` is, for the comment after it.
    pub fn word_comment(words: &[u32], index: usize) -> String {
        let word = words.get(index).copied().unwrap_or(0);
        let Some(i) = index.checked_sub(1) else {
            return format!("train segments = {word}");
        };
        let train = words.first().copied().unwrap_or(0) as usize;
        let (segment, field) = (i / SEGMENT_WORDS, i % SEGMENT_WORDS);
        let (name, n) = if segment < train {
            ("train", segment)
        } else {
            ("test", segment - train)
        };
        match field {
            0 => format!("{name}[{n}].duration_s = {:?}", f32::from_bits(word)),
            1 => format!("{name}[{n}].linear = {:?}", f32::from_bits(word)),
            2 => format!("{name}[{n}].angular = {:?}", f32::from_bits(word)),
            _ => format!("{name}[{n}].shape = {word} (0 step, 1 ramp)"),
        }
    }

    /// The routes back from [`Routes::to_words`], read as the firmwares read them
    /// ([`plant_model::routes_from_words`]).
    ///
    /// # Errors
    /// A word count or value that `to_words` does not write, named.
    pub fn from_words(words: &[u32]) -> Result<Self, String> {
        let (train, test) = plant_model::routes_from_words(words)
            .map_err(|e| format!("ROUTES ({} words): {e}", words.len()))?;
        Ok(Self { train, test })
    }

    /// A `note:` for each setpoint `plant` cannot hold: beyond a velocity-form
    /// controller's command range, or, for a first- or second-order model in effort form,
    /// beyond its gain times the effort range. (The Husky's and the MORSE-like model's
    /// reachable speeds are not a closed form; they get no note.)
    pub fn notes(&self, plant: &AnyPlant) -> Vec<String> {
        let Some(reach) = reachable(plant) else {
            return Vec::new();
        };
        let mut notes = Vec::new();
        for (name, route) in [("train", &self.train), ("test", &self.test)] {
            for (i, s) in route.segments().iter().enumerate() {
                for (channel, value, (lo, hi)) in [
                    ("linear", s.linear, reach.0),
                    ("angular", s.angular, reach.1),
                ] {
                    if !(lo..=hi).contains(&value) {
                        notes.push(format!(
                            "the {name} route's segment {} asks {channel} = {value}, outside what {} can reach ({lo} to {hi}): its AE cannot go to 0",
                            i + 1,
                            plant.name()
                        ));
                    }
                }
            }
        }
        notes
    }
}

/// The steady outputs `plant` can hold, per channel (linear, angular), if known.
fn reachable(plant: &AnyPlant) -> Option<((f32, f32), (f32, f32))> {
    let setup = plant.controller_setup();
    let range = |l: &plant_model::command::ChannelLimits, gain: f32| {
        let (a, b) = (gain * l.output_min, gain * l.output_max);
        (a.min(b), a.max(b))
    };
    let gains = match (setup.command, plant) {
        (plant_model::command::CommandForm::Velocity, _) => (1.0, 1.0),
        (_, AnyPlant::Fopdt(p)) => (p.params().linear.gain, p.params().angular.gain),
        (_, AnyPlant::Sopdt(p)) => (p.params().linear.gain, p.params().angular.gain),
        _ => return None,
    };
    Some((
        range(&setup.linear, gains.0),
        range(&setup.angular, gains.1),
    ))
}

/// The route `name` of `segments`, or a line naming the bad segment and value.
fn route_of(name: &str, segments: &[Segment]) -> Result<Route, String> {
    for (i, s) in segments.iter().enumerate() {
        s.samples().map_err(|e| {
            format!(
                "{name} segment {}: {e} (duration_s = {}, linear = {}, angular = {})",
                i + 1,
                s.duration_s,
                s.linear,
                s.angular
            )
        })?;
    }
    Route::new(segments).map_err(|e| format!("{name}: {e} (it has {})", segments.len()))
}

/// The routes of this process's run.
static ACTIVE: OnceLock<Routes> = OnceLock::new();

/// Makes `routes` the run's train and test routes. Once per process: a later call is
/// ignored (each command runs in its own process).
pub fn install(routes: Routes) {
    let _ = ACTIVE.set(routes);
}

/// The run's train route: the installed one, else the paper's.
pub fn train() -> Route {
    ACTIVE.get().map_or_else(Route::train, |r| r.train.clone())
}

/// The run's test route: the installed one, else the paper's.
pub fn test() -> Route {
    ACTIVE.get().map_or_else(Route::test, |r| r.test.clone())
}
