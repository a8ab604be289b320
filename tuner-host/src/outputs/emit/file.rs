//! What a gains file says, and why a text is not one.

use crate::evaluation::ScalarKind;
use crate::genome::Fitness;
use pid_nostd::DualPidConfig;

/// Where a gains file came from, written into its header.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// The command line that produced the file (newlines replaced by spaces).
    pub command: String,
    /// The experiment preset (`1`, `2`, `3`).
    pub experiment: u8,
    /// The search algorithm and its settings, e.g. `ep mutation=scaled elitist=false`.
    pub algorithm: String,
    /// The seed of the run.
    pub seed: u64,
    /// Generations run (may be fewer than asked if the stop rule held).
    pub generations: usize,
    /// Individuals per generation.
    pub population: usize,
}

/// Everything a gains file says.
#[derive(Clone, Debug, PartialEq)]
pub struct GainsFile {
    /// The header's provenance.
    pub provenance: Provenance,
    /// The plant-model preset name the gains were tuned against (`PLANT`).
    pub plant: String,
    /// The parameters of that plant when they were not the preset's defaults
    /// (`--plant-config`), as `plant_model::AnyPlant::to_words` writes them
    /// (`PLANT_PARAMS`, read back by `AnyPlant::from_words`); empty for the defaults, and
    /// then the file has no `PLANT_PARAMS`.
    pub plant_params: Vec<u32>,
    /// The run's routes when they were the user's own (`--routes`), as
    /// [`crate::routes::Routes::to_words`] writes them (`ROUTES`); empty for the paper's,
    /// and then the file has no `ROUTES`.
    pub routes: Vec<u32>,
    /// The number type the controller was tuned (and must run) with; it sets the type of
    /// `LINEAR`, `ANGULAR` and `CONFIG`.
    pub scalar: ScalarKind,
    /// AE of the tuned controller on the training route, from rest.
    pub ae_train: Fitness,
    /// AE on the test route, from rest.
    pub ae_test: Fitness,
    /// The whole controller setup (`CONFIG`); `LINEAR`/`ANGULAR` are its gains and
    /// `SAMPLE_TIME_S` its linear loop's sample time. With `I16F16` the file holds these
    /// values rounded to `I16F16` ([`pid_nostd::Scalar::from_f32`]); [`super::parse`] gives back the
    /// `SAMPLE_TIME_S` value for a sample time that rounds to the same bits, and the exact
    /// value of the constant for every other field.
    pub config: DualPidConfig<f32>,
    /// A live-tuned file's winner re-run on the robot, train and test route (`ros2 tune`:
    /// `// AE train live:` and `// AE test live:`); `None` for a file tuned on a model.
    pub ae_live: Option<(Fitness, Fitness)>,
    /// `ros2 tune --fleet`: the winner's re-run on each robot, `(namespace, train AE,
    /// test AE)` in the order given (`// AE train live robot=<ns>:` and `// AE test live
    /// robot=<ns>:` after the live lines, which are then the fleet's mean or worst).
    /// Empty otherwise.
    pub ae_live_robots: Vec<(String, Fitness, Fitness)>,
    /// The verdict's warnings on the gains (SPEC §9), one `// warning: ` header line each.
    pub warnings: Vec<String>,
    /// The verdict's notes (facts about the routes), one `// note: ` header line each.
    pub notes: Vec<String>,
    /// The result's `margins channel=...` and `saturation channel=...` lines and its
    /// `verdict: ...` line, one `// ` header line each, after the AE lines (empty for a file without them).
    pub robustness: Vec<String>,
}

impl GainsFile {
    /// The plant the gains were tuned on: the preset `PLANT` with its `PLANT_PARAMS`
    /// (its parameters and its `[controller]` section), or its defaults without them.
    ///
    /// # Errors
    /// An unknown preset or parameters it refuses (named).
    pub fn tuned_plant(&self) -> Result<plant_model::AnyPlant, ParseError> {
        if self.plant_params.is_empty() {
            return plant_model::AnyPlant::preset(&self.plant)
                .ok_or_else(|| ParseError(format!("unknown PLANT {:?}", self.plant)));
        }
        plant_model::AnyPlant::from_words(&self.plant, &self.plant_params)
            .map_err(|e| ParseError(format!("PLANT_PARAMS: {e}")))
    }
}

impl GainsFile {
    /// The routes the gains were tuned on: the file's `ROUTES`, or the paper's without.
    ///
    /// # Errors
    /// `ROUTES` words that do not make two valid routes (named).
    pub fn tuned_routes(&self) -> Result<crate::routes::Routes, ParseError> {
        if self.routes.is_empty() {
            return Ok(crate::routes::Routes::paper());
        }
        crate::routes::Routes::from_words(&self.routes).map_err(ParseError)
    }
}

/// Why a file is not a gains file this version of `tuner-host` wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError(pub String);

impl std::fmt::Display for ParseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParseError {}
