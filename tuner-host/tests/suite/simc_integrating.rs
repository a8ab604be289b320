//! SIMC on an integrating plant (issue 16, bug 3): the `morse-like` preset accumulates
//! the command, so its open-loop step is a ramp. A first-order fit to a ramp scales with
//! the experiment's length; the step test must see the ramp and use SIMC's integrating
//! rule instead.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use pid_nostd::DualPid;
use plant_model::{AnyPlant, Route};
use tuner_host::genome::Channel;
use tuner_host::search::classical::{self, Classical, ExperimentSettings, Rule, StepModel};

fn morse() -> AnyPlant {
    AnyPlant::preset("morse-like").unwrap()
}

fn settings(step_samples: usize) -> ExperimentSettings {
    ExperimentSettings {
        step_samples,
        ..ExperimentSettings::default()
    }
}

#[test]
fn a_ramp_is_not_fitted_by_a_first_order_model() {
    let err = classical::step_experiment(&morse(), Channel::Linear, &settings(250)).unwrap_err();
    assert!(err.contains("ramp"), "{err}");
}

/// The velocity follows the accumulated command, which grows by the step every 20 ms:
/// k′ = 1/h = 50 per second. The dead time lumps one frame, 3 extra samples and the
/// 20 ms lag: about 0.1 s. Neither may depend on how long the experiment ran.
#[test]
fn the_integrating_fit_is_the_plant_not_the_experiment() {
    for channel in Channel::BOTH {
        for samples in [100, 250, 1000] {
            let (model, _) = classical::step_model(&morse(), channel, &settings(samples)).unwrap();
            let StepModel::Integrating(model) = model else {
                panic!("{channel:?}, {samples} samples: not integrating: {model:?}");
            };
            assert!(
                (model.slope_gain - 50.0).abs() < 2.5,
                "{channel:?}, {samples} samples: {model:?}"
            );
            assert!(
                (0.06..0.14).contains(&model.dead_time_s),
                "{channel:?}, {samples} samples: {model:?}"
            );
        }
    }
}

/// The rule's gains on the paper's train route: the first-order misfit gave AE
/// 0.072/0.083; the integrating rule gives about 0.049/0.045 (ep-plus, which tunes for
/// this AE directly, about 0.027/0.020). SIMC's τc = θ aims at disturbance rejection,
/// and its integral winds up against the preset's acceleration limit on each step.
#[test]
fn simc_tunes_the_morse_like_plant_to_a_useful_ae() {
    let plant = morse();
    let rule = Classical::new(Rule::Simc, &plant, &ExperimentSettings::default()).unwrap();
    let genome = rule.genome();
    let config = plant_model::controller_setup::default_controller(
        &plant,
        genome.gains(Channel::Linear),
        genome.gains(Channel::Angular),
    );
    let mut pid = DualPid::new(config).unwrap();
    let mut episode_plant = plant;
    let report = plant_model::run_episode(&mut pid, &mut episode_plant, &Route::train());
    assert!(
        report.linear.ae < 0.055 && report.angular.ae < 0.055,
        "AE {} / {} with {genome:?}",
        report.linear.ae,
        report.angular.ae
    );
}

/// A slow self-regulating plant (τ = 10 s, twice the 5 s step) still rises at its end:
/// its tail/mean slope ratio (0.77) once passed for a ramp, θ clamped to one sample and
/// Kc came out about 10x too high. Its slope is not constant, so the step must be
/// repeated until it settles, and the gains must be near SIMC's self-regulating rule.
#[test]
fn a_slow_lag_is_not_mistaken_for_a_ramp() {
    let (gain, tau, theta) = (1.0_f32, 10.0_f32, 0.1_f32);
    let p = plant_model::FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    let plant = AnyPlant::Fopdt(plant_model::Fopdt::new(p, p).unwrap());
    let (model, experiments) =
        classical::step_model(&plant, Channel::Linear, &ExperimentSettings::default()).unwrap();
    assert!(
        matches!(model, StepModel::SelfRegulating(_)),
        "{model:?} after {experiments} experiments"
    );
    let got = classical::Classical::new(Rule::Simc, &plant, &ExperimentSettings::default())
        .unwrap()
        .genome()
        .triple(Channel::Linear);
    let expected = classical::simc_gains(&classical::FopdtModel {
        gain: f64::from(gain),
        time_constant_s: f64::from(tau),
        dead_time_s: f64::from(theta),
    });
    for (g, e) in got.iter().zip(expected) {
        let ratio = g / e;
        assert!(
            (1.0 / 1.5..1.5).contains(&ratio),
            "gains {got:?} vs SIMC {expected:?}"
        );
    }
}

/// Review of the slow-lag fix: a lag about 4× slower than the longest stretched step
/// (τ ≈ 20 s) was neither settled nor a ramp at every length and the step test failed;
/// slower still (τ = 40 s) it reads as a ramp. Both now give SIMC gains: the first-order
/// fit at τ = 20 s, and positive, finite gains either way.
#[test]
fn lags_slower_than_the_longest_step_still_get_gains() {
    for tau in [20.0_f32, 40.0] {
        let p = plant_model::FopdtParams {
            gain: 1.0,
            time_constant_s: tau,
            dead_time_s: 0.1,
        };
        let plant = AnyPlant::Fopdt(plant_model::Fopdt::new(p, p).unwrap());
        let (model, experiments) =
            classical::step_model(&plant, Channel::Linear, &ExperimentSettings::default())
                .unwrap_or_else(|e| panic!("tau {tau} s: {e}"));
        if tau == 20.0 {
            assert!(
                matches!(model, StepModel::SelfRegulating(_)),
                "{model:?} after {experiments} experiments"
            );
        }
        let gains = classical::Classical::new(Rule::Simc, &plant, &ExperimentSettings::default())
            .unwrap()
            .genome()
            .triple(Channel::Linear);
        assert!(
            gains[0] > 0.0 && gains[1] > 0.0 && gains.iter().all(|g| g.is_finite()),
            "tau {tau} s: {gains:?}"
        );
    }
}
