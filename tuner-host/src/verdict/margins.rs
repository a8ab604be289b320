//! The margins part of the verdict: a warning for a loop closer to instability than the
//! usual guidelines (Ms over its bound, GM under 6 dB, PM under 30°), and "do not flash"
//! for an unstable linear loop. The figures themselves are [`crate::margins`]'.

use super::Verdict;
use crate::genome::Channel;
use crate::margins::{self, PlantResponse};
use pid_nostd::DualPidConfig;
use plant_model::AnyPlant;

/// The Ms a result may have before it is a warning (`--max-ms` sets it): 2 is the usual
/// upper bound (SIMC aims at 1.6–1.7).
pub const DEFAULT_MAX_MS: f32 = 2.0;
/// The smallest gain margin, dB, that is not a warning.
pub const MIN_GM_DB: f32 = 6.0;
/// The smallest phase margin, degrees, that is not a warning.
pub const MIN_PM_DEG: f32 = 30.0;
/// The bound the verdict's `try:` suggests.
pub const SUGGESTED_MAX_MS: f32 = 1.6;

/// Adds the margins of `config` on `plant` to `verdict`: the `margins` lines, a warning
/// per poor figure, and a "do not flash" reason per unstable channel. Their warnings go
/// first: they are what decides whether the gains may be flashed at all.
pub fn judge(verdict: &mut Verdict, plant: &AnyPlant, config: &DualPidConfig<f32>, max_ms: f32) {
    let response = match PlantResponse::new(plant) {
        Ok(r) => r,
        Err(e) => {
            verdict.notes.push(format!("no margins: {e}"));
            return;
        }
    };
    let m = response.margins(config, margins::preset_form(plant));
    let mut warnings = Vec::new();
    for (channel, c) in [(Channel::Linear, m.linear), (Channel::Angular, m.angular)] {
        verdict.robustness.push(c.line(channel));
        let name = channel.name();
        if !c.stable {
            let reason = format!(
                "the {name} loop is unstable (its linear model about the operating point: gain margin {:.1} dB, phase margin {:.0}°)",
                c.gm_db, c.pm_deg
            );
            warnings.push(reason.clone());
            verdict.do_not_flash.push(reason);
            continue;
        }
        if c.ms > max_ms {
            // Robust stability: a plant off its model by a factor (1 + Δ) keeps the loop
            // stable while |Δ| < 1/|T| at every frequency, so 1/Mt is the smallest
            // relative error, at the worst frequency, that can make it unstable (1/Ms is
            // the distance of L from −1, an error of the loop's value, not of the plant's).
            warnings.push(format!(
                "{name} loop: Ms {:.2} > {max_ms} (the sensitivity peak: some disturbances are amplified {:.2}×; with Mt {:.2}, a plant {:.0} % off its model at the worst frequency can make the loop unstable)",
                c.ms,
                c.ms,
                c.mt,
                100.0 / c.mt
            ));
        }
        if c.gm_db < MIN_GM_DB {
            warnings.push(format!(
                "{name} loop: gain margin {:.1} dB < {MIN_GM_DB} dB (a loop gain {:.2}× higher oscillates at {:.1} rad/s)",
                c.gm_db,
                10f32.powf(c.gm_db / 20.0),
                c.gm_rad_s
            ));
        }
        if c.pm_deg < MIN_PM_DEG {
            warnings.push(format!(
                "{name} loop: phase margin {:.0}° < {MIN_PM_DEG}° (delay margin {:.3} s)",
                c.pm_deg, c.delay_margin_s
            ));
        }
    }
    warnings.append(&mut verdict.warnings);
    verdict.warnings = warnings;
}

/// `evaluate`'s verdict: `Some("verdict: do not flash: ...")` when a channel's loop of
/// `config` on `plant` is unstable (the figures a tuning run warns of, and a doubtful
/// verdict, stay the tuning run's: `evaluate` prints them as its `margins` lines only).
/// `retune` is the tuning command its `try:` suggests.
#[must_use]
pub fn unstable_verdict(
    plant: &AnyPlant,
    config: &DualPidConfig<f32>,
    retune: &str,
) -> Option<String> {
    let mut verdict = Verdict::default();
    judge(&mut verdict, plant, config, f32::INFINITY);
    (!verdict.do_not_flash.is_empty()).then(|| verdict.line(retune))
}

/// The command a poor verdict's `try:` suggests, ready to paste: `retune` searched by
/// ep-plus (the paper's EP, run without `--algorithm`, has no pairing that a bound can
/// steer: its verdict under `--max-ms` stays poor) under `--max-ms 1.6`, or, if it had a
/// bound already, under one 0.2 lower (not below 1.2, where the gains get sluggish).
fn retry(retune: &str) -> String {
    let mut words: Vec<String> = retune.split(' ').map(str::to_string).collect();
    let algorithm = words.iter().position(|w| w == "--algorithm");
    match algorithm.and_then(|i| words.get_mut(i + 1)) {
        Some(a) if a == "ep" => *a = "ep-plus".to_string(),
        Some(_) => {}
        None => words.extend(["--algorithm".to_string(), "ep-plus".to_string()]),
    }
    let bound = words.iter().position(|w| w == "--max-ms");
    match bound.and_then(|i| words.get_mut(i + 1)) {
        Some(x) => {
            let lower = x
                .parse::<f32>()
                .map_or(SUGGESTED_MAX_MS, |v| (v - 0.2).max(1.2));
            *x = format!("{lower:.1}");
        }
        None => words.extend(["--max-ms".to_string(), SUGGESTED_MAX_MS.to_string()]),
    }
    words.join(" ")
}

impl Verdict {
    /// Appends the `verdict: ` line for the run `retune` to [`Verdict::robustness`] and
    /// returns it.
    pub fn conclude(&mut self, retune: &str) -> String {
        let line = self.line(retune);
        self.robustness.push(line.clone());
        line
    }

    /// The verdict's last stdout line: `verdict: ok`, `verdict: doubtful: <first
    /// warning>; try: <command>` or `verdict: do not flash: <reason>; try: <command>`.
    /// `retune` is the command line of the run (the `try:` is it as `retry` changes it,
    /// or the SIMC rule's command when that is what did better).
    pub fn line(&self, retune: &str) -> String {
        let try_command = |first: &str| {
            if first.starts_with("AE (linear + angular)") && !self.baseline_command.is_empty() {
                self.baseline_command.clone()
            } else {
                retry(retune)
            }
        };
        if let Some(reason) = self.do_not_flash.first() {
            return format!(
                "verdict: do not flash: {reason}; try: {}",
                try_command(reason)
            );
        }
        match self.warnings.first() {
            Some(w) => format!("verdict: doubtful: {w}; try: {}", try_command(w)),
            None => "verdict: ok".to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pid_nostd::Gains;
    use plant_model::controller_setup::textbook_loop;
    use plant_model::{Fopdt, FopdtParams};

    fn verdict_of(kp: f32, dead_time_s: f32) -> Verdict {
        let p = FopdtParams {
            dead_time_s,
            ..FopdtParams::default()
        };
        let plant = AnyPlant::Fopdt(Fopdt::new(p, p).unwrap_or_else(|e| panic!("{e}")));
        let loop_ = textbook_loop(Gains::new(kp, 2.0 * kp, 0.0));
        let config = DualPidConfig {
            linear: loop_,
            angular: textbook_loop(Gains::new(1.0, 4.0, 0.0)),
        };
        let mut v = Verdict::default();
        judge(&mut v, &plant, &config, DEFAULT_MAX_MS);
        v
    }

    /// The plant error the Ms warning names is 1/Mt, the robust-stability bound on a
    /// relative plant error, not 1/Ms.
    #[test]
    fn the_ms_warning_names_the_plant_error_one_over_mt() {
        let (v, kp) = (4..40)
            .map(|i| i as f32 * 0.25)
            .map(|kp| (verdict_of(kp, 0.1), kp))
            .find(|(v, _)| {
                v.do_not_flash.is_empty()
                    && v.warnings.iter().any(|w| w.starts_with("linear loop: Ms "))
            })
            .unwrap_or_else(|| panic!("no stable loop past Ms 2"));
        let p = FopdtParams {
            dead_time_s: 0.1,
            ..FopdtParams::default()
        };
        let plant = AnyPlant::Fopdt(Fopdt::new(p, p).unwrap_or_else(|e| panic!("{e}")));
        let response = PlantResponse::new(&plant).unwrap_or_else(|e| panic!("{e}"));
        let m = response.channel_margins(
            Channel::Linear,
            &textbook_loop(Gains::new(kp, 2.0 * kp, 0.0)),
            margins::LoopForm::Effort,
        );
        assert!(m.ms > 2.0 && (m.mt - m.ms).abs() > 0.05, "{m:?}");
        let warning = v
            .warnings
            .iter()
            .find(|w| w.starts_with("linear loop: Ms "))
            .map_or("", String::as_str);
        assert!(
            warning.contains(&format!("a plant {:.0} % off", 100.0 / m.mt)),
            "{warning} ({m:?})"
        );
    }

    #[test]
    fn the_try_command_is_pasteable_and_moves_on() {
        // The paper's EP (the README's main job) is tried as ep-plus under the bound.
        assert_eq!(
            retry("tuner-host --experiment 3 --emit gains.rs"),
            "tuner-host --experiment 3 --emit gains.rs --algorithm ep-plus --max-ms 1.6"
        );
        assert_eq!(
            retry("tuner-host --algorithm ep --max-ms 1.6"),
            "tuner-host --algorithm ep-plus --max-ms 1.4"
        );
        assert_eq!(
            retry("tuner-host --algorithm ga --max-ms 1.3"),
            "tuner-host --algorithm ga --max-ms 1.2"
        );
        assert_eq!(
            retry("tuner-host --algorithm pso --max-ms 1.2"),
            "tuner-host --algorithm pso --max-ms 1.2"
        );
    }

    #[test]
    fn an_unstable_loop_is_do_not_flash_and_a_gentle_one_ok() {
        let mut v = verdict_of(8.0, 0.1);
        let line = v.conclude("tuner-host --plant fopdt");
        assert!(
            line.starts_with("verdict: do not flash: the linear loop is unstable")
                && line
                    .ends_with("; try: tuner-host --plant fopdt --algorithm ep-plus --max-ms 1.6"),
            "{line}"
        );
        assert!(v.robustness[0].contains(" ms=inf "), "{:?}", v.robustness);
        assert_eq!(v.robustness.last(), Some(&line));
        let mut v = verdict_of(1.0, 0.04);
        assert_eq!(v.conclude("tuner-host"), "verdict: ok", "{:?}", v.warnings);
        assert!(v.warnings.is_empty() && v.do_not_flash.is_empty());
    }
}
