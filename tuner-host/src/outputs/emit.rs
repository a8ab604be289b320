//! The generated gains file: a Rust source of `const` items that firmware includes with
//! `include!` or `mod gains;`, and the strict reader `tuner-host evaluate` uses.
//!
//! The file only uses fully qualified paths (`::pid_nostd::...`, `::core::...`) and no
//! `use` lines, so it compiles wherever it is included. Float literals are Rust's shortest
//! round-trip form (`{:?}`), so parsing them gives back the exact `f32`s.
//!
//! A file tuned with `--scalar i16f16` holds `Gains<I16F16>` and `DualPidConfig<I16F16>`
//! (for a Cortex-M0 without FPU), every value written as
//! `::pid_nostd::fixed::types::I16F16::from_bits(<i32>)`: the bits of the value rounded to
//! `I16F16` exactly as the tuner's controller rounded it, so firmware and tuner run the
//! same constants. `SAMPLE_TIME_S` stays an `f32` in both forms: it is the period to run
//! the loop at, the one the plant was simulated with (0.02 s), while `CONFIG` holds its
//! `I16F16` rounding (`from_bits(1311)`, 0.020004272 s), which the controller's
//! coefficients are computed from, in the tuner too.
//!
//! The reader accepts exactly what [`render`] writes: it picks the values out, renders them
//! again and requires the result to equal the input byte for byte.
//!
//! A path ending in `.h` gets the same file as a C header for `pid-nostd-ffi` instead
//! ([`Form::C`], [`render_c`]): the same comment lines, then `static const` items.

mod c_header;
mod file;
mod parse;
mod render;

pub use c_header::{parse_c, render_c};
pub use file::{GainsFile, ParseError, Provenance};
pub use parse::parse;
pub use render::render;

use std::path::Path;

/// The two forms of a gains file, chosen by the file name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// Rust constants (`*.rs`), for `pid-nostd`.
    Rust,
    /// A C header (`*.h`), for `pid-nostd-ffi`; `f32` only.
    C,
}

impl Form {
    /// `C` for a path ending in `.h`, else `Rust`.
    pub fn of(path: &Path) -> Form {
        if path.extension().is_some_and(|e| e == "h") {
            Form::C
        } else {
            Form::Rust
        }
    }

    /// The form a gains file written to `path` takes: `*.rs` Rust, `*.h` C; any other
    /// name is refused (it would otherwise silently get one of the two).
    ///
    /// # Errors
    /// The one-line reason, naming `path`.
    pub fn for_output(path: &Path) -> Result<Form, String> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("rs") => Ok(Form::Rust),
            Some("h") => Ok(Form::C),
            _ => Err(format!(
                "{}: a gains file is named `*.rs` (Rust constants for pid-nostd) or `*.h` (a C header for pid-nostd-ffi)",
                path.display()
            )),
        }
    }

    /// The file's text in this form.
    pub fn render(self, file: &GainsFile) -> String {
        match self {
            Form::Rust => render(file),
            Form::C => render_c(file),
        }
    }

    /// Reads a file of this form, strictly.
    ///
    /// # Errors
    /// As [`parse`] and [`parse_c`].
    pub fn parse(self, text: &str) -> Result<GainsFile, ParseError> {
        match self {
            Form::Rust => parse(text),
            Form::C => parse_c(text),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::ScalarKind;
    use crate::genome::Fitness;
    use pid_nostd::fixed::types::I16F16;
    use pid_nostd::{AntiWindup, DerivativeOn, DualPidConfig, Gains, PidConfig, Scalar};

    fn sample() -> GainsFile {
        let mut linear = PidConfig::new(Gains::new(0.123, 1.5e-5, 0.0), 0.02, -1.0, 1.0);
        linear.derivative_filter_s = 0.04;
        linear.output_rate_limit = Some(5.0);
        let mut angular = PidConfig::new(Gains::new(0.3, 2.0, 1e-9), 0.02, -1.0, 1.0);
        angular.anti_windup = AntiWindup::BackCalculation {
            tracking_time_s: 0.25,
        };
        angular.derivative_on = DerivativeOn::Error;
        GainsFile {
            routes: Vec::new(),
            provenance: Provenance {
                command: "tuner-host --experiment 3 --emit gains.rs".into(),
                experiment: 3,
                algorithm: "ep mutation=scaled elitist=false carry-over=false".into(),
                seed: 42,
                generations: 100,
                population: 20,
            },
            plant: "husky".into(),
            plant_params: Vec::new(),
            scalar: ScalarKind::F32,
            ae_train: Fitness {
                linear: 0.031_234_5,
                angular: 1.0 / 3.0,
            },
            ae_test: Fitness {
                linear: 0.1,
                angular: 3.4e38,
            },
            config: DualPidConfig { linear, angular },
            ae_live: None,
            ae_live_robots: Vec::new(),
            warnings: vec!["linear velocity oscillates".into()],
            notes: Vec::new(),
            robustness: vec![
                "margins channel=linear gm_db=6.2 gm_rad_s=31.0 pm_deg=65.0 crossover_rad_s=9.5 ms=2.0 mt=1.1 delay_margin_s=0.12 bandwidth_rad_s=14.0".into(),
                "saturation channel=linear route=train peak_command=1.0 at_limit_percent=2.5".into(),
                "verdict: ok".into(),
            ],
        }
    }

    #[test]
    fn round_trips_every_field_exactly() {
        let file = sample();
        let text = render(&file);
        assert_eq!(parse(&text), Ok(file));
    }

    #[test]
    fn a_live_runs_robot_lines_round_trip_in_both_forms_and_come_in_pairs() {
        let mut file = sample();
        file.ae_live = Some((
            Fitness {
                linear: 0.025,
                angular: 0.0375,
            },
            Fitness {
                linear: 0.03125,
                angular: 0.125,
            },
        ));
        let text = render(&file);
        assert!(text.contains("// AE train live: linear=0.025 angular=0.0375\n"));
        assert!(text.contains("// AE test live: linear=0.03125 angular=0.125\n"));
        assert_eq!(parse(&text), Ok(file.clone()));
        assert_eq!(parse_c(&render_c(&file)), Ok(file));
        let one = text.replace("// AE test live: linear=0.03125 angular=0.125\n", "");
        assert!(parse(&one).is_err());
    }

    #[test]
    fn each_robots_live_ae_lines_round_trip_in_both_forms_in_pairs_in_order() {
        let mut file = sample();
        let ae = |linear, angular| Fitness { linear, angular };
        file.ae_live = Some((ae(0.5, 0.25), ae(0.75, 0.125)));
        file.ae_live_robots = vec![
            ("/r1".into(), ae(0.5, 0.25), ae(0.75, 0.125)),
            ("/a200_0000".into(), ae(0.25, 0.0625), ae(0.375, 0.03125)),
        ];
        let text = render(&file);
        let lines = [
            "// AE train live robot=/r1: linear=0.5 angular=0.25\n",
            "// AE test live robot=/r1: linear=0.75 angular=0.125\n",
            "// AE train live robot=/a200_0000: linear=0.25 angular=0.0625\n",
            "// AE test live robot=/a200_0000: linear=0.375 angular=0.03125\n",
        ];
        assert!(text.contains(&lines.concat()), "{text}");
        assert_eq!(parse(&text), Ok(file.clone()));
        assert_eq!(parse_c(&render_c(&file)), Ok(file));
        // A robot's train line without its test line is not a file the tuner wrote.
        assert!(parse(&text.replace(lines[1], "")).is_err());
    }

    #[test]
    fn the_c_header_round_trips_every_option_and_refuses_the_rust_form() {
        let file = sample();
        let text = render_c(&file);
        assert_eq!(parse_c(&text), Ok(file.clone()));
        assert!(text.contains("        .anti_windup = PID_ANTI_WINDUP_BACK_CALCULATION,\n"));
        assert!(text.contains("        .tracking_time_s = 0.25f,\n"));
        assert!(text.contains("        .output_rate_limit = 5.0f,\n"));
        assert!(text.contains("        .gains = {.kp = 0.3f, .ki = 2.0f, .kd = 1e-9f},\n"));
        assert!(parse_c(&render(&file)).is_err());
        assert!(parse(&text).is_err());
        // Same comment lines as gains.rs.
        let comments = |t: &str| t.lines().take_while(|l| l.starts_with("//")).count();
        assert_eq!(
            text.lines().take(comments(&text)).collect::<Vec<_>>(),
            render(&file)
                .lines()
                .take(comments(&text))
                .collect::<Vec<_>>()
        );
        assert_eq!(Form::of(std::path::Path::new("fw/gains.h")), Form::C);
        assert_eq!(Form::of(std::path::Path::new("gains.rs")), Form::Rust);
    }

    #[test]
    fn header_has_the_two_ae_lines_in_shortest_form() {
        let text = render(&sample());
        assert!(text.contains("\n// AE train: linear=0.0312345 angular=0.33333334\n"));
        assert!(text.contains("\n// AE test: linear=0.1 angular=3.4e38\n"));
        assert!(!text.contains("\nuse "));
    }

    /// `file` with every configuration value replaced by the `f32` of its `I16F16`
    /// rounding, except the sample times, which the file keeps as `SAMPLE_TIME_S`.
    fn rounded_to_i16f16(mut file: GainsFile) -> GainsFile {
        let q = |v: f32| <I16F16 as Scalar>::from_f32(v).to_num::<f32>();
        for c in [&mut file.config.linear, &mut file.config.angular] {
            let h = c.sample_time_s;
            *c = PidConfig {
                sample_time_s: h,
                ..c.map(q)
            };
        }
        file
    }

    #[test]
    fn i16f16_file_holds_the_bits_the_controller_runs_and_round_trips() {
        let file = GainsFile {
            scalar: ScalarKind::I16f16,
            ..sample()
        };
        let text = render(&file);
        let q16 = "::pid_nostd::fixed::types::I16F16";
        assert!(text.contains(&format!(
            "\npub const CONFIG: ::pid_nostd::DualPidConfig<{q16}> = "
        )));
        // 0.123 · 2^16 = 8060.9 → 8061; 1.5e-5 · 2^16 = 0.98 → 1 (the smallest step).
        assert!(text.contains(&format!(
            "\npub const LINEAR: ::pid_nostd::Gains<{q16}> = ::pid_nostd::Gains::new(\
             {q16}::from_bits(8061), {q16}::from_bits(1), {q16}::from_bits(0));\n"
        )));
        // The period to schedule at stays exact; the controller's own is its rounding.
        assert!(text.contains("\npub const SAMPLE_TIME_S: f32 = 0.02;\n"));
        assert!(text.contains(&format!("        sample_time_s: {q16}::from_bits(1311),\n")));
        assert!(text.contains(&format!("tracking_time_s: {q16}::from_bits(16384) }},\n")));
        assert!(text.contains(&format!(
            "output_rate_limit: ::core::option::Option::Some({q16}::from_bits(327680)),\n"
        )));
        assert!(!text.contains("f32>") && !text.contains("\nuse "));

        let parsed = parse(&text).expect("an emitted I16F16 file");
        assert_eq!(parsed, rounded_to_i16f16(file));
        assert_eq!(render(&parsed), text);
    }

    #[test]
    fn i16f16_rejects_bits_no_f32_rounds_to() {
        let file = GainsFile {
            scalar: ScalarKind::I16f16,
            ..sample()
        };
        // 2^24 + 1 (256.0000153) needs 25 significant bits: not an f32's rounding.
        let text = render(&file).replace("from_bits(8061)", "from_bits(16777217)");
        assert!(parse(&text).is_err());
        let text = render(&file).replace("from_bits(8061)", "from_bits(0.5)");
        assert!(parse(&text).expect_err("not an i32").0.contains("LINEAR"));
        // An f32 literal in an I16F16 file.
        let text = render(&file).replace("I16F16::from_bits(1311)", "0.02");
        assert!(parse(&text).is_err());
    }

    #[test]
    fn margins_saturation_verdict_warning_and_note_lines_follow_the_ae_lines_and_round_trip() {
        let file = GainsFile {
            warnings: vec!["one".into(), "two".into()],
            notes: vec!["a fact".into()],
            ..sample()
        };
        let text = render(&file);
        assert!(text.contains(
            "\n// AE test: linear=0.1 angular=3.4e38\n// margins channel=linear gm_db=6.2 gm_rad_s=31.0 pm_deg=65.0 crossover_rad_s=9.5 ms=2.0 mt=1.1 delay_margin_s=0.12 bandwidth_rad_s=14.0\n// saturation channel=linear route=train peak_command=1.0 at_limit_percent=2.5\n// verdict: ok\n// warning: one\n// warning: two\n// note: a fact\n"
        ));
        assert_eq!(parse(&text), Ok(file));
        // A line removed leaves a file that says less; a mangled one is rejected.
        assert!(parse(&text.replace("// warning: two\n", "")).is_ok_and(|f| f.warnings.len() == 1));
        assert!(parse(&text.replace("// warning: two\n", "// warning:two\n")).is_err());
    }

    #[test]
    fn plant_params_round_trip_in_both_forms_and_an_edited_word_is_refused() {
        let plant = plant_model::AnyPlant::preset("husky").expect("a preset");
        let file = GainsFile {
            plant_params: plant.to_words().to_vec(),
            ..sample()
        };
        for form in [Form::Rust, Form::C] {
            let text = form.render(&file);
            assert!(text.contains("mass_kg = 56.582"), "{text}");
            assert!(text.contains("substeps = "), "{text}");
            assert_eq!(form.parse(&text), Ok(file.clone()));
            // Each word is on its own line after the preset name; flip one bit of the first.
            let first = format!("{:#010x}", file.plant_params[0]);
            let edited = format!("{:#010x}", file.plant_params[0] ^ 1);
            assert!(form.parse(&text.replacen(&first, &edited, 1)).is_err());
        }
        // Without parameters, no PLANT_PARAMS at all (the bytes of files before it).
        assert!(!render(&sample()).contains("PLANT_PARAMS"));
        assert!(!render_c(&sample()).contains("PLANT_PARAMS"));
    }

    #[test]
    fn rejects_a_hand_edit_naming_the_first_line_that_differs() {
        let rendered = render(&sample());
        // The line of the edit, counted from 1 as an editor does (well past the first).
        let edited = 1 + rendered
            .lines()
            .position(|l| l.contains("0.123, "))
            .expect("the linear kp literal");
        assert!(edited > 5, "line {edited}");
        let text = rendered.replace("0.123, ", "0.1230, ");
        let err = parse(&text).expect_err("edited file");
        assert!(
            err.0
                .contains(&format!("(first difference at line {edited})")),
            "{err}"
        );
        // A line end changed (an editor's CRLF) or the last newline dropped: the line it
        // is on, said to be its end.
        let kp_line = rendered.lines().nth(edited - 1).expect("the edited line");
        let crlf = rendered.replace(&format!("{kp_line}\n"), &format!("{kp_line}\r\n"));
        let err = parse(&crlf).expect_err("CRLF line");
        assert!(
            err.0.contains(&format!(
                "(first difference at line {edited}: its line end;"
            )),
            "{err}"
        );
        let lines = rendered.lines().count();
        let err = parse(rendered.trim_end_matches('\n')).expect_err("no last newline");
        assert!(
            err.0
                .contains(&format!("(first difference at line {lines}: its line end;")),
            "{err}"
        );
        // A line added after the end: the first line the emitted file does not have.
        let err = parse(&format!("{rendered}// added by hand\n")).expect_err("appended");
        assert!(
            err.0
                .contains(&format!("(first difference at line {})", lines + 1)),
            "{err}"
        );
        assert!(parse("fn main() {}").is_err());
        let truncated: String = render(&sample())
            .lines()
            .take(12)
            .collect::<Vec<_>>()
            .join("\n");
        assert!(parse(&truncated).is_err());
    }
}
