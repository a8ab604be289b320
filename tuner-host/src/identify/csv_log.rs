//! The CSV log of SPEC §7: a header row naming `t`, `command_linear`, `command_angular`,
//! `measured_linear`, `measured_angular` in any order (other columns ignored, so the
//! tuner's own `step_*.csv` are logs too); `t` in s, strictly increasing.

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

/// Reads the CSV log at `path`.
///
/// # Errors
/// The file cannot be read, lacks a column (named), holds a value that is not a finite
/// number or a time that does not increase (with its line number).
pub fn read(path: &Path) -> Result<RawLog, IdentifyError> {
    let in_file = |e: IdentifyError| e.in_file(path);
    let mut reader = csv::ReaderBuilder::new()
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
        *slot = headers.iter().position(|h| h == name).ok_or_else(|| {
            in_file(IdentifyError::new(format!(
                "no column `{name}` (the header has: {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            )))
        })?;
    }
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
        if let Some(p) = previous_t {
            if t <= p {
                return Err(in_file(IdentifyError::new(format!(
                    "line {line}: t = {t} does not increase (the line before has t = {p})"
                ))));
            }
        }
        previous_t = Some(t);
        raw.commands.push(Timed {
            t_s: t,
            value: Twist::new(cl, ca),
        });
        raw.measurements.push(Timed {
            t_s: t,
            value: Twist::new(ml, ma),
        });
    }
    Ok(raw)
}
