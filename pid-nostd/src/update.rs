//! The state of a controller and its update, written once over [`Arith`]: [`Pid`] runs it
//! on one scalar, [`PidLanes`](crate::PidLanes) on `L` controllers' `f32` lanes at once.
//!
//! On a scalar every condition is a `bool` and every select an `if`, so [`Pid::update`] is
//! the plain scalar code; on lanes a condition holds per lane and a lane whose result is
//! not committed (non-finite input or result) keeps its whole state, as a scalar
//! controller that returned early does.
//!
//! [`Pid`]: crate::Pid
//! [`Pid::update`]: crate::Pid::update

use crate::arith::Arith;
use crate::coefficients::{Coefficients, Windup};
use crate::DerivativeOn;

/// Everything one controller (or `L`, on lanes) keeps from sample to sample, with its
/// coefficients. `repr(C)`, field order on purpose: see [`Coefficients`].
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub(crate) struct State<A: Arith> {
    pub(crate) c: Coefficients<A>,
    /// The I term for the next update, in the wide accumulator of fixed point (see
    /// [`Scalar::Accumulator`](crate::Scalar::Accumulator)): steps under one LSB of `T`
    /// add up instead of being lost.
    pub(crate) integral: A::Acc,
    /// The filtered D term of the last update.
    pub(crate) derivative: A,
    /// `b·r − y` at the last update: P telemetry and bumpless `kp` changes.
    pub(crate) proportional_input: A,
    /// The signal the D term differentiates, at the last update.
    pub(crate) previous_d_input: A,
    /// The I term that entered the last output (telemetry).
    pub(crate) integral_used: A,
    pub(crate) feed_forward_term: A,
    pub(crate) last_output: A,
    pub(crate) has_previous: A::Mask,
    pub(crate) saturated: A::Mask,
}

impl<A: Arith> State<A> {
    /// A controller at rest on coefficients `c`.
    pub(crate) fn new(c: Coefficients<A>) -> Self {
        let mut state = Self {
            c,
            integral: A::ZERO.to_acc(),
            integral_used: A::ZERO,
            derivative: A::ZERO,
            previous_d_input: A::ZERO,
            proportional_input: A::ZERO,
            feed_forward_term: A::ZERO,
            last_output: A::ZERO,
            has_previous: A::NONE,
            saturated: A::NONE,
        };
        state.reset();
        state
    }

    /// See [`Pid::update`](crate::Pid::update).
    #[inline(always)]
    pub(crate) fn update(&mut self, setpoint: A, measurement: A) -> A {
        let finite_inputs = A::and_then(setpoint.finite_mask(), || measurement.finite_mask());
        if !A::any(finite_inputs) {
            return self.last_output;
        }
        let c = &self.c;
        let error = setpoint.minus(measurement);
        let proportional_input = c.setpoint_weight.times(setpoint).minus(measurement);
        let p = c.kp.times(proportional_input);
        let (derivative, d_input) = self.derivative_step(setpoint, measurement);
        let ff = c.feed_forward.times(setpoint);
        // The integral is added last and everything that does not depend on it is computed
        // beside it: the chain from one sample's integral to the next is what bounds the
        // speed of a loop of updates.
        let rest = p.plus(derivative).plus(ff);
        let integral_term = A::from_acc(self.integral);
        let unlimited = rest.plus(integral_term);
        let (lo, hi) = self.output_bounds();
        let output = unlimited.limited(lo, hi);

        let step = A::acc_mul(c.bi, error);
        let zero = A::ZERO.to_acc();
        let integral = match c.windup {
            Windup::None => A::acc_add(self.integral, step),
            Windup::Conditional => {
                // Freeze only the steps that push further into the limit that is active.
                let pushes_up = A::and_then(unlimited.gt_mask(hi), || A::acc_gt(step, zero));
                let pushes = A::or_else(pushes_up, || {
                    A::and_then(unlimited.lt_mask(lo), || A::acc_lt(step, zero))
                });
                A::acc_select_with(pushes, || self.integral, || A::acc_add(self.integral, step))
            }
            // `u − v` is taken in the integral's own terms, `clamp(I, lo − rest, hi − rest) − I`
            // (equal in exact arithmetic), so the integral does not wait for the output.
            // Without integral action (ki = 0) there is nothing to wind up, and tracking
            // would only leave a P or PD controller with a lasting bias: no tracking then.
            Windup::BackCalculation => A::acc_select_with(
                A::acc_ne(c.bi, zero),
                || {
                    let tracked = integral_term.limited(lo.minus(rest), hi.minus(rest));
                    let excess = tracked.minus(integral_term);
                    A::acc_add(
                        A::acc_add(self.integral, step),
                        c.tracking_gain.mul_acc(excess),
                    )
                },
                || self.integral,
            ),
        };
        let integral = clamp_acc::<A>(integral, c.integral_min, c.integral_max);

        let ok = A::and_then(finite_inputs, || {
            A::and_then(unlimited.finite_mask(), || {
                A::and_then(derivative.finite_mask(), || {
                    A::from_acc(integral).finite_mask()
                })
            })
        });
        let saturated = output.ne_mask(unlimited);
        if A::all(ok) {
            self.integral_used = integral_term;
            self.integral = integral;
            self.derivative = derivative;
            self.previous_d_input = d_input;
            self.has_previous = A::ALL;
            self.proportional_input = proportional_input;
            self.feed_forward_term = ff;
            self.saturated = saturated;
            self.last_output = output;
            return output;
        }
        if !A::any(ok) {
            return self.last_output;
        }
        // Some lanes only (never on a scalar: all or nothing, above): the others keep their
        // state.
        let keep = |new: A, old: A| A::select_with(ok, || new, || old);
        self.integral_used = keep(integral_term, self.integral_used);
        self.integral = A::acc_select_with(ok, || integral, || self.integral);
        self.derivative = keep(derivative, self.derivative);
        self.previous_d_input = keep(d_input, self.previous_d_input);
        self.has_previous = A::or_else(self.has_previous, || ok);
        self.proportional_input = keep(proportional_input, self.proportional_input);
        self.feed_forward_term = keep(ff, self.feed_forward_term);
        self.saturated = A::mask_select(ok, saturated, self.saturated);
        self.last_output = keep(output, self.last_output);
        self.last_output
    }

    /// The filtered D term for this sample and the signal it differentiates.
    #[inline(always)]
    pub(crate) fn derivative_step(&self, setpoint: A, measurement: A) -> (A, A) {
        let c = &self.c;
        let d_input = match c.derivative_on {
            DerivativeOn::Measurement => measurement.negated(),
            DerivativeOn::Error => setpoint.minus(measurement),
        };
        let derivative = A::select_with(
            self.has_previous,
            || {
                c.ad.times(self.derivative)
                    .plus(c.bd.times(d_input.minus(self.previous_d_input)))
            },
            || A::ZERO,
        );
        (derivative, d_input)
    }

    /// The range this sample's output may take: the output limits and, if configured,
    /// the slew limit around the last output. The last output is inside the limits, so the
    /// two ranges overlap and one clamp to their intersection equals the two clamps in turn.
    #[inline(always)]
    fn output_bounds(&self) -> (A, A) {
        let c = &self.c;
        if c.rate_limited {
            (
                c.output_min.lane_max(self.last_output.minus(c.max_step)),
                c.output_max.lane_min(self.last_output.plus(c.max_step)),
            )
        } else {
            (c.output_min, c.output_max)
        }
    }

    /// See [`Pid::reset`](crate::Pid::reset).
    pub(crate) fn reset(&mut self) {
        let c = &self.c;
        let integral = A::ZERO.limited(c.integral_min, c.integral_max);
        self.integral = integral.to_acc();
        self.integral_used = integral;
        self.derivative = A::ZERO;
        self.previous_d_input = A::ZERO;
        self.proportional_input = A::ZERO;
        self.feed_forward_term = A::ZERO;
        self.last_output = A::ZERO.limited(c.output_min, c.output_max);
        self.has_previous = A::NONE;
        self.saturated = A::NONE;
    }
}

/// `value` limited to `[lo, hi]` in the accumulator type, with
/// [`Scalar::clamp_to`](crate::Scalar::clamp_to)'s rules (never panics; NaN stays NaN, so
/// the finiteness check that follows catches it).
#[inline(always)]
pub(crate) fn clamp_acc<A: Arith>(value: A::Acc, lo: A, hi: A) -> A::Acc {
    let (lo, hi) = (lo.to_acc(), hi.to_acc());
    let raised = A::acc_select_with(A::acc_gt(lo, value), || lo, || value);
    A::acc_select_with(A::acc_lt(hi, raised), || hi, || raised)
}
