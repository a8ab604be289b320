//! Closed-loop episodes: the controller and a plant run over a route, scored as they go.
//!
//! Order of operations, for each sample `k` (SPEC §4): read the measurement `y_k`
//! (`y_0 = 0` from rest, or the given initial measurement for a carry-over run), take the
//! setpoint `r_k`, score `e_k = r_k − y_k`, compute `u_k = controller.update(r_k, y_k)`,
//! then `y_{k+1} = plant.step(u_k)`. Values cross to the controller's scalar type with
//! [`Scalar::from_f32`] and back with [`Scalar::to_f32`].

use crate::metrics::{ChannelAccumulator, ChannelMetrics};
use crate::route::Shape;
use crate::{Plant, Route, SAMPLE_TIME_S};
use pid_nostd::{DualPid, Scalar, Twist};

/// A measurement beyond this magnitude (or a non-finite one) means the loop diverged.
pub const DIVERGENCE_LIMIT: f32 = 1.0e6;

/// The error every sample counts from the one where divergence appeared to the end of
/// the route. Finite, so metrics stay comparable (never NaN), and far above any real
/// error, so a diverged run loses to every run that did not, and an earlier divergence
/// loses to a later one.
pub const DIVERGED_ERROR: f32 = 1.0e6;

/// One sample of an episode, as an [`Observer`] sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time of the sample from the start of the episode, s (`k · 0.02`).
    pub t_s: f32,
    /// Setpoint `r_k`.
    pub setpoint: Twist<f32>,
    /// Measurement `y_k` (after divergence: `r_k + DIVERGED_ERROR`, as scored).
    pub measurement: Twist<f32>,
    /// Controller output `u_k` (0 after divergence: the plant is no longer run).
    pub command: Twist<f32>,
}

/// Receives every sample of an episode, e.g. to write a CSV row. Implemented for closures
/// `FnMut(&Sample)` and for `()`, which ignores them.
pub trait Observer {
    /// Called once per sample, in order.
    fn observe(&mut self, sample: &Sample);
}

impl<F: FnMut(&Sample)> Observer for F {
    fn observe(&mut self, sample: &Sample) {
        self(sample);
    }
}

impl Observer for () {
    #[inline]
    fn observe(&mut self, _sample: &Sample) {}
}

/// The result of one episode.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EpisodeReport {
    /// Scores of the linear channel.
    pub linear: ChannelMetrics,
    /// Scores of the angular channel.
    pub angular: ChannelMetrics,
    /// The measurement after the last step (`y_N`), where a carry-over run would start;
    /// after divergence, the last measurement that was still valid.
    pub final_measurement: Twist<f32>,
    /// A measurement became non-finite or exceeded [`DIVERGENCE_LIMIT`].
    pub diverged: bool,
}

/// One episode from rest: resets the controller and the plant, then runs the route.
pub fn run_episode<T: Scalar, P: Plant>(
    controller: &mut DualPid<T>,
    plant: &mut P,
    route: &Route,
) -> EpisodeReport {
    run_episode_observed(controller, plant, route, &mut ())
}

/// [`run_episode`], with every sample handed to `observer`.
pub fn run_episode_observed<T: Scalar, P: Plant, O: Observer + ?Sized>(
    controller: &mut DualPid<T>,
    plant: &mut P,
    route: &Route,
    observer: &mut O,
) -> EpisodeReport {
    plant.reset();
    run_episode_carry_over(controller, plant, route, Twist::new(0.0, 0.0), observer)
}

/// An episode that continues from the plant's current state: the controller is reset, the
/// plant is not, and `y_0 = initial_measurement` (pass the previous report's
/// [`final_measurement`](EpisodeReport::final_measurement)). This is the paper's MORSE
/// artefact: each individual's run started where the previous one left the robot.
pub fn run_episode_carry_over<T: Scalar, P: Plant, O: Observer + ?Sized>(
    controller: &mut DualPid<T>,
    plant: &mut P,
    route: &Route,
    initial_measurement: Twist<f32>,
    observer: &mut O,
) -> EpisodeReport {
    let [report] = lockstep(
        core::array::from_mut(controller),
        core::array::from_mut(plant),
        route,
        [initial_measurement],
        |_, sample| observer.observe(sample),
    );
    report
}

/// `L` episodes from rest in lockstep, lane `i` being `controllers[i]` on `plants[i]`:
/// each report is bit for bit the one [`run_episode`] gives for that pair alone (every
/// lane does exactly its own operations, in its own order), only faster, because the
/// lanes' independent chains of arithmetic interleave (see [`Plant::step_lanes`]).
pub fn run_episodes<T: Scalar, P: Plant, const L: usize>(
    controllers: &mut [DualPid<T>; L],
    plants: &mut [P; L],
    route: &Route,
) -> [EpisodeReport; L] {
    for plant in plants.iter_mut() {
        plant.reset();
    }
    lockstep(
        controllers,
        plants,
        route,
        [Twist::new(0.0, 0.0); L],
        |_, _| {},
    )
}

/// The scoring state of one lane.
struct Lane {
    linear: ChannelAccumulator,
    angular: ChannelAccumulator,
    y: Twist<f32>,
    last_valid: Twist<f32>,
    diverged: bool,
}

impl Lane {
    /// `y_k` checked for divergence, and the measurement it is scored as.
    #[inline]
    fn scored(&mut self, r: Twist<f32>) -> Twist<f32> {
        if !self.diverged {
            if valid(self.y) {
                self.last_valid = self.y;
            } else {
                self.diverged = true;
            }
        }
        if self.diverged {
            Twist::new(r.linear + DIVERGED_ERROR, r.angular + DIVERGED_ERROR)
        } else {
            self.y
        }
    }

    fn finish(mut self) -> EpisodeReport {
        self.linear.end_segment();
        self.angular.end_segment();
        if !self.diverged && valid(self.y) {
            self.last_valid = self.y;
        } else {
            self.diverged = true;
        }
        EpisodeReport {
            linear: self.linear.finish(),
            angular: self.angular.finish(),
            final_measurement: self.last_valid,
            diverged: self.diverged,
        }
    }
}

/// The episode runner: resets the controllers (not the plants), then runs the route from
/// `initial` on every lane. Lane `i`'s samples go to `observe(i, ..)`.
fn lockstep<T: Scalar, P: Plant, const L: usize>(
    controllers: &mut [DualPid<T>; L],
    plants: &mut [P; L],
    route: &Route,
    initial: [Twist<f32>; L],
    mut observe: impl FnMut(usize, &Sample),
) -> [EpisodeReport; L] {
    for controller in controllers.iter_mut() {
        controller.reset();
    }
    let mut lanes = initial.map(|y| Lane {
        linear: ChannelAccumulator::new(),
        angular: ChannelAccumulator::new(),
        y,
        last_valid: Twist::new(0.0, 0.0),
        diverged: false,
    });
    let mut current_segment = usize::MAX;
    let mut previous_setpoint = Twist::new(0.0, 0.0);
    let mut commands = [Twist::new(0.0, 0.0); L];
    let mut active = [false; L];
    let mut next = [Twist::new(0.0, 0.0); L];
    let mut scored = [Twist::new(0.0, 0.0); L];

    for (k, (segment, r)) in route.setpoints().enumerate() {
        for (lane, scored) in lanes.iter_mut().zip(&mut scored) {
            *scored = lane.scored(r);
        }

        if segment != current_segment {
            if let Some(previous) = route.segments().get(current_segment) {
                for lane in &mut lanes {
                    lane.linear.end_segment();
                    lane.angular.end_segment();
                }
                previous_setpoint = previous.setpoint();
            }
            if let Some(s) = route.segments().get(segment) {
                let samples = route.segment_samples(segment);
                let is_step = s.shape == Shape::Step;
                let step = |from: f32, to: f32| (is_step && from != to).then_some(from);
                let step_linear = step(previous_setpoint.linear, s.linear);
                let step_angular = step(previous_setpoint.angular, s.angular);
                for (lane, y) in lanes.iter_mut().zip(&scored) {
                    lane.linear
                        .begin_segment(segment, samples, step_linear, s.linear, y.linear);
                    lane.angular.begin_segment(
                        segment,
                        samples,
                        step_angular,
                        s.angular,
                        y.angular,
                    );
                }
            }
            current_segment = segment;
        }

        let rows = lanes.iter_mut().zip(controllers.iter_mut()).zip(&scored);
        let outs = commands.iter_mut().zip(&mut active);
        for (i, (((lane, controller), y), (command, on))) in rows.zip(outs).enumerate() {
            lane.linear.push(k, r.linear, y.linear);
            lane.angular.push(k, r.angular, y.angular);
            *command = if lane.diverged {
                Twist::new(0.0, 0.0)
            } else {
                let u = controller.update(to_scalar(r), to_scalar(lane.y));
                Twist::new(u.linear.to_f32(), u.angular.to_f32())
            };
            *on = !lane.diverged;
            observe(
                i,
                &Sample {
                    t_s: k as f32 * SAMPLE_TIME_S,
                    setpoint: r,
                    measurement: *y,
                    command: *command,
                },
            );
        }
        P::step_lanes(plants, &commands, &active, &mut next);
        for ((lane, &y), &on) in lanes.iter_mut().zip(&next).zip(&active) {
            if on {
                lane.y = y;
            }
        }
    }
    lanes.map(Lane::finish)
}

/// Finite and within [`DIVERGENCE_LIMIT`] on both channels.
#[inline]
fn valid(y: Twist<f32>) -> bool {
    libm::fabsf(y.linear) <= DIVERGENCE_LIMIT && libm::fabsf(y.angular) <= DIVERGENCE_LIMIT
}

#[inline]
fn to_scalar<T: Scalar>(x: Twist<f32>) -> Twist<T> {
    Twist::new(T::from_f32(x.linear), T::from_f32(x.angular))
}
