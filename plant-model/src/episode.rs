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
use pid_nostd::{DualPid, DualPidLanes, Scalar, Twist};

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
    let [report] = lockstep::<[DualPid<T>; 1], [P; 1], FullScore, 1>(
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
    lockstep::<[DualPid<T>; L], [P; L], FullScore, L>(
        controllers,
        plants,
        route,
        [Twist::new(0.0, 0.0); L],
        |_, _| {},
    )
}

/// What a lane is scored by while it runs: every metric ([`FullScore`]). (The AE alone is
/// `lockstep_ae.rs`'s own loop, on the same samples in the same order.)
trait Score {
    /// The result of one lane.
    type Report;
    /// Whether [`begin_segment`](Score::begin_segment) and
    /// [`end_segment`](Score::end_segment) do anything (they are skipped if not).
    const SEGMENTS: bool;
    fn new() -> Self;
    /// A segment of `samples` samples starts (see `ChannelAccumulator::begin_segment`).
    fn begin_segment(
        &mut self,
        segment: usize,
        samples: usize,
        step_from: Twist<Option<f32>>,
        target: Twist<f32>,
        measurement: Twist<f32>,
    );
    /// Sample `k`: setpoint `r`, measurement `y` as scored.
    fn push(&mut self, k: usize, r: Twist<f32>, y: Twist<f32>);
    fn end_segment(&mut self);
    fn finish(self, final_measurement: Twist<f32>, diverged: bool) -> Self::Report;
}

/// Every metric of [`EpisodeReport`].
struct FullScore {
    linear: ChannelAccumulator,
    angular: ChannelAccumulator,
}

impl Score for FullScore {
    type Report = EpisodeReport;
    const SEGMENTS: bool = true;

    fn new() -> Self {
        Self {
            linear: ChannelAccumulator::new(),
            angular: ChannelAccumulator::new(),
        }
    }

    fn begin_segment(
        &mut self,
        segment: usize,
        samples: usize,
        step_from: Twist<Option<f32>>,
        target: Twist<f32>,
        y: Twist<f32>,
    ) {
        self.linear
            .begin_segment(segment, samples, step_from.linear, target.linear, y.linear);
        self.angular.begin_segment(
            segment,
            samples,
            step_from.angular,
            target.angular,
            y.angular,
        );
    }

    #[inline]
    fn push(&mut self, k: usize, r: Twist<f32>, y: Twist<f32>) {
        self.linear.push(k, r.linear, y.linear);
        self.angular.push(k, r.angular, y.angular);
    }

    fn end_segment(&mut self) {
        self.linear.end_segment();
        self.angular.end_segment();
    }

    fn finish(self, final_measurement: Twist<f32>, diverged: bool) -> EpisodeReport {
        EpisodeReport {
            linear: self.linear.finish(),
            angular: self.angular.finish(),
            final_measurement,
            diverged,
        }
    }
}

/// The scoring state of one lane.
struct Lane<S> {
    score: S,
    y: Twist<f32>,
    last_valid: Twist<f32>,
    diverged: bool,
}

impl<S: Score> Lane<S> {
    /// `y_k` checked for divergence, and the measurement it is scored as.
    #[inline(always)]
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

    fn finish(mut self) -> S::Report {
        self.score.end_segment();
        if !self.diverged && valid(self.y) {
            self.last_valid = self.y;
        } else {
            self.diverged = true;
        }
        self.score.finish(self.last_valid, self.diverged)
    }
}

/// The episode runner: resets the controllers (not the plants), then runs the route from
/// `initial` on every lane, scored by `S`. Lane `i`'s samples go to `observe(i, ..)`.
#[inline(always)]
fn lockstep<C: LaneControllers<L>, P: LanePlants<L>, S: Score, const L: usize>(
    controllers: &mut C,
    plants: &mut P,
    route: &Route,
    initial: [Twist<f32>; L],
    mut observe: impl FnMut(usize, &Sample),
) -> [S::Report; L] {
    controllers.reset();
    let mut lanes = initial.map(|y| Lane {
        score: S::new(),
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

        if S::SEGMENTS && segment != current_segment {
            if let Some(previous) = route.segments().get(current_segment) {
                for lane in &mut lanes {
                    lane.score.end_segment();
                }
                previous_setpoint = previous.setpoint();
            }
            if let Some(s) = route.segments().get(segment) {
                let samples = route.segment_samples(segment);
                let is_step = s.shape == Shape::Step;
                let step = |from: f32, to: f32| (is_step && from != to).then_some(from);
                let step_from = Twist::new(
                    step(previous_setpoint.linear, s.linear),
                    step(previous_setpoint.angular, s.angular),
                );
                for (lane, y) in lanes.iter_mut().zip(&scored) {
                    lane.score
                        .begin_segment(segment, samples, step_from, s.setpoint(), *y);
                }
            }
            current_segment = segment;
        }

        let mut measurements = [Twist::new(0.0, 0.0); L];
        for (((lane, y), on), m) in lanes
            .iter_mut()
            .zip(&scored)
            .zip(&mut active)
            .zip(&mut measurements)
        {
            lane.score.push(k, r, *y);
            *on = !lane.diverged;
            *m = lane.y;
        }
        controllers.update(r, &measurements, &active, &mut commands);
        for (i, (y, command)) in scored.iter().zip(&commands).enumerate() {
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
        plants.step_lanes(&commands, &active, &mut next);
        for ((lane, &y), &on) in lanes.iter_mut().zip(&next).zip(&active) {
            if on {
                lane.y = y;
            }
        }
    }
    lanes.map(Lane::finish)
}

/// The controllers of `L` lockstep lanes: `L` [`DualPid`]s updated one after the other,
/// or a [`DualPidLanes`] updating them all at once. Either way lane `i`'s command is what
/// its own controller alone would output.
pub trait LaneControllers<const L: usize> {
    /// [`DualPid::reset`] on every lane.
    fn reset(&mut self);

    /// One sample: `commands[i]` is lane `i`'s [`DualPid::update`] of `(setpoint,
    /// measurements[i])` where `active[i]`, and 0 where not (a diverged lane, whose
    /// controller state no longer matters: it is reset before its next episode).
    fn update(
        &mut self,
        setpoint: Twist<f32>,
        measurements: &[Twist<f32>; L],
        active: &[bool; L],
        commands: &mut [Twist<f32>; L],
    );

    /// [`update`](LaneControllers::update) with the lanes' values as a structure of arrays
    /// (one array per channel), as the AE runner keeps them: the same commands.
    #[inline(always)]
    fn update_lanes(
        &mut self,
        setpoint: Twist<f32>,
        measurements: &Twist<[f32; L]>,
        active: &[bool; L],
    ) -> Twist<[f32; L]> {
        let mut y = [Twist::new(0.0, 0.0); L];
        for (i, y) in y.iter_mut().enumerate() {
            let at = |lanes: &[f32; L]| lanes.get(i).copied().unwrap_or(0.0);
            *y = Twist::new(at(&measurements.linear), at(&measurements.angular));
        }
        let mut commands = [Twist::new(0.0, 0.0); L];
        self.update(setpoint, &y, active, &mut commands);
        Twist::new(commands.map(|u| u.linear), commands.map(|u| u.angular))
    }
}

impl<T: Scalar, const L: usize> LaneControllers<L> for [DualPid<T>; L] {
    fn reset(&mut self) {
        for controller in self.iter_mut() {
            controller.reset();
        }
    }

    #[inline]
    fn update(
        &mut self,
        r: Twist<f32>,
        measurements: &[Twist<f32>; L],
        active: &[bool; L],
        commands: &mut [Twist<f32>; L],
    ) {
        let lanes = self.iter_mut().zip(measurements).zip(active);
        for (((controller, y), &on), command) in lanes.zip(commands) {
            *command = if on {
                let u = controller.update(to_scalar(r), to_scalar(*y));
                Twist::new(u.linear.to_f32(), u.angular.to_f32())
            } else {
                Twist::new(0.0, 0.0)
            };
        }
    }
}

impl<const L: usize> LaneControllers<L> for DualPidLanes<L> {
    fn reset(&mut self) {
        DualPidLanes::reset(self);
    }

    #[inline(always)]
    fn update(
        &mut self,
        r: Twist<f32>,
        measurements: &[Twist<f32>; L],
        active: &[bool; L],
        commands: &mut [Twist<f32>; L],
    ) {
        let y = Twist::new(
            measurements.map(|y| y.linear),
            measurements.map(|y| y.angular),
        );
        let u = DualPidLanes::update(self, Twist::new([r.linear; L], [r.angular; L]), y);
        let lanes = commands.iter_mut().zip(active).zip(u.linear).zip(u.angular);
        for (((command, &on), linear), angular) in lanes {
            *command = if on {
                Twist::new(linear, angular)
            } else {
                Twist::new(0.0, 0.0)
            };
        }
    }

    #[inline(always)]
    fn update_lanes(
        &mut self,
        r: Twist<f32>,
        measurements: &Twist<[f32; L]>,
        active: &[bool; L],
    ) -> Twist<[f32; L]> {
        let mut u = DualPidLanes::update(
            self,
            Twist::new([r.linear; L], [r.angular; L]),
            *measurements,
        );
        for ((linear, angular), &on) in u.linear.iter_mut().zip(&mut u.angular).zip(active) {
            if !on {
                (*linear, *angular) = (0.0, 0.0);
            }
        }
        u
    }
}

/// The plants of `L` lockstep lanes: `L` [`Plant`]s stepped by [`Plant::step_lanes`], or a
/// structure of arrays holding all `L` (e.g. [`FopdtLanes`](crate::FopdtLanes)). Either
/// way lane `i`'s measurements are what its own plant alone gives.
pub trait LanePlants<const L: usize> {
    /// [`Plant::reset`] on every lane.
    fn reset_lanes(&mut self);

    /// One period: for each lane whose `active` is `true`, `out[i]` is lane `i`'s
    /// [`Plant::step`] of `commands[i]`; `out` is untouched on the other lanes, whose
    /// plant state is unspecified until the next reset (a diverged lane is not stepped
    /// again in its episode).
    fn step_lanes(
        &mut self,
        commands: &[Twist<f32>; L],
        active: &[bool; L],
        out: &mut [Twist<f32>; L],
    );

    /// [`step_lanes`](LanePlants::step_lanes) with the lanes' values as a structure of
    /// arrays (one array per channel), as the AE runner keeps them.
    #[inline(always)]
    fn step_lanes_soa(
        &mut self,
        commands: &Twist<[f32; L]>,
        active: &[bool; L],
        out: &mut Twist<[f32; L]>,
    ) {
        let mut u = [Twist::new(0.0, 0.0); L];
        let mut y = [Twist::new(0.0, 0.0); L];
        for (i, (u, y)) in u.iter_mut().zip(&mut y).enumerate() {
            let at = |lanes: &[f32; L]| lanes.get(i).copied().unwrap_or(0.0);
            *u = Twist::new(at(&commands.linear), at(&commands.angular));
            *y = Twist::new(at(&out.linear), at(&out.angular));
        }
        self.step_lanes(&u, active, &mut y);
        *out = Twist::new(y.map(|y| y.linear), y.map(|y| y.angular));
    }
}

impl<P: Plant, const L: usize> LanePlants<L> for [P; L] {
    fn reset_lanes(&mut self) {
        for plant in self.iter_mut() {
            plant.reset();
        }
    }

    #[inline(always)]
    fn step_lanes(
        &mut self,
        commands: &[Twist<f32>; L],
        active: &[bool; L],
        out: &mut [Twist<f32>; L],
    ) {
        P::step_lanes(self, commands, active, out);
    }
}

/// Finite and within [`DIVERGENCE_LIMIT`] on both channels.
#[inline]
pub(crate) fn valid(y: Twist<f32>) -> bool {
    libm::fabsf(y.linear) <= DIVERGENCE_LIMIT && libm::fabsf(y.angular) <= DIVERGENCE_LIMIT
}

#[inline]
fn to_scalar<T: Scalar>(x: Twist<f32>) -> Twist<T> {
    Twist::new(T::from_f32(x.linear), T::from_f32(x.angular))
}
