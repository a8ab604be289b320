//! The gains file as a C header (`--emit gains.h`), for firmware that links
//! `pid-nostd-ffi`: the comment lines of `gains.rs` (provenance, AE, warnings) byte for
//! byte, then `static const` items of the library header's types:
//!
//! ```c
//! static const float GAINS_SAMPLE_TIME_S = 0.02f;
//! static const char GAINS_PLANT[] = "husky";
//! /* with --plant-config: the plant's parameters, as plant_model::AnyPlant::to_words */
//! static const uint32_t GAINS_PLANT_PARAMS[] = { 0x3fa66666u, /* linear.gain = 1.3 */ ... };
//! static const DualPidConfigF32 GAINS_CONFIG = { .linear = { .gains = {.kp = ...}, ... } };
//! ```
//!
//! Every field is written with its designated initialiser, the floats as Rust's shortest
//! round-trip decimal with an `f` suffix (a C compiler rounds it to the same `float`), the
//! enumerations by their `PID_*` names. The values are those of `pid_nostd_ffi`'s own
//! conversion from `PidConfig<f32>`, so the header holds what the library would be given.
//! The reader takes the values back and requires the rendered header to equal the input.
//! `f32` only: the C library runs `DualPid<f32>`.

use super::file::{GainsFile, ParseError};
use super::parse::{after, bad, comment_header, exactly, header_lines, number, plant_params};
use super::render;
use crate::evaluation::ScalarKind;
use pid_nostd::{DualPidConfig, PidConfig};
use pid_nostd_ffi::config::{
    PidConfigF32, PidGainsF32, PID_ANTI_WINDUP_BACK_CALCULATION, PID_ANTI_WINDUP_CONDITIONAL,
    PID_ANTI_WINDUP_NONE, PID_DERIVATIVE_ON_ERROR, PID_DERIVATIVE_ON_MEASUREMENT,
};
use std::fmt::Write as _;

const GUARD: &str = "EVOPID_GAINS_H";
const SAMPLE_TIME: &str = "static const float GAINS_SAMPLE_TIME_S = ";
const PLANT: &str = "static const char GAINS_PLANT[] = ";
const PLANT_PARAMS_OPEN: &str = "static const uint32_t GAINS_PLANT_PARAMS[] = {";

const ANTI_WINDUP: [(u32, &str); 3] = [
    (PID_ANTI_WINDUP_CONDITIONAL, "PID_ANTI_WINDUP_CONDITIONAL"),
    (
        PID_ANTI_WINDUP_BACK_CALCULATION,
        "PID_ANTI_WINDUP_BACK_CALCULATION",
    ),
    (PID_ANTI_WINDUP_NONE, "PID_ANTI_WINDUP_NONE"),
];
const DERIVATIVE_ON: [(u32, &str); 2] = [
    (
        PID_DERIVATIVE_ON_MEASUREMENT,
        "PID_DERIVATIVE_ON_MEASUREMENT",
    ),
    (PID_DERIVATIVE_ON_ERROR, "PID_DERIVATIVE_ON_ERROR"),
];

/// `v` as a C `float` literal.
fn float(v: f32) -> String {
    format!("{v:?}f")
}

fn name_of(table: &[(u32, &'static str)], value: u32) -> &'static str {
    table
        .iter()
        .find(|(v, _)| *v == value)
        .map_or("0xFFFFFFFFu", |(_, name)| name)
}

/// The `float` fields of one loop after its gains, in the header's order.
fn fields(c: &PidConfigF32) -> [(&'static str, String); 12] {
    [
        ("sample_time_s", float(c.sample_time_s)),
        ("output_min", float(c.output_min)),
        ("output_max", float(c.output_max)),
        ("integral_min", float(c.integral_min)),
        ("integral_max", float(c.integral_max)),
        ("anti_windup", name_of(&ANTI_WINDUP, c.anti_windup).into()),
        ("tracking_time_s", float(c.tracking_time_s)),
        (
            "derivative_on",
            name_of(&DERIVATIVE_ON, c.derivative_on).into(),
        ),
        ("derivative_filter_s", float(c.derivative_filter_s)),
        ("setpoint_weight", float(c.setpoint_weight)),
        ("feed_forward", float(c.feed_forward)),
        ("output_rate_limit", float(c.output_rate_limit)),
    ]
}

fn gains_line(g: &PidGainsF32) -> String {
    format!(
        "{{.kp = {}, .ki = {}, .kd = {}}}",
        float(g.kp),
        float(g.ki),
        float(g.kd)
    )
}

fn write_loop(out: &mut String, name: &str, config: &PidConfig<f32>) {
    let c = PidConfigF32::from(*config);
    let _ = writeln!(out, "    .{name} = {{");
    let _ = writeln!(out, "        .gains = {},", gains_line(&c.gains));
    for (field, value) in fields(&c) {
        let _ = writeln!(out, "        .{field} = {value},");
    }
    let _ = writeln!(out, "    }},");
}

/// The opening line of `GAINS_ROUTES` (`--routes`; see `Routes::to_words`).
const ROUTES_OPEN: &str = "static const uint32_t GAINS_ROUTES[] = {";

/// `GAINS_ROUTES` and its length, when the run had routes of the user's own.
fn write_routes(out: &mut String, file: &GainsFile) {
    if file.routes.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "/* The routes the gains were tuned (train) and tested on (--routes): the train route's\n   segment count, then per segment its duration (s), linear and angular setpoint as\n   float bits and its shape (0 step, 1 ramp). */"
    );
    let _ = writeln!(out, "{ROUTES_OPEN}");
    for (i, &word) in file.routes.iter().enumerate() {
        let comment = crate::routes::Routes::word_comment(&file.routes, i);
        let _ = writeln!(out, "    {word:#010x}u, /* {comment} */");
    }
    let _ = writeln!(out, "}};");
    let _ = writeln!(out, "#define GAINS_ROUTES_LEN {}u", file.routes.len());
}

/// The header's text. Deterministic: the same `GainsFile` gives the same bytes. Only for
/// an `f32` file (the caller refuses `--emit gains.h` with I16F16).
pub fn render_c(file: &GainsFile) -> String {
    let mut out = render::comment_header(file);
    let _ = writeln!(out, "#ifndef {GUARD}\n#define {GUARD}\n");
    let _ = writeln!(out, "#include \"pid_nostd.h\"\n");
    let _ = writeln!(
        out,
        "/* Sample time the gains were tuned for, in seconds. */"
    );
    let _ = writeln!(
        out,
        "{SAMPLE_TIME}{};",
        float(file.config.linear.sample_time_s)
    );
    let _ = writeln!(
        out,
        "/* The plant-model preset the gains were tuned against. */"
    );
    let _ = writeln!(out, "{PLANT}{:?};", file.plant);
    if !file.plant_params.is_empty() {
        let _ = writeln!(
            out,
            "/* The parameters of the plant the gains were tuned against (--plant-config), in the\n   order of plant_model::AnyPlant::word_names: a float as its bits. */"
        );
        let _ = writeln!(out, "{PLANT_PARAMS_OPEN}");
        for (i, &word) in file.plant_params.iter().enumerate() {
            let name = plant_model::AnyPlant::word_name_in(&file.plant, file.plant_params.len(), i);
            let _ = writeln!(
                out,
                "    {word:#010x}u, /* {} */",
                render::word_comment(name, word)
            );
        }
        let _ = writeln!(out, "}};");
        let _ = writeln!(
            out,
            "#define GAINS_PLANT_PARAMS_LEN {}u",
            file.plant_params.len()
        );
    }
    write_routes(&mut out, file);
    let _ = writeln!(
        out,
        "/* The whole controller setup the gains were tuned with: pass it to dual_pid_init(). */"
    );
    let _ = writeln!(out, "static const DualPidConfigF32 GAINS_CONFIG = {{");
    write_loop(&mut out, "linear", &file.config.linear);
    write_loop(&mut out, "angular", &file.config.angular);
    let _ = writeln!(out, "}};\n\n#endif /* {GUARD} */");
    out
}

/// A `float` literal (`<shortest>f`) back to its value.
fn float_value(s: &str, what: &str) -> Result<f32, ParseError> {
    let digits = s.strip_suffix('f').ok_or_else(|| {
        bad(format!(
            "{what}: expected a float literal `<v>f`, found `{s}`"
        ))
    })?;
    number(digits, what)
}

fn enum_value(table: &[(u32, &str)], s: &str, what: &str) -> Result<u32, ParseError> {
    table
        .iter()
        .find(|(_, name)| *name == s)
        .map(|(v, _)| *v)
        .ok_or_else(|| bad(format!("{what}: unknown `{s}`")))
}

/// The `.field = value,` lines of the `name` block of `GAINS_CONFIG`.
fn loop_block(text: &str, name: &str) -> Result<PidConfig<f32>, ParseError> {
    let open = format!("    .{name} = {{");
    let mut lines = text.lines().skip_while(|l| *l != open);
    if lines.next().is_none() {
        return Err(bad(format!("no `.{name}` block in GAINS_CONFIG")));
    }
    let zero = PidGainsF32 {
        kp: 0.0,
        ki: 0.0,
        kd: 0.0,
    };
    let mut c = pid_nostd_ffi::pid_config_new(zero, 0.0, 0.0, 0.0);
    for line in lines.take_while(|l| *l != "    },") {
        let (field, value) = line
            .trim()
            .strip_prefix('.')
            .and_then(|l| l.strip_suffix(','))
            .and_then(|l| l.split_once(" = "))
            .ok_or_else(|| {
                bad(format!(
                    "GAINS_CONFIG.{name}: unreadable line `{}`",
                    line.trim()
                ))
            })?;
        let what = format!("GAINS_CONFIG.{name}.{field}");
        let f = |v: &str| float_value(v, &what);
        match field {
            "gains" => {
                let inner = value
                    .strip_prefix("{.kp = ")
                    .and_then(|r| r.strip_suffix('}'))
                    .ok_or_else(|| {
                        bad(format!(
                            "{what}: expected `{{.kp = .., .ki = .., .kd = ..}}`"
                        ))
                    })?;
                let (kp, rest) = inner
                    .split_once(", .ki = ")
                    .ok_or_else(|| bad(format!("{what}: no ki")))?;
                let (ki, kd) = rest
                    .split_once(", .kd = ")
                    .ok_or_else(|| bad(format!("{what}: no kd")))?;
                c.gains = PidGainsF32 {
                    kp: f(kp)?,
                    ki: f(ki)?,
                    kd: f(kd)?,
                };
            }
            "sample_time_s" => c.sample_time_s = f(value)?,
            "output_min" => c.output_min = f(value)?,
            "output_max" => c.output_max = f(value)?,
            "integral_min" => c.integral_min = f(value)?,
            "integral_max" => c.integral_max = f(value)?,
            "anti_windup" => c.anti_windup = enum_value(&ANTI_WINDUP, value, &what)?,
            "tracking_time_s" => c.tracking_time_s = f(value)?,
            "derivative_on" => c.derivative_on = enum_value(&DERIVATIVE_ON, value, &what)?,
            "derivative_filter_s" => c.derivative_filter_s = f(value)?,
            "setpoint_weight" => c.setpoint_weight = f(value)?,
            "feed_forward" => c.feed_forward = f(value)?,
            "output_rate_limit" => c.output_rate_limit = f(value)?,
            other => return Err(bad(format!("GAINS_CONFIG.{name}: unknown field `{other}`"))),
        }
    }
    // Only unknown enumeration values fail here, and those were refused above.
    PidConfig::try_from(c).map_err(|_| bad(format!("GAINS_CONFIG.{name}: unreadable")))
}

/// Reads a header that [`render_c`] wrote, as strictly as [`super::parse`] reads
/// `gains.rs`.
///
/// # Errors
/// A one-line reason when `text` is anything else (including a hand-edited header).
pub fn parse_c(text: &str) -> Result<GainsFile, ParseError> {
    let (provenance, ae_train, ae_test) = comment_header(text)?;
    let plant = after(text, PLANT)?
        .strip_prefix('"')
        .and_then(|r| r.strip_suffix("\";"))
        .ok_or_else(|| bad("GAINS_PLANT: expected a string literal"))?
        .to_string();
    let file = GainsFile {
        provenance,
        plant_params: plant_params(text, PLANT_PARAMS_OPEN, "    ", "};")?,
        routes: plant_params(text, ROUTES_OPEN, "    ", "};")?,
        plant,
        scalar: ScalarKind::F32,
        ae_train,
        ae_test,
        config: DualPidConfig {
            linear: loop_block(text, "linear")?,
            angular: loop_block(text, "angular")?,
        },
        ae_live: super::parse::live_lines(text)?,
        ae_live_robots: super::parse::live_robot_lines(text)?,
        warnings: header_lines(text, "// warning: "),
        notes: header_lines(text, "// note: "),
        robustness: super::parse::robustness_lines(text),
    };
    exactly(text, &render_c(&file), file)
}
