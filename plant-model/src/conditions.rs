//! What a real Husky meets in service, as seeded variants of [`HuskyParams`]: a payload,
//! the terrain under its tyres and the state of its battery. `--robust K` in the tuner
//! trains on K of them and `compare` scores every result on others never trained on.
//!
//! | condition | range | source |
//! |---|---|---|
//! | payload | 0–75 kg | the A200's rated payload (Clearpath Husky A200 spec sheet: "max payload 75 kg") |
//! | battery | 22–29 V | the A200's 24 V sealed lead-acid pack: ≈ 1.83 V per cell (deeply discharged) to 2.4 V per cell (on charge), 12 cells |
//! | terrain | concrete, gravel or grass, one in three each | rolling resistance and lateral friction ranges below |
//!
//! Terrain ranges (rolling resistance = force / weight; lateral friction μ = the tyres'
//! sliding limit, the quantity [`HuskyParams::lateral_friction_coeff`] is):
//!
//! | terrain | rolling resistance | lateral friction μ | sources |
//! |---|---|---|---|
//! | concrete | 0.010–0.020 | 0.75–0.90 | rolling: Carvill, *Mechanical Engineer's Data Handbook* (1993): new / worn asphalt and concrete 0.01 / 0.02; μ: Wong, *Theory of Ground Vehicles*, table of road adhesion: dry asphalt and concrete, sliding 0.75, peak 0.8–0.9 |
//! | gravel | 0.020–0.040 | 0.55–0.60 | rolling: Carvill, rolled new gravel 0.01–0.02 to loose worn gravel 0.04; μ: Wong, gravel, sliding 0.55, peak 0.6 |
//! | grass | 0.040–0.080 | 0.40–0.68 | rolling: Carvill, medium hard soil 0.08 (the Engineering ToolBox's table: soil medium hard, loose gravel 0.04–0.08); μ: Wong's earth road, wet sliding 0.4 to dry peak 0.68 — *our reading*: neither source measures turf |
//!
//! The nominal model (rolling 0.03, μ = 0.891) sits between concrete and gravel for the
//! first and at the top of concrete for the second (μ is calibrated to the Husky's
//! 2 rad/s spin, see [`HuskyParams`]).
//!
//! A payload adds mass and yaw inertia together: its inertia is that of a uniform block of
//! footprint [`ConditionBounds::payload_footprint_m`] (default 0.5 m × 0.4 m, a load that
//! fits the A200's top plate; our assumption) centred over the robot, `m·(a² + b²)/12`,
//! so 75 kg adds 2.56 kg·m² to the nominal 2.03. Its weight raises every friction force
//! (the model's normal forces follow `mass_kg`), which is what makes a loaded Husky turn
//! slower.

use crate::husky_params::HuskyParams;
use crate::noise::SplitMix64;

/// The ground under the tyres.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Terrain {
    /// Concrete or asphalt, dry.
    Concrete,
    /// Gravel, rolled or loose.
    Gravel,
    /// Grass on firm soil.
    Grass,
}

impl Terrain {
    /// Every terrain, in sampling order.
    pub const ALL: [Terrain; 3] = [Terrain::Concrete, Terrain::Gravel, Terrain::Grass];

    /// The terrain's name.
    pub const fn name(self) -> &'static str {
        match self {
            Terrain::Concrete => "concrete",
            Terrain::Gravel => "gravel",
            Terrain::Grass => "grass",
        }
    }

    /// Rolling-resistance coefficient range `(low, high)` (see the module docs).
    pub const fn rolling_resistance_range(self) -> (f32, f32) {
        match self {
            Terrain::Concrete => (0.010, 0.020),
            Terrain::Gravel => (0.020, 0.040),
            Terrain::Grass => (0.040, 0.080),
        }
    }

    /// Lateral friction coefficient range `(low, high)` (see the module docs).
    pub const fn lateral_friction_range(self) -> (f32, f32) {
        match self {
            Terrain::Concrete => (0.75, 0.90),
            Terrain::Gravel => (0.55, 0.60),
            Terrain::Grass => (0.40, 0.68),
        }
    }
}

/// The ranges [`Conditions::sample`] draws from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConditionBounds {
    /// Largest payload, kg (the smallest is 0).
    pub max_payload_kg: f32,
    /// Footprint `(length, width)` of the payload block, m: sets its yaw inertia.
    pub payload_footprint_m: (f32, f32),
    /// Battery voltage range `(low, high)`, V.
    pub battery_voltage_v: (f32, f32),
}

impl Default for ConditionBounds {
    /// The module docs' ranges: 0–75 kg on a 0.5 m × 0.4 m footprint, 22–29 V.
    fn default() -> Self {
        Self {
            max_payload_kg: 75.0,
            payload_footprint_m: (0.5, 0.4),
            battery_voltage_v: (22.0, 29.0),
        }
    }
}

/// One set of operating conditions of a Husky.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditions {
    /// Payload, kg.
    pub payload_kg: f32,
    /// Yaw inertia the payload adds, kg·m².
    pub payload_yaw_inertia_kg_m2: f32,
    /// The terrain.
    pub terrain: Terrain,
    /// Rolling-resistance coefficient on that terrain.
    pub rolling_resistance_coeff: f32,
    /// Lateral friction coefficient on that terrain.
    pub lateral_friction_coeff: f32,
    /// Battery voltage, V.
    pub battery_voltage_v: f32,
}

impl Conditions {
    /// The conditions with seed `seed`: payload uniform in `[0, max_payload_kg]`, a
    /// terrain (one in three each), its two coefficients uniform in the terrain's ranges,
    /// the battery uniform in its range; drawn in that order from one SplitMix64 stream,
    /// so the same seed and bounds give the same conditions on every platform. Bounds
    /// that are not finite or not positive count as 0 (no payload, the low voltage).
    pub fn sample(seed: u64, bounds: &ConditionBounds) -> Self {
        let mut rng = SplitMix64::new(seed);
        let clean = |v: f32| if v.is_finite() && v > 0.0 { v } else { 0.0 };
        let payload_kg = rng.uniform(0.0, clean(bounds.max_payload_kg));
        let terrain = match rng.below_or_equal(2) {
            0 => Terrain::Concrete,
            1 => Terrain::Gravel,
            _ => Terrain::Grass,
        };
        let (rr_lo, rr_hi) = terrain.rolling_resistance_range();
        let (mu_lo, mu_hi) = terrain.lateral_friction_range();
        let rolling_resistance_coeff = rng.uniform(rr_lo, rr_hi);
        let lateral_friction_coeff = rng.uniform(mu_lo, mu_hi);
        let (v_lo, v_hi) = bounds.battery_voltage_v;
        let battery_voltage_v = rng.uniform(clean(v_lo), clean(v_hi));
        let (a, b) = bounds.payload_footprint_m;
        let (a, b) = (clean(a), clean(b));
        Self {
            payload_kg,
            payload_yaw_inertia_kg_m2: payload_kg * (a * a + b * b) / 12.0,
            terrain,
            rolling_resistance_coeff,
            lateral_friction_coeff,
            battery_voltage_v,
        }
    }

    /// `params` under these conditions: the payload's mass and inertia added, the
    /// terrain's coefficients and the battery voltage in place of the nominal ones.
    /// Everything else (geometry, motors, encoder, noise) is kept.
    pub fn apply(&self, params: &HuskyParams) -> HuskyParams {
        let mut out = *params;
        out.mass_kg += self.payload_kg;
        out.yaw_inertia_kg_m2 += self.payload_yaw_inertia_kg_m2;
        out.rolling_resistance_coeff = self.rolling_resistance_coeff;
        out.lateral_friction_coeff = self.lateral_friction_coeff;
        // A zero voltage (bounds that were not positive) would not validate: keep the
        // nominal battery then.
        if self.battery_voltage_v > 0.0 {
            out.battery_voltage_v = self.battery_voltage_v;
        }
        out
    }
}
