//! `identify --closed-loop`: a log taken under a controller, identified without the bias
//! the loop puts in an open-loop fit (the disturbance reaches the command through the
//! controller, so command and disturbance correlate).
//!
//! The two-stage method (Van den Hof & Schrama 1993): the setpoint is the one signal the
//! disturbance does not reach. Stage 1 fits the setpoint-to-command map of the closed
//! loop, a finite impulse response of [`TAPS`] samples plus a constant, by least squares;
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

/// Taps of the setpoint-to-command impulse response: 2 s at 50 Hz, about four time
/// constants of a tuned loop. More taps fit more of the disturbance into `û` (a bias of
/// about taps/rows): 150 taps on 120 s missed τ by 5.6 %.
pub const TAPS: usize = 100;

/// Ridge on the normal equations, relative to their mean diagonal: steps make the lagged
/// setpoints nearly collinear; the fitted values (all that is used) hardly move.
const RIDGE: f64 = 1e-6;

/// The commands replaced by their stage-1 fit from the setpoints (`setpoints[k]` the
/// setpoint at `commands[k]`'s row).
///
/// # Errors
/// Fewer rows than 4 × [`TAPS`], or a setpoint that never changes (nothing to fit from).
pub fn first_stage(
    commands: &[Timed],
    setpoints: &[Twist<f64>],
) -> Result<Vec<Timed>, IdentifyError> {
    let n = commands.len().min(setpoints.len());
    if n < 4 * TAPS {
        return Err(IdentifyError::new(format!(
            "--closed-loop: {n} rows; the setpoint-to-command fit needs at least {} ({} s at 50 Hz)",
            4 * TAPS,
            4 * TAPS / 50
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

/// The least-squares fit of `u[k] ≈ c + Σ_{i<TAPS} h_i · r[k−i]` (`r` before the log held
/// at its first value), its fitted values.
fn fir_fit(u: &[f64], r: &[f64]) -> Option<Vec<f64>> {
    let p = TAPS + 1;
    let r0 = r.first().copied().unwrap_or(0.0);
    let row = |k: usize| -> Vec<f64> {
        let mut x = Vec::with_capacity(p);
        x.push(1.0);
        x.extend((0..TAPS).map(|i| {
            k.checked_sub(i)
                .and_then(|j| r.get(j))
                .copied()
                .unwrap_or(r0)
        }));
        x
    };
    let mut a = vec![vec![0.0; p]; p];
    let mut b = vec![0.0; p];
    for (k, &uk) in u.iter().enumerate() {
        let x = row(k);
        for (i, xi) in x.iter().enumerate() {
            if let (Some(ai), Some(bi)) = (a.get_mut(i), b.get_mut(i)) {
                *bi += xi * uk;
                for (aij, xj) in ai.iter_mut().zip(&x) {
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
        (0..u.len())
            .map(|k| row(k).iter().zip(&h).map(|(x, h)| x * h).sum())
            .collect(),
    )
}
