//! The CSV log of SPEC §7: a header row naming `t`, `command_linear`, `command_angular`,
//! `measured_linear`, `measured_angular` in any order (other columns ignored, so the
//! tuner's own `step_*.csv` are logs too); `t` in s, strictly increasing.
//!
//! As people write them: other column names (`--columns t=time,...`), `,` `;` or tab
//! between cells (detected from the header row), a unit in brackets in a header cell
//! (`t [ms]`: applied to `t`; other columns' units are read past), `--time-unit`.

use super::log::RawLog;
use super::resample::Timed;
use super::IdentifyError;
use pid_nostd::Twist;
use std::path::Path;

/// The columns a log must have, in the order their values are used.
pub const COLUMNS: [&str; 5] = [
    "t",
    "command_linear",
    "command_angular",
    "measured_linear",
    "measured_angular",
];

/// The unit of `t`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
    /// Nanoseconds.
    Ns,
}

impl TimeUnit {
    /// Seconds per unit.
    pub fn seconds(self) -> f64 {
        match self {
            Self::S => 1.0,
            Self::Ms => 1e-3,
            Self::Us => 1e-6,
            Self::Ns => 1e-9,
        }
    }

    fn from_header(unit: &str) -> Option<Self> {
        match unit {
            "s" | "sec" => Some(Self::S),
            "ms" => Some(Self::Ms),
            "us" | "µs" | "μs" => Some(Self::Us),
            "ns" => Some(Self::Ns),
            _ => None,
        }
    }
}

/// How to read a CSV that is not in SPEC §7's own names and units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CsvOptions {
    /// `(name, column)`: the log's column for one of [`COLUMNS`].
    pub columns: Vec<(String, String)>,
    /// The unit of `t` when its header cell gives none.
    pub time_unit: Option<TimeUnit>,
    /// `--closed-loop`: read `setpoint_linear` and `setpoint_angular` and replace the
    /// commands by their fit from the setpoints ([`super::closed_loop`]).
    pub closed_loop: bool,
}

impl CsvOptions {
    /// Parses `--columns NAME=COL,...`.
    ///
    /// # Errors
    /// A pair without `=`, or a NAME that is not one of [`COLUMNS`].
    pub fn parse_columns(text: &str) -> Result<Vec<(String, String)>, String> {
        text.split(',')
            .map(|pair| {
                let (name, column) = pair
                    .split_once('=')
                    .ok_or_else(|| format!("--columns {text}: `{pair}` is not NAME=COLUMN"))?;
                let name = name.trim();
                if !COLUMNS.contains(&name) {
                    return Err(format!(
                        "--columns {text}: `{name}` is not one of {}",
                        COLUMNS.join(", ")
                    ));
                }
                Ok((name.to_string(), column.trim().to_string()))
            })
            .collect()
    }
}

/// A header cell's name and its bracketed unit: `t [ms]` is (`t`, `ms`).
fn name_and_unit(cell: &str) -> (&str, Option<&str>) {
    match cell.split_once('[') {
        Some((name, rest)) => (name.trim(), rest.strip_suffix(']').map(str::trim)),
        None => (cell.trim(), None),
    }
}

/// `,`, `;` or tab: whichever the header row has most of.
fn delimiter(path: &Path) -> u8 {
    let first = std::fs::read(path)
        .ok()
        .and_then(|b| b.split(|&c| c == b'\n').next().map(<[u8]>::to_vec))
        .unwrap_or_default();
    [b',', b';', b'\t']
        .into_iter()
        .max_by_key(|d| (first.iter().filter(|c| *c == d).count(), *d == b','))
        .unwrap_or(b',')
}

/// Reads the CSV log at `path` in SPEC §7's names and units.
///
/// # Errors
/// As [`read_with`].
pub fn read(path: &Path) -> Result<RawLog, IdentifyError> {
    read_with(path, &CsvOptions::default())
}

/// Reads the CSV log at `path`, its columns and time unit per `options`.
///
/// # Errors
/// The file cannot be read, lacks a column (named), holds a value that is not a finite
/// number or a time that does not increase (with its line number); a unit of `t` that is
/// not s, ms, us or ns, or that contradicts `--time-unit`.
pub fn read_with(path: &Path, options: &CsvOptions) -> Result<RawLog, IdentifyError> {
    let in_file = |e: IdentifyError| e.in_file(path);
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter(path))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_path(path)
        .map_err(|e| IdentifyError::new(format!("cannot read: {e}")).in_file(path))?;
    let headers = reader
        .headers()
        .map_err(|e| {
            in_file(IdentifyError::new(format!(
                "cannot read the header row: {e}"
            )))
        })?
        .clone();
    let mut index = [0_usize; 5];
    for (slot, name) in index.iter_mut().zip(COLUMNS) {
        let mapped = options.columns.iter().find(|(n, _)| n == name);
        let wanted = mapped.map_or(name, |(_, c)| c.as_str());
        *slot = headers
            .iter()
            .position(|h| h == wanted || name_and_unit(h).0 == wanted)
            .ok_or_else(|| {
                let via =
                    mapped.map_or_else(String::new, |_| format!(" (for `{name}`, --columns)"));
                in_file(IdentifyError::new(format!(
                    "no column `{wanted}`{via} (the header has: {})",
                    headers.iter().collect::<Vec<_>>().join(", ")
                )))
            })?;
    }
    let scale =
        time_scale(headers.get(index[0]).unwrap_or(""), options.time_unit).map_err(in_file)?;
    let setpoint_index = setpoint_columns(&headers, options.closed_loop).map_err(in_file)?;
    let mut setpoints: Vec<Twist<f64>> = Vec::new();
    let mut raw = RawLog::default();
    let mut previous_t: Option<f64> = None;
    for record in reader.records() {
        let record = record.map_err(|e| in_file(IdentifyError::new(e.to_string())))?;
        let line = record.position().map_or(0, |p| p.line());
        let mut values = [0.0_f64; 5];
        for ((value, &i), name) in values.iter_mut().zip(&index).zip(COLUMNS) {
            let text = record.get(i).unwrap_or("");
            *value = text
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    in_file(IdentifyError::new(format!(
                        "line {line}: `{name}` is {text:?}, not a finite number"
                    )))
                })?;
        }
        let [t, cl, ca, ml, ma] = values;
        let t = t * scale;
        if let Some(p) = previous_t {
            if t <= p {
                return Err(in_file(IdentifyError::new(format!(
                    "line {line}: t = {t} does not increase (the line before has t = {p})"
                ))));
            }
        }
        previous_t = Some(t);
        if let Some(columns) = setpoint_index {
            setpoints.push(setpoint_row(&record, columns, line).map_err(in_file)?);
        }
        raw.commands.push(Timed {
            t_s: t,
            value: Twist::new(cl, ca),
        });
        raw.measurements.push(Timed {
            t_s: t,
            value: Twist::new(ml, ma),
        });
    }
    if setpoint_index.is_some() {
        raw.commands =
            super::closed_loop::first_stage(&raw.commands, &setpoints).map_err(in_file)?;
    }
    Ok(raw)
}

/// The columns of `setpoint_linear` and `setpoint_angular`, with `--closed-loop` (and
/// `None` without: SPEC §7 ignores them).
fn setpoint_columns(
    headers: &csv::StringRecord,
    closed_loop: bool,
) -> Result<Option<[usize; 2]>, IdentifyError> {
    if !closed_loop {
        return Ok(None);
    }
    let mut out = [0_usize; 2];
    for (slot, name) in out.iter_mut().zip(["setpoint_linear", "setpoint_angular"]) {
        *slot = headers
            .iter()
            .position(|h| h == name || name_and_unit(h).0 == name)
            .ok_or_else(|| {
                IdentifyError::new(format!(
                    "--closed-loop: no column `{name}` (the header has: {})",
                    headers.iter().collect::<Vec<_>>().join(", ")
                ))
            })?;
    }
    Ok(Some(out))
}

fn setpoint_row(
    record: &csv::StringRecord,
    columns: [usize; 2],
    line: u64,
) -> Result<Twist<f64>, IdentifyError> {
    let value = |i: usize, name: &str| {
        let text = record.get(i).unwrap_or("");
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                IdentifyError::new(format!(
                    "line {line}: `{name}` is {text:?}, not a finite number"
                ))
            })
    };
    let [linear, angular] = columns;
    Ok(Twist::new(
        value(linear, "setpoint_linear")?,
        value(angular, "setpoint_angular")?,
    ))
}

/// Seconds per unit of `t`: its header cell's bracketed unit, else `--time-unit`, else s.
fn time_scale(cell: &str, option: Option<TimeUnit>) -> Result<f64, IdentifyError> {
    let Some(unit) = name_and_unit(cell).1 else {
        return Ok(option.map_or(1.0, TimeUnit::seconds));
    };
    let from_header = TimeUnit::from_header(unit).ok_or_else(|| {
        IdentifyError::new(format!(
            "the time column `{cell}` has the unit `{unit}`; s, ms, us or ns are read"
        ))
    })?;
    match option {
        Some(o) if o != from_header => Err(IdentifyError::new(format!(
            "the time column `{cell}` says `{unit}`, --time-unit says {o:?}; drop one"
        ))),
        _ => Ok(from_header.seconds()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn semicolons_units_in_brackets_and_mapped_columns_read() {
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("log.csv");
        let rows: String = (0..5)
            .map(|k| format!("{};{};0.5;{};0\n", k * 20, k % 2, 0.1 * f64::from(k)))
            .collect();
        std::fs::write(
            &path,
            format!("time [ms];cmd_lin;command_angular [rad/s];v [m/s];measured_angular\n{rows}"),
        )
        .expect("write");
        let options = CsvOptions {
            columns: CsvOptions::parse_columns("t=time,command_linear=cmd_lin,measured_linear=v")
                .expect("columns"),
            time_unit: None,
            closed_loop: false,
        };
        let raw = read_with(&path, &options).expect("reads");
        assert_eq!(raw.commands.len(), 5);
        let t: Vec<f64> = raw.commands.iter().map(|c| c.t_s).collect();
        assert!((t[4] - 0.08).abs() < 1e-12, "{t:?}");
        assert_eq!(raw.commands[1].value.linear, 1.0);
        assert!((raw.measurements[3].value.linear - 0.3).abs() < 1e-12);
        let tab = dir.path().join("tab.csv");
        std::fs::write(&tab, "t\tcommand_linear\tcommand_angular\tmeasured_linear\tmeasured_angular\n0\t1\t0\t0\t0\n5\t1\t0\t0\t0\n").expect("write");
        let ns = CsvOptions {
            time_unit: Some(TimeUnit::Ns),
            ..CsvOptions::default()
        };
        let raw = read_with(&tab, &ns).expect("reads");
        assert!((raw.commands[1].t_s - 5e-9).abs() < 1e-20);
        let contradicted = CsvOptions {
            time_unit: Some(TimeUnit::S),
            ..options
        };
        let err = read_with(&path, &contradicted).expect_err("refused");
        assert!(err.message.contains("--time-unit"), "{err}");
        assert!(CsvOptions::parse_columns("speed=v").is_err());
    }
}
