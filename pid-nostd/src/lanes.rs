//! `L` controllers updated at once, lane by lane: the very same update code as [`Pid`]
//! (see `update.rs`), on `L` `f32` values side by side, which the compiler turns into vector
//! instructions. Each lane gives, bit for bit, what its own [`Pid<f32>`] gives for the same
//! inputs: every operation is `f32`'s on each lane, every branch a per-lane select.
//!
//! For hosts that evaluate many controllers (a tuner scoring a population); firmware runs
//! one [`Pid`].

use crate::arith::F32Lanes;
use crate::coefficients::Coefficients;
use crate::update::State;
use crate::{DualPid, Pid, Twist};

/// `L` [`Pid<f32>`] controllers that share their options (anti-windup kind, D on
/// measurement or error, slew limit on or off), updated together.
///
/// ```
/// use pid_nostd::{Gains, Pid, PidConfig, PidLanes};
///
/// let pid = |kp| Pid::new(PidConfig::new(Gains::new(kp, 1.0, 0.0), 0.02, -1.0, 1.0));
/// let mut alone = [pid(0.5)?, pid(2.0)?];
/// let mut lanes = PidLanes::from_lanes(&alone).ok_or("options differ")?;
/// let outputs = lanes.update([0.3, 0.3], [0.1, 0.2]);
/// assert_eq!(outputs, [alone[0].update(0.3, 0.1), alone[1].update(0.3, 0.2)]);
/// # Ok::<(), Box<dyn core::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct PidLanes<const L: usize> {
    state: State<F32Lanes<L>>,
}

impl<const L: usize> PidLanes<L> {
    /// The controllers `pids`, lane `i` being `pids[i]` in its current state; `None` if
    /// their options differ (those are one per group, not per lane).
    pub fn from_lanes(pids: &[Pid<f32>; L]) -> Option<Self> {
        let [first, rest @ ..] = pids.as_slice() else {
            return None;
        };
        let options = |p: &Pid<f32>| {
            (
                p.state.c.windup,
                p.state.c.derivative_on,
                p.state.c.rate_limited,
            )
        };
        if rest.iter().any(|p| options(p) != options(first)) {
            return None;
        }
        let lanes = |f: &dyn Fn(&State<f32>) -> f32| F32Lanes(pids.each_ref().map(|p| f(&p.state)));
        let flags = |f: &dyn Fn(&State<f32>) -> bool| {
            pids.each_ref()
                .map(|p| u32::from(f(&p.state)).wrapping_neg())
        };
        let c = &first.state.c;
        Some(Self {
            state: State {
                c: Coefficients {
                    bi: lanes(&|s| s.c.bi),
                    kp: lanes(&|s| s.c.kp),
                    ad: lanes(&|s| s.c.ad),
                    setpoint_weight: lanes(&|s| s.c.setpoint_weight),
                    feed_forward: lanes(&|s| s.c.feed_forward),
                    bd: lanes(&|s| s.c.bd),
                    output_min: lanes(&|s| s.c.output_min),
                    output_max: lanes(&|s| s.c.output_max),
                    integral_min: lanes(&|s| s.c.integral_min),
                    integral_max: lanes(&|s| s.c.integral_max),
                    max_step: lanes(&|s| s.c.max_step),
                    sample_time_s: lanes(&|s| s.c.sample_time_s),
                    derivative_filter_s: lanes(&|s| s.c.derivative_filter_s),
                    tracking_gain: lanes(&|s| s.c.tracking_gain),
                    windup: c.windup,
                    derivative_on: c.derivative_on,
                    rate_limited: c.rate_limited,
                },
                integral: lanes(&|s| s.integral),
                derivative: lanes(&|s| s.derivative),
                proportional_input: lanes(&|s| s.proportional_input),
                previous_d_input: lanes(&|s| s.previous_d_input),
                integral_used: lanes(&|s| s.integral_used),
                feed_forward_term: lanes(&|s| s.feed_forward_term),
                last_output: lanes(&|s| s.last_output),
                has_previous: flags(&|s| s.has_previous),
                saturated: flags(&|s| s.saturated),
            },
        })
    }

    /// [`Pid::update`] on every lane: lane `i` of the result is what controller `i` alone
    /// returns for `setpoints[i]` and `measurements[i]`.
    #[inline]
    pub fn update(&mut self, setpoints: [f32; L], measurements: [f32; L]) -> [f32; L] {
        self.state
            .update(F32Lanes(setpoints), F32Lanes(measurements))
            .0
    }

    /// [`Pid::reset`] on every lane.
    pub fn reset(&mut self) {
        self.state.reset();
    }

    /// [`Pid::last_output`] of every lane.
    pub fn last_outputs(&self) -> [f32; L] {
        self.state.last_output.0
    }

    /// [`Pid::integral`] of every lane: the integral term the next update starts from.
    pub fn integrals(&self) -> [f32; L] {
        self.state.integral.0
    }

    /// [`Terms::saturated`](crate::Terms::saturated) of every lane: the last output was
    /// limited.
    pub fn saturated(&self) -> [bool; L] {
        self.state.saturated.map(|m| m != 0)
    }
}

/// `L` [`DualPid<f32>`] controllers updated together: a [`PidLanes`] per channel.
#[derive(Clone, Copy, Debug)]
pub struct DualPidLanes<const L: usize> {
    /// The linear loops.
    pub linear: PidLanes<L>,
    /// The angular loops.
    pub angular: PidLanes<L>,
}

impl<const L: usize> DualPidLanes<L> {
    /// The controllers `pids` in their current state; `None` if the options of one
    /// channel differ between them (see [`PidLanes::from_lanes`]).
    pub fn from_lanes(pids: &[DualPid<f32>; L]) -> Option<Self> {
        Some(Self {
            linear: PidLanes::from_lanes(&pids.each_ref().map(|p| p.linear))?,
            angular: PidLanes::from_lanes(&pids.each_ref().map(|p| p.angular))?,
        })
    }

    /// [`DualPid::update`] on every lane.
    #[inline]
    pub fn update(
        &mut self,
        setpoints: Twist<[f32; L]>,
        measurements: Twist<[f32; L]>,
    ) -> Twist<[f32; L]> {
        Twist {
            linear: self.linear.update(setpoints.linear, measurements.linear),
            angular: self.angular.update(setpoints.angular, measurements.angular),
        }
    }

    /// [`DualPid::reset`] on every lane.
    pub fn reset(&mut self) {
        self.linear.reset();
        self.angular.reset();
    }
}
