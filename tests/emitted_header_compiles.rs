//! The emitted `gains.h` compiles as C11 with the library's header, without a warning,
//! and the C compiler reads every value back as the very `float` the tuner had.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use pid_nostd::{AntiWindup, DerivativeOn, DualPidConfig, Gains, PidConfig};
use std::path::Path;
use std::process::Command;
use tuner_host::evaluation::ScalarKind;
use tuner_host::genome::Fitness;
use tuner_host::outputs::emit::{render_c, GainsFile, Provenance};

/// Prints every field of GAINS_CONFIG as its bits (floats) or its value (enumerations).
const CHECK_C: &str = r#"
#include "gains.h"
#include <stdio.h>
#include <string.h>

static void bits(float f) { unsigned u; memcpy(&u, &f, sizeof u); printf("%08x\n", u); }

static void loop(const PidConfigF32 *c) {
    bits(c->gains.kp); bits(c->gains.ki); bits(c->gains.kd);
    bits(c->sample_time_s); bits(c->output_min); bits(c->output_max);
    bits(c->integral_min); bits(c->integral_max);
    printf("%u\n", (unsigned)c->anti_windup); bits(c->tracking_time_s);
    printf("%u\n", (unsigned)c->derivative_on); bits(c->derivative_filter_s);
    bits(c->setpoint_weight); bits(c->feed_forward); bits(c->output_rate_limit);
}

int main(void) {
    printf("%s\n", GAINS_PLANT);
    bits(GAINS_SAMPLE_TIME_S);
    loop(&GAINS_CONFIG.linear);
    loop(&GAINS_CONFIG.angular);
    for (size_t i = 0; i < sizeof GAINS_PLANT_PARAMS / sizeof GAINS_PLANT_PARAMS[0]; i++) {
        printf("%08x\n", (unsigned)GAINS_PLANT_PARAMS[i]);
    }
    return 0;
}
"#;

fn expected(c: &PidConfig<f32>) -> Vec<String> {
    let b = |f: f32| format!("{:08x}", f.to_bits());
    let (aw, tt) = match c.anti_windup {
        AntiWindup::Conditional => (0, 0.0),
        AntiWindup::BackCalculation { tracking_time_s } => (1, tracking_time_s),
        AntiWindup::None => (2, 0.0),
    };
    let on = u32::from(c.derivative_on == DerivativeOn::Error);
    vec![
        b(c.gains.kp),
        b(c.gains.ki),
        b(c.gains.kd),
        b(c.sample_time_s),
        b(c.output_min),
        b(c.output_max),
        b(c.integral_min),
        b(c.integral_max),
        aw.to_string(),
        b(tt),
        on.to_string(),
        b(c.derivative_filter_s),
        b(c.setpoint_weight),
        b(c.feed_forward),
        b(c.output_rate_limit.unwrap_or(0.0)),
    ]
}

#[test]
fn emitted_header_compiles_and_holds_the_exact_floats() {
    // Values whose shortest decimals need all nine digits, exponents, and every option.
    let mut linear = PidConfig::new(Gains::new(1.5912105, 17.082348, 1.25e-7), 0.02, -1.0, 1.0);
    linear.output_rate_limit = Some(4.0);
    linear.derivative_filter_s = 0.04;
    linear.derivative_on = DerivativeOn::Error;
    let mut angular = PidConfig::new(Gains::new(0.1 + 0.2, 3.4e38, 0.0), 0.02, -0.8, 1.0);
    angular.anti_windup = AntiWindup::BackCalculation {
        tracking_time_s: 0.3,
    };
    angular.setpoint_weight = 0.7;
    angular.feed_forward = 1e-30;
    let config = DualPidConfig { linear, angular };
    let fopdt = plant_model::FopdtParams {
        gain: 1.2936039,
        time_constant_s: 0.39977258,
        dead_time_s: 0.049970433,
    };
    let words = plant_model::AnyPlant::Fopdt(plant_model::Fopdt::new(fopdt, fopdt).unwrap())
        .to_words()
        .to_vec();
    let text = render_c(&GainsFile {
        provenance: Provenance {
            command: "tuner-host --emit gains.h".into(),
            experiment: 3,
            algorithm: "ep-plus".into(),
            seed: 1,
            generations: 10,
            population: 20,
        },
        plant: "fopdt".into(),
        // A plant from --plant-config: its parameters ride along as words.
        plant_params: words.clone(),
        scalar: ScalarKind::F32,
        ae_train: Fitness {
            linear: 0.02,
            angular: 0.03,
        },
        ae_test: Fitness {
            linear: 0.04,
            angular: 0.05,
        },
        config,
        warnings: vec!["a warning line, as the verdict writes it".into()],
        notes: Vec::new(),
        ae_live: None,
        ae_live_robots: Vec::new(),
        robustness: vec!["verdict: ok".into()],
        routes: Vec::new(),
    });
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("gains.h"), text).unwrap();
    std::fs::write(dir.path().join("check.c"), CHECK_C).unwrap();
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("pid-nostd-ffi/include");
    let exe = dir.path().join("check");
    // `cc` is the linker cargo itself uses on this host.
    let o = Command::new("cc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(&include)
        .arg("-I")
        .arg(dir.path())
        .arg(dir.path().join("check.c"))
        .arg("-o")
        .arg(&exe)
        .output()
        .expect("run cc");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = Command::new(&exe).output().unwrap();
    let printed = String::from_utf8(out.stdout).unwrap();
    let mut want = vec!["fopdt".to_string(), format!("{:08x}", 0.02f32.to_bits())];
    want.extend(expected(&config.linear));
    want.extend(expected(&config.angular));
    want.extend(words.iter().map(|w| format!("{w:08x}")));
    assert_eq!(printed.lines().collect::<Vec<_>>(), want);
}
