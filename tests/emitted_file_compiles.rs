//! The emitted gains file compiles in a `no_std` crate for the Cortex-M4F target, both
//! through `include!` and as `mod gains;`, without a warning (missing docs included).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use pid_nostd::{AntiWindup, DualPidConfig, Gains, PidConfig};
use std::path::Path;
use std::process::Command;
use tuner_host::evaluation::ScalarKind;
use tuner_host::genome::Fitness;
use tuner_host::outputs::emit::{render, GainsFile, Provenance};

fn sample_file(scalar: ScalarKind, plant_params: Vec<u32>) -> String {
    let mut linear = PidConfig::new(Gains::new(0.52, 3.1e-3, 1.25e-7), 0.02, -1.0, 1.0);
    linear.output_rate_limit = Some(4.0);
    linear.derivative_filter_s = 0.04;
    let mut angular = PidConfig::new(Gains::new(1.7, 2.5, 0.0), 0.02, -0.8, 1.0);
    angular.anti_windup = AntiWindup::BackCalculation {
        tracking_time_s: 0.3,
    };
    render(&GainsFile {
        provenance: Provenance {
            command: "tuner-host --experiment 3 --emit gains.rs".into(),
            experiment: 3,
            algorithm: "ep mutation=scaled elitist=false carry-over=false scalar=f32".into(),
            seed: 1,
            generations: 100,
            population: 20,
        },
        plant: if plant_params.is_empty() {
            "husky"
        } else {
            "fopdt"
        }
        .into(),
        plant_params,
        scalar,
        ae_train: Fitness {
            linear: 0.02,
            angular: 0.03,
        },
        ae_test: Fitness {
            linear: 0.04,
            angular: 0.05,
        },
        config: DualPidConfig { linear, angular },
        // The verdict's header lines are comments: they must not break the build.
        warnings: vec!["linear velocity oscillates: up to ±0.2 m/s `tuner-host`".into()],
        notes: vec!["the test route's step 2 is out of reach".into()],
        // A live run's robot lines, the margins and verdict lines, routes of the user's
        // own: comments and one more constant, all of which must build.
        ae_live_robots: vec![(
            "/r0".into(),
            Fitness {
                linear: 0.025,
                angular: 0.035,
            },
            Fitness {
                linear: 0.045,
                angular: 0.055,
            },
        )],
        ae_live: Some((
            Fitness {
                linear: 0.025,
                angular: 0.035,
            },
            Fitness {
                linear: 0.045,
                angular: 0.055,
            },
        )),
        robustness: vec![
            "margins channel=linear gm_db=9.5 gm_rad_s=40.0 pm_deg=60.0 crossover_rad_s=12.0 ms=1.5 mt=1.1 delay_margin_s=0.08 bandwidth_rad_s=20.0".into(),
            "verdict: ok".into(),
        ],
        // One train segment and one test segment: (duration, linear, angular, shape).
        routes: vec![
            1,
            3.0f32.to_bits(),
            0.2f32.to_bits(),
            0.1f32.to_bits(),
            0,
            3.0f32.to_bits(),
            0.5f32.to_bits(),
            0.3f32.to_bits(),
            0,
        ],
    })
}

/// Builds the emitted file of `scalar` both ways in a fresh `no_std` crate that depends
/// on nothing but `pid-nostd` (`PLANT_PARAMS`, when there, is a plain `&[u32]`).
fn compiles_in_a_no_std_crate(scalar: ScalarKind, plant_params: Vec<u32>) {
    let check_params = if plant_params.is_empty() {
        String::new()
    } else {
        format!(
            " && PLANT_PARAMS.len() == {} && gains::PLANT_PARAMS[0] == {}",
            plant_params.len(),
            plant_params[0]
        )
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let krate = dir.path();
    std::fs::create_dir_all(krate.join("src")).unwrap();
    let pid = root.join("pid-nostd");
    std::fs::write(
        krate.join("Cargo.toml"),
        format!(
            "[package]\nname = \"gains-check\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\
             [dependencies]\npid-nostd = {{ path = {:?}, features = [\"fixed\"] }}\n[workspace]\n",
            pid.display().to_string()
        ),
    )
    .unwrap();
    let text = sample_file(scalar, plant_params);
    std::fs::write(krate.join("gains.rs"), &text).unwrap();
    std::fs::write(krate.join("src/gains.rs"), &text).unwrap();
    std::fs::write(
        krate.join("src/lib.rs"),
        format!(
            "//! Includes the emitted file both ways.\n#![no_std]\n#![deny(warnings, missing_docs)]\n\
             include!(\"../gains.rs\");\n/// As a module.\npub mod gains;\n\
             /// Both configurations build a controller.\npub fn build() -> bool {{\n\
             ::pid_nostd::DualPid::new(CONFIG).is_ok() && ::pid_nostd::DualPid::new(gains::CONFIG).is_ok()\n\
             && gains::PLANT.len() == 5 && SAMPLE_TIME_S > 0.0{check_params}\n}}\n"
        ),
    )
    .unwrap();
    // One target dir for every emitted file of these tests: pid-nostd and `fixed` are
    // built for the Cortex-M4F once (cargo's lock serialises the builds; only the small
    // checking crate differs).
    let target_dir = root.join("target").join("emit-check");
    let out = Command::new(env!("CARGO"))
        .args(["build", "--quiet", "--target", "thumbv7em-none-eabihf"])
        .current_dir(krate)
        .env("CARGO_TARGET_DIR", &target_dir)
        .env_remove("RUSTFLAGS")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the emitted file does not build:\n{}\n--- file ---\n{text}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn emitted_f32_file_compiles_in_a_no_std_crate_for_thumbv7em() {
    compiles_in_a_no_std_crate(ScalarKind::F32, Vec::new());
}

#[test]
fn a_file_with_plant_params_compiles_with_only_pid_nostd() {
    let fopdt = plant_model::FopdtParams {
        gain: 1.3,
        time_constant_s: 0.4,
        dead_time_s: 0.05,
    };
    let plant = plant_model::AnyPlant::Fopdt(plant_model::Fopdt::new(fopdt, fopdt).unwrap());
    compiles_in_a_no_std_crate(ScalarKind::F32, plant.to_words().to_vec());
}

#[test]
fn emitted_i16f16_file_compiles_in_a_no_std_crate_for_thumbv7em() {
    compiles_in_a_no_std_crate(ScalarKind::I16f16, Vec::new());
}
