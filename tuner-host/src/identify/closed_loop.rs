//! `identify --closed-loop`: a log taken under a controller, identified without the bias
//! the loop puts in an open-loop fit (the disturbance reaches the command through the
//! controller, so command and disturbance correlate).
//!
//! The two-stage method (Van den Hof & Schrama 1993): the setpoint is the one signal the
//! disturbance does not reach. Stage 1 fits the setpoint-to-command map of the closed
//! loop by least squares: a constant, [`TAPS`] direct taps and the setpoint through a bank
//! of low-pass filters ([`LAGS_S`]), a long memory in few parameters;
//! its fitted command `û` is the part of the command the setpoint explains. Stage 2 is the
//! usual output-error fit (`fopdt`/`sopdt`) with `û` as the command: what is left,
//! `G·S·d` for an input disturbance `d`, does not correlate with `û`, so the fit is
//! consistent. Chosen over instrumental variables because stage 2 is the open-loop fit
//! unchanged (its fractional dead time, segments, gates and intervals included), where IV
//! would need an instrument-aware version of each.

use super::resample::Timed;
use super::solve::solve_linear;
use super::IdentifyError;
use pid_nostd::Twist;

/// Direct taps of the setpoint-to-command fit: 0.4 s at 50 Hz (the dead time and the
/// controller's fast response).
pub const TAPS: usize = 20;

/// Time constants of the low-pass filters whose outputs (once and twice filtered) carry
/// the slow tail of the closed loop's response, s: a long memory in few parameters. A
/// pure impulse response of 150 taps on 120 s fit enough of the disturbance into `û` to
/// miss τ by 5.6 %; of 100 taps it cut the tail and missed by 8.3 %.
pub const LAGS_S: [f64; 6] = [0.1, 0.2, 0.4, 0.8, 1.6, 3.2];

/// The fewest rows `--closed-loop` fits: 12 s at 50 Hz.
pub const MIN_ROWS: usize = 600;

/// Ridge on the normal equations, relative to their mean diagonal: steps make the lagged
/// setpoints nearly collinear; the fitted values (all that is used) hardly move.
const RIDGE: f64 = 1e-6;

/// The commands replaced by their stage-1 fit from the setpoints (`setpoints[k]` the
/// setpoint at `commands[k]`'s row).
///
/// # Errors
/// Fewer than [`MIN_ROWS`] rows, or a setpoint that never changes (nothing to fit from).
pub fn first_stage(
    commands: &[Timed],
    setpoints: &[Twist<f64>],
) -> Result<Vec<Timed>, IdentifyError> {
    let n = commands.len().min(setpoints.len());
    if n < MIN_ROWS {
        return Err(IdentifyError::new(format!(
            "--closed-loop: {n} rows; the setpoint-to-command fit needs at least {MIN_ROWS} ({} s at 50 Hz)",
            MIN_ROWS / 50
        )));
    }
    let fit = |name: &str, u: Vec<f64>, r: Vec<f64>| -> Result<Vec<f64>, IdentifyError> {
        let first = r.first().copied().unwrap_or(0.0);
        if r.iter().all(|v| *v == first) {
            return Err(IdentifyError::new(format!(
                "--closed-loop: setpoint_{name} is {first} throughout: a constant setpoint excites nothing the disturbance does not; log setpoint steps"
            )));
        }
        fir_fit(&u, &r).ok_or_else(|| {
            IdentifyError::new(format!(
                "--closed-loop: the setpoint_{name}-to-command fit is singular"
            ))
        })
    };
    let linear = fit(
        "linear",
        commands.iter().take(n).map(|c| c.value.linear).collect(),
        setpoints.iter().take(n).map(|s| s.linear).collect(),
    )?;
    let angular = fit(
        "angular",
        commands.iter().take(n).map(|c| c.value.angular).collect(),
        setpoints.iter().take(n).map(|s| s.angular).collect(),
    )?;
    Ok(commands
        .iter()
        .zip(linear.into_iter().zip(angular))
        .map(|(c, (l, a))| Timed {
            t_s: c.t_s,
            value: Twist::new(l, a),
        })
        .collect())
}

/// The regressors of every sample: 1, `r[k−i]` for `i < TAPS` (`r` before the log held
/// at its first value), then `r` through each of [`LAGS_S`] once and twice (from steady
/// at the first value).
fn regressors(r: &[f64]) -> Vec<Vec<f64>> {
    let r0 = r.first().copied().unwrap_or(0.0);
    let mut filtered: Vec<[f64; 2]> = vec![[r0, r0]; LAGS_S.len()];
    let alphas: Vec<f64> = LAGS_S.iter().map(|t| (-0.02 / t).exp()).collect();
    (0..r.len())
        .map(|k| {
            let mut x = Vec::with_capacity(1 + TAPS + 2 * LAGS_S.len());
            x.push(1.0);
            x.extend((0..TAPS).map(|i| {
                k.checked_sub(i)
                    .and_then(|j| r.get(j))
                    .copied()
                    .unwrap_or(r0)
            }));
            let rk = r.get(k).copied().unwrap_or(r0);
            for (f, a) in filtered.iter_mut().zip(&alphas) {
                f[0] = a * f[0] + (1.0 - a) * rk;
                f[1] = a * f[1] + (1.0 - a) * f[0];
                x.extend(f.iter());
            }
            x
        })
        .collect()
}

/// The least-squares fit of `u` on [`regressors`] of `r`, its fitted values.
fn fir_fit(u: &[f64], r: &[f64]) -> Option<Vec<f64>> {
    let rows = regressors(r);
    let p = 1 + TAPS + 2 * LAGS_S.len();
    let mut a = vec![vec![0.0; p]; p];
    let mut b = vec![0.0; p];
    for (x, &uk) in rows.iter().zip(u) {
        for (i, xi) in x.iter().enumerate() {
            if let (Some(ai), Some(bi)) = (a.get_mut(i), b.get_mut(i)) {
                *bi += xi * uk;
                for (aij, xj) in ai.iter_mut().zip(x.iter()) {
                    *aij += xi * xj;
                }
            }
        }
    }
    let mean_diag = (0..p).filter_map(|i| a.get(i)?.get(i)).sum::<f64>() / p as f64;
    for (i, ai) in a.iter_mut().enumerate() {
        if let Some(d) = ai.get_mut(i) {
            *d += RIDGE * mean_diag;
        }
    }
    let h = solve_linear(a, b)?;
    Some(
        rows.iter()
            .map(|x| x.iter().zip(&h).map(|(x, h)| x * h).sum())
            .collect(),
    )
}
