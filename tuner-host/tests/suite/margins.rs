//! The margins against python-control (`scripts/margins_check.py` wrote the fixtures):
//! the same loops, built independently, must agree within GM and Ms 1 %, PM 0.5°, delay
//! margin 2 %.

use pid_nostd::{Gains, PidConfig};
use plant_model::{FopdtParams, MorseLikeParams, SopdtParams};
use std::collections::HashMap;
use tuner_host::genome::Channel;
use tuner_host::margins::husky::TAPS;
use tuner_host::margins::{ChannelMargins, ChannelModel, LoopForm, PlantResponse};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/margins.csv");

fn margins_of(row: &HashMap<String, String>) -> ChannelMargins {
    let f = |k: &str| row[k].parse::<f32>().unwrap();
    let model = match row["plant"].as_str() {
        "fopdt" => ChannelModel::fopdt(&FopdtParams {
            gain: f("gain"),
            time_constant_s: f("tau1_s"),
            dead_time_s: f("dead_time"),
        }),
        "sopdt" => ChannelModel::sopdt(&SopdtParams {
            gain: f("gain"),
            time_constant_s: f("tau1_s"),
            time_constant2_s: f("tau2_s"),
            dead_time_s: f("dead_time"),
        }),
        _ => ChannelModel::morse_like(&MorseLikeParams {
            lag_time_constant_s: f("tau1_s"),
            extra_delay_samples: f("dead_time") as u8,
            ..MorseLikeParams::default()
        }),
    };
    let mut config = PidConfig::new(Gains::new(f("kp"), f("ki"), f("kd")), 0.02, -10.0, 10.0);
    config.derivative_filter_s = f("filter_s");
    let form = match row["form"].as_str() {
        "effort" => LoopForm::Effort,
        _ => LoopForm::Velocity,
    };
    PlantResponse::from_models(vec![model.clone()], vec![model]).channel_margins(
        Channel::Linear,
        &config,
        form,
    )
}

fn within(name: &str, case: &str, got: f32, want: f64, ok: impl Fn(f64, f64) -> bool) {
    let got = f64::from(got);
    let agree = (got.is_infinite() && want.is_infinite()) || ok(got, want);
    assert!(agree, "{case}: {name} = {got}, python-control {want}");
}

#[test]
fn margins_fixtures_agree_with_python_control() {
    let mut reader = csv::Reader::from_path(FIXTURES).unwrap();
    let header = reader.headers().unwrap().clone();
    let mut cases = 0;
    let mut unstable = 0;
    for record in reader.records() {
        let record = record.unwrap();
        let row: HashMap<String, String> = header
            .iter()
            .zip(record.iter())
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let case = row["case"].clone();
        let want = |k: &str| row[k].parse::<f64>().unwrap();
        let m = margins_of(&row);
        assert_eq!(m.stable, want("stable") == 1.0, "{case}: stability");
        let relative = |tolerance: f64| move |g: f64, w: f64| ((g - w) / w).abs() <= tolerance;
        // 1 % on the gain margin as a factor: 20·log10(1.01) dB.
        within("gm_db", &case, m.gm_db, want("gm_db"), |g, w| {
            (g - w).abs() <= 20.0 * 1.01_f64.log10()
        });
        within("pm_deg", &case, m.pm_deg, want("pm_deg"), |g, w| {
            (g - w).abs() <= 0.5
        });
        within("ms", &case, m.ms, want("ms"), relative(0.01));
        within("mt", &case, m.mt, want("mt"), relative(0.01));
        within(
            "delay_margin_s",
            &case,
            m.delay_margin_s,
            want("delay_margin_s"),
            |g, w| (g - w).abs() <= 0.02 * w.abs(),
        );
        within(
            "crossover_rad_s",
            &case,
            m.crossover_rad_s,
            want("crossover_rad_s"),
            relative(0.01),
        );
        within(
            "gm_rad_s",
            &case,
            m.gm_rad_s,
            want("gm_rad_s"),
            relative(0.01),
        );
        cases += 1;
        unstable += usize::from(!m.stable);
    }
    assert!(
        cases >= 6 && unstable >= 1,
        "{cases} cases, {unstable} unstable"
    );
}

/// The Husky's pulse responses have died out within the taps kept (so its FIR model is
/// the plant), and its margins exist for gains near those it is tuned to.
#[test]
fn the_husky_linearisation_is_complete_and_has_margins() {
    let points =
        tuner_host::margins::husky::linearise(&plant_model::HuskyParams::default()).unwrap();
    // Train's -0.3 and 0.3, test's 0.1; the test route's 0.7 m/s with 0.7 rad/s needs a
    // side's effort past its limit.
    assert_eq!(
        points.len(),
        3,
        "{:?}",
        points.iter().map(|p| p.setpoint).collect::<Vec<_>>()
    );
    for p in &points {
        for model in [&p.linear, &p.angular] {
            // Trimmed where it fell under 10⁻³ of its peak: well inside the window.
            let kept = model.numerator.len();
            assert!(kept > 3 && kept < TAPS / 2, "{:?}: {kept} taps", p.setpoint);
        }
    }
    let plant = plant_model::AnyPlant::preset("husky").unwrap();
    let config = plant_model::controller_setup::husky_loop(Gains::new(1.0, 2.0, 0.0));
    let m = PlantResponse::new(&plant).unwrap().channel_margins(
        Channel::Linear,
        &config,
        LoopForm::Effort,
    );
    assert!(
        m.stable && m.ms > 1.0 && m.ms < 3.0 && m.gm_db > 0.0 && m.pm_deg > 0.0,
        "{m:?}"
    );
}

/// `evaluate` prints both margins lines right after its AE line, for every preset, with
/// the fields in the documented order.
#[test]
fn evaluate_prints_margins_lines_after_the_ae_line_for_every_plant() {
    for plant in ["husky", "morse-like", "fopdt", "sopdt"] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path();
        crate::support::cli::tuner_ok(
            &[
                "--experiment",
                "2",
                "--generations",
                "2",
                "--population",
                "4",
                "--plant",
                plant,
                "--out",
                "out",
                "--emit",
                "gains.rs",
                "--quiet",
            ],
            path,
        );
        let o = crate::support::cli::tuner_ok(&["evaluate", "--gains", "gains.rs"], path);
        let text = String::from_utf8(o.stdout).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines[0].starts_with("route=train ae_linear="),
            "{plant}: {text}"
        );
        // Then, for the route run, each channel's peak command and share at a limit.
        for (line, channel) in lines[3..5].iter().zip(["linear", "angular"]) {
            let fields: Vec<(&str, &str)> = line
                .split(' ')
                .skip(1)
                .map(|kv| kv.split_once('=').unwrap())
                .collect();
            let keys: Vec<&str> = fields.iter().map(|f| f.0).collect();
            assert_eq!(
                keys,
                ["channel", "route", "peak_command", "at_limit_percent"],
                "{plant}: {line}"
            );
            assert!(
                line.starts_with(&format!("saturation channel={channel} route=train ")),
                "{plant}: {line}"
            );
            let share: f32 = fields[3].1.parse().unwrap();
            let peak: f32 = fields[2].1.parse().unwrap();
            assert!(
                (0.0..=100.0).contains(&share) && peak > 0.0,
                "{plant}: {line}"
            );
        }
        for (line, channel) in lines[1..3].iter().zip(["linear", "angular"]) {
            let keys: Vec<&str> = line
                .split(' ')
                .skip(1)
                .map(|kv| kv.split('=').next().unwrap())
                .collect();
            assert!(
                line.starts_with(&format!("margins channel={channel} ")),
                "{plant}: {line}"
            );
            assert_eq!(
                keys,
                [
                    "channel",
                    "gm_db",
                    "gm_rad_s",
                    "pm_deg",
                    "crossover_rad_s",
                    "ms",
                    "mt",
                    "delay_margin_s",
                    "bandwidth_rad_s"
                ],
                "{plant}: {line}"
            );
            for kv in line.split(' ').skip(2) {
                let v = kv.split('=').nth(1).unwrap();
                assert!(v == "inf" || v.parse::<f32>().is_ok(), "{plant}: {line}");
            }
        }
    }
}

/// The `ms=` value of `channel`'s margins line in `evaluate`'s output.
fn ms_of(text: &str, channel: &str) -> f32 {
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("margins channel={channel} ")))
        .unwrap();
    let v = line
        .split(' ')
        .find_map(|kv| kv.strip_prefix("ms="))
        .unwrap();
    v.parse().unwrap()
}

/// `--max-ms 1.6`: the emitted gains' Ms, recomputed by `evaluate`, is within the bound on
/// both channels, where the same run without it exceeds 1.6 on one.
#[test]
fn a_run_under_max_ms_emits_gains_within_the_bound() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "--plant",
            "fopdt",
            "--experiment",
            "3",
            "--seed",
            "1",
            "--emit",
            "g.rs",
            "--out",
            "out",
            "-q",
        ];
        args.extend_from_slice(extra);
        crate::support::cli::tuner_ok(&args, dir.path());
        let o = crate::support::cli::tuner_ok(&["evaluate", "--gains", "g.rs"], dir.path());
        let text = String::from_utf8(o.stdout).unwrap();
        (ms_of(&text, "linear"), ms_of(&text, "angular"))
    };
    let free = run(&[]);
    assert!(free.0.max(free.1) > 1.6, "{free:?}");
    let bounded = run(&["--max-ms", "1.6"]);
    assert!(bounded.0 <= 1.6 && bounded.1 <= 1.6, "{bounded:?}");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(["--plant", "fopdt", "--max-ms", "0.9"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("\"0.9\""));
}

/// Without whole dead time a loop reaches −180° only at the Nyquist frequency, where L is
/// real: the gain margin is there, 1/|L(−1)| in closed form (review of issue 26).
#[test]
fn a_loop_crossing_minus_180_only_at_nyquist_has_its_gain_margin_there() {
    let (gain, tau, kp, ki) = (1.0f32, 0.25f32, 10.0f32, 20.0f32);
    let model = ChannelModel::fopdt(&FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: 0.0,
    });
    let config = PidConfig::new(Gains::new(kp, ki, 0.0), 0.02, -10.0, 10.0);
    let m = PlantResponse::from_models(vec![model.clone()], vec![model]).channel_margins(
        Channel::Linear,
        &config,
        LoopForm::Effort,
    );
    // P(z) = K(1−a)z⁻¹/(1−az⁻¹), C(z) = kp + ki·h·z⁻¹/(1−z⁻¹), at z = −1.
    let a = (-0.02f64 / f64::from(tau)).exp();
    let p = -f64::from(gain) * (1.0 - a) / (1.0 + a);
    let c = f64::from(kp) - f64::from(ki) * 0.02 / 2.0;
    let want_db = -20.0 * (p * c).abs().log10();
    assert!(m.stable);
    assert!(
        (f64::from(m.gm_db) - want_db).abs() < 0.05,
        "{} vs {want_db}",
        m.gm_db
    );
    assert!(
        (f64::from(m.gm_rad_s) - std::f64::consts::PI / 0.02).abs() < 0.01,
        "{}",
        m.gm_rad_s
    );
}

/// The value of `key=` in `channel`'s margins line of `evaluate`'s output.
fn field_of(text: &str, channel: &str, key: &str) -> f32 {
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("margins channel={channel} ")))
        .unwrap();
    let v = line
        .split(' ')
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .unwrap();
    v.parse().unwrap()
}

/// The mis-identified case: gains tuned on the fit of a log that did not start at
/// rest (linear τ 22 % short, no dead time) are unstable on the true plant. `evaluate` on
/// the truth says so with margins a control engineer reads as "past instability": Ms
/// infinite, and the gain and phase margins both negative (the phase followed from 0 Hz,
/// not folded back to a positive angle), where the model's own loop has them positive.
#[test]
fn gains_tuned_on_a_misidentified_model_are_unstable_on_the_truth_with_negative_margins() {
    let dir = tempfile::tempdir().unwrap();
    let fixtures = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");
    let model = format!("{fixtures}/misidentified_fopdt.toml");
    let truth = format!("{fixtures}/effort_fopdt.toml");
    crate::support::cli::tuner_ok(
        &[
            "--plant",
            "fopdt",
            "--plant-config",
            &model,
            "--experiment",
            "3",
            "--seed",
            "1",
            "--emit",
            "g.rs",
            "--out",
            "out",
            "-q",
        ],
        dir.path(),
    );
    let evaluate = |config: &str| {
        let o = crate::support::cli::tuner_ok(
            &[
                "evaluate",
                "--gains",
                "g.rs",
                "--plant",
                "fopdt",
                "--plant-config",
                config,
            ],
            dir.path(),
        );
        String::from_utf8(o.stdout).unwrap()
    };
    let on_model = evaluate(&model);
    assert!(
        field_of(&on_model, "linear", "ms").is_finite(),
        "{on_model}"
    );
    assert!(field_of(&on_model, "linear", "gm_db") > 0.0, "{on_model}");
    assert!(field_of(&on_model, "linear", "pm_deg") > 0.0, "{on_model}");
    let on_truth = evaluate(&truth);
    assert!(
        field_of(&on_truth, "linear", "ms").is_infinite(),
        "{on_truth}"
    );
    assert!(field_of(&on_truth, "linear", "gm_db") < 0.0, "{on_truth}");
    assert!(field_of(&on_truth, "linear", "pm_deg") < 0.0, "{on_truth}");
    assert_eq!(field_of(&on_truth, "linear", "delay_margin_s"), 0.0);
    // On the model the loop is stable: no verdict line. On the truth it is unstable:
    // `evaluate`'s last line says do not flash, and what to run instead.
    assert!(!on_model.contains("verdict:"), "{on_model}");
    let last = on_truth.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("verdict: do not flash: the linear loop is unstable")
            && last.ends_with(&format!(
                "; try: tuner-host --algorithm ep-plus --plant fopdt --plant-config {truth} --max-ms 1.6"
            )),
        "{on_truth}"
    );
}

/// A small deterministic generator for the sweeps below.
fn lcg(state: &mut u64) -> f32 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 40) as f32 / (1u64 << 24) as f32
}

/// Gains over the search box's range, every plant kind, both forms (velocity on the
/// rational plants): every unstable loop has a gain margin under 0 dB and a phase margin
/// of at most 0° (never the positive figures of a stable loop), and the Ms that
/// `--max-ms` computes quickly is the full analysis's up to Ms 3 (within 0.1 % far from
/// the bound, 10⁻⁵ at it), and over 2.5 above (a second, narrower peak can be missed).
#[test]
fn unstable_loops_have_no_positive_margins_and_the_quick_ms_is_the_full_one() {
    let mut state = 7_u64;
    let (mut unstable, mut loops, mut past_minus_180) = (0, 0, 0);
    for name in ["fopdt", "sopdt", "morse-like", "husky"] {
        let plant = plant_model::AnyPlant::preset(name).unwrap();
        let response = PlantResponse::new(&plant).unwrap();
        let forms: &[LoopForm] = match name {
            "fopdt" | "sopdt" => &[LoopForm::Effort, LoopForm::Velocity],
            _ => &[LoopForm::Effort],
        };
        for &form in forms {
            for _ in 0..40 {
                let scale = if form == LoopForm::Velocity { 0.2 } else { 8.0 };
                let gains = Gains::new(
                    scale * lcg(&mut state),
                    scale * 4.0 * lcg(&mut state),
                    0.2 * scale * lcg(&mut state) * lcg(&mut state),
                );
                let config =
                    plant_model::controller_setup::default_controller(&plant, gains, gains);
                for channel in [Channel::Linear, Channel::Angular] {
                    let pid = match channel {
                        Channel::Linear => &config.linear,
                        Channel::Angular => &config.angular,
                    };
                    let m = response.channel_margins(channel, pid, form);
                    // Far from any bound (the parabola's refinement), and at one.
                    let quick = response.channel_ms(channel, pid, form, f32::INFINITY);
                    let at_bound = response.channel_ms(channel, pid, form, m.ms);
                    loops += 1;
                    if m.stable {
                        let agree = if m.ms <= 3.0 {
                            (quick - m.ms).abs() <= 1e-3 * m.ms
                                && (at_bound - m.ms).abs() <= 1e-5 * m.ms
                        } else {
                            quick > 2.5 && at_bound > 2.5
                        };
                        assert!(
                            agree,
                            "{name} {form:?} {gains:?}: quick Ms {quick} ({at_bound} at the bound), full {}",
                            m.ms
                        );
                    } else {
                        unstable += 1;
                        assert!(
                            quick.is_infinite() && at_bound.is_infinite(),
                            "{name} {gains:?}: {quick}"
                        );
                        // With one integrator in the loop (effort form on a stable
                        // plant) a crossing left of −1 exists for every unstable loop
                        // (Nyquist): its gain margin is measured, under 0 dB. With two
                        // (velocity form, morse-like) less gain can be what fails.
                        let one_integrator = form == LoopForm::Effort && name != "morse-like";
                        assert!(
                            (m.gm_db < 0.0 || (!one_integrator && m.gm_db <= 0.0))
                                && m.pm_deg <= 0.0,
                            "{name} {form:?} {gains:?}: unstable with {m:?}"
                        );
                        past_minus_180 += usize::from(m.pm_deg < 0.0 && m.pm_deg.is_finite());
                    }
                }
            }
        }
    }
    assert!(unstable >= 20 && unstable < loops, "{unstable} of {loops}");
    // Most are unstable at their crossover, with a phase measured past −180°.
    assert!(
        2 * past_minus_180 > unstable,
        "{past_minus_180} of {unstable}"
    );
}
