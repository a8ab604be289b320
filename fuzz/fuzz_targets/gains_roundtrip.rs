//! Writer then reader of the gains file, for any values the tuner can put in one: the
//! reader must accept every file the writer wrote and give back its values (exactly for
//! `f32`; rounded to `I16F16` as the file holds them for `--scalar i16f16`).
#![no_main]

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use pid_nostd::fixed::types::I16F16;
use pid_nostd::{AntiWindup, DerivativeOn, DualPidConfig, Gains, PidConfig, Scalar};
use tuner_host::evaluation::fitness::ScalarKind;
use tuner_host::genome::Fitness;
use tuner_host::outputs::emit::{parse, render, GainsFile, Provenance};

fn config(u: &mut Unstructured<'_>) -> arbitrary::Result<PidConfig<f32>> {
    let mut c = PidConfig::new(
        Gains::new(u.arbitrary()?, u.arbitrary()?, u.arbitrary()?),
        u.arbitrary()?,
        u.arbitrary()?,
        u.arbitrary()?,
    );
    c.integral_min = u.arbitrary()?;
    c.integral_max = u.arbitrary()?;
    c.anti_windup = match u.int_in_range(0_u8..=2)? {
        0 => AntiWindup::None,
        1 => AntiWindup::Conditional,
        _ => AntiWindup::BackCalculation {
            tracking_time_s: u.arbitrary()?,
        },
    };
    if u.arbitrary()? {
        c.derivative_on = DerivativeOn::Error;
    }
    c.derivative_filter_s = u.arbitrary()?;
    c.setpoint_weight = u.arbitrary()?;
    c.feed_forward = u.arbitrary()?;
    c.output_rate_limit = u.arbitrary()?;
    Ok(c)
}

/// A file as the tuner writes it: the plant is a preset name and the algorithm a
/// one-line description (both come from the tuner's own code); the command line, the
/// verdict's warnings and notes and every number are anything.
fn gains_file(u: &mut Unstructured<'_>) -> arbitrary::Result<GainsFile> {
    let algorithm: String = u.arbitrary()?;
    Ok(GainsFile {
        provenance: Provenance {
            command: u.arbitrary()?,
            experiment: u.arbitrary()?,
            algorithm: algorithm.replace(['\n', '\r'], " "),
            seed: u.arbitrary()?,
            generations: u.arbitrary()?,
            population: u.arbitrary()?,
        },
        plant: u.choose(&["husky", "morse-like", "fopdt"])?.to_string(),
        plant_params: u.arbitrary()?,
        scalar: if u.arbitrary()? {
            ScalarKind::I16f16
        } else {
            ScalarKind::F32
        },
        ae_train: Fitness {
            linear: u.arbitrary()?,
            angular: u.arbitrary()?,
        },
        ae_test: Fitness {
            linear: u.arbitrary()?,
            angular: u.arbitrary()?,
        },
        config: DualPidConfig {
            linear: config(u)?,
            angular: config(u)?,
        },
        ae_live: if u.arbitrary()? {
            Some((
                Fitness {
                    linear: u.arbitrary()?,
                    angular: u.arbitrary()?,
                },
                Fitness {
                    linear: u.arbitrary()?,
                    angular: u.arbitrary()?,
                },
            ))
        } else {
            None
        },
        // Namespaces are ROS names (the tuner refuses others); the AEs anything.
        ae_live_robots: {
            let n = u.int_in_range(0..=3)?;
            let mut robots = Vec::new();
            for _ in 0..n {
                let name = u.choose(&["/r0", "/r1", "/a200_0000", "/lab/r2"])?;
                let mut ae = || -> arbitrary::Result<Fitness> {
                    Ok(Fitness {
                        linear: u.arbitrary()?,
                        angular: u.arbitrary()?,
                    })
                };
                let (train, test) = (ae()?, ae()?);
                robots.push((name.to_string(), train, test));
            }
            robots
        },
        warnings: u.arbitrary()?,
        notes: u.arbitrary()?,
        // The margins and verdict lines are the tuner's own text, not free input.
        robustness: Vec::new(),
        routes: u.arbitrary()?,
    })
}

/// Equal as the file says them: same bits, or both NaN.
fn same(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()) || a == b
}

fn same_config(a: &PidConfig<f32>, b: &PidConfig<f32>) -> bool {
    let values = [
        (a.gains.kp, b.gains.kp),
        (a.gains.ki, b.gains.ki),
        (a.gains.kd, b.gains.kd),
        (a.sample_time_s, b.sample_time_s),
        (a.output_min, b.output_min),
        (a.output_max, b.output_max),
        (a.integral_min, b.integral_min),
        (a.integral_max, b.integral_max),
        (a.derivative_filter_s, b.derivative_filter_s),
        (a.setpoint_weight, b.setpoint_weight),
        (a.feed_forward, b.feed_forward),
    ];
    let windup = match (a.anti_windup, b.anti_windup) {
        (
            AntiWindup::BackCalculation { tracking_time_s: x },
            AntiWindup::BackCalculation { tracking_time_s: y },
        ) => same(x, y),
        (x, y) => x == y,
    };
    let rate = match (a.output_rate_limit, b.output_rate_limit) {
        (Some(x), Some(y)) => same(x, y),
        (x, y) => x.is_none() && y.is_none(),
    };
    values.iter().all(|&(x, y)| same(x, y)) && windup && rate && a.derivative_on == b.derivative_on
}

/// What the file holds for `c`: the values themselves for `f32`; for `I16F16` their
/// rounding, except a sample time that rounds like `SAMPLE_TIME_S`, which is read back
/// as `SAMPLE_TIME_S`.
fn as_written(kind: ScalarKind, c: &PidConfig<f32>, sample_time_s: f32) -> PidConfig<f32> {
    match kind {
        ScalarKind::F32 => *c,
        ScalarKind::I16f16 => {
            let q = |v: f32| <I16F16 as Scalar>::from_f32(v).to_num::<f32>();
            let mut w = c.map(q);
            if <I16F16 as Scalar>::from_f32(c.sample_time_s)
                == <I16F16 as Scalar>::from_f32(sample_time_s)
            {
                w.sample_time_s = sample_time_s;
            }
            w
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(file) = gains_file(&mut Unstructured::new(data)) else {
        return;
    };
    let text = render(&file);
    let back = match parse(&text) {
        Ok(back) => back,
        Err(e) => panic!("the reader refuses what the writer wrote: {e}\n{text}"),
    };
    assert_eq!(
        render(&back),
        text,
        "the file read back renders differently"
    );
    let command = file.provenance.command.replace(['\n', '\r'], " ");
    assert_eq!(back.provenance.command, command);
    assert_eq!(back.provenance.algorithm, file.provenance.algorithm);
    assert_eq!(back.plant, file.plant);
    let one_line = |lines: &[String]| -> Vec<String> {
        lines.iter().map(|l| l.replace(['\n', '\r'], " ")).collect()
    };
    assert_eq!(back.warnings, one_line(&file.warnings));
    assert_eq!(back.notes, one_line(&file.notes));
    assert_eq!(back.scalar, file.scalar);
    assert_eq!(back.ae_live_robots.len(), file.ae_live_robots.len());
    for (b, f) in back.ae_live_robots.iter().zip(&file.ae_live_robots) {
        assert_eq!(b.0, f.0);
        assert!(same(b.1.linear, f.1.linear) && same(b.2.angular, f.2.angular));
    }
    assert!(same(back.ae_train.linear, file.ae_train.linear));
    assert!(same(back.ae_test.angular, file.ae_test.angular));
    let h = file.config.linear.sample_time_s;
    let linear = as_written(file.scalar, &file.config.linear, h);
    let angular = as_written(file.scalar, &file.config.angular, h);
    assert!(
        same_config(&back.config.linear, &linear),
        "linear: {:?} read back as {:?}",
        linear,
        back.config.linear
    );
    assert!(
        same_config(&back.config.angular, &angular),
        "angular: {:?} read back as {:?}",
        angular,
        back.config.angular
    );
});
