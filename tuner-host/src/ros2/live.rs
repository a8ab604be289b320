//! The live loop: the controller in the loop with a robot on the ROS graph, paced by the
//! odometry it sends — one command per odometry message.
//!
//! The robot is seen as a [`plant_model::Plant`]: `step(u)` publishes the command built
//! from `u` and returns the next odometry. So a live episode runs through the same
//! `run_episode_carry_over` as an offline one (same order of operations, same metrics),
//! and in lockstep against `ros2 robot` it is the offline episode, bit for bit.
//!
//! Every way out of an episode (done, aborted, odometry timeout, Ctrl-C, a DDS error)
//! publishes a zero command.

use super::bag::{BagError, EpisodeBag};
use super::link::{self, CommandPublisher, Participant, Topics, Wait, Waiter};
use super::msg::{self, Odometry, Time};
use super::safety::{self, AbortWatch, CommandLimits, CommandShaper};
use super::timing::Timing;
use crate::evaluation::fitness::convert_config;
use crate::evaluation::ScalarKind;
use pid_nostd::fixed::types::I16F16;
use pid_nostd::{ConfigError, DualPid, DualPidConfig, Scalar, Twist};
use plant_model::{EpisodeReport, Observer, Plant, Route};
use ros2_client::Subscription;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// No odometry for this long stops the robot and the run (SPEC §8).
pub const ODOMETRY_TIMEOUT: Duration = Duration::from_millis(500);

/// How long to wait for the first odometry message: DDS discovery takes a moment.
pub const DISCOVERY_TIMEOUT: Duration = Duration::from_secs(10);

/// Odometry messages in a row that must come one at a time, a period apart, before the
/// first real-time episode starts (0.2 s).
const FRESH_MESSAGES: usize = 10;

/// The periods that count as "a period apart": 10 to 30 ms.
const FRESH_PERIOD: (Duration, Duration) = (Duration::from_millis(10), Duration::from_millis(30));

/// In lockstep, the most periods to wait at rest for speeds of exactly zero (5 s of
/// simulated time).
const LOCKSTEP_SETTLE_PERIODS: usize = 250;

/// How the live loop runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopSettings {
    /// The robot advances one period per command and stamps odometry with simulated time
    /// (`ros2 robot --lockstep`, a paused-stepping simulator).
    pub lockstep: bool,
    /// Velocity and acceleration limits of the command.
    pub limits: CommandLimits,
    /// `--abort-error`: abort an episode whose error stays above this for 1 s.
    pub abort_error: f32,
}

/// How an episode ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// The whole route ran.
    Completed,
    /// The error stayed above `--abort-error` for 1 s: scored unfit, the run goes on.
    Aborted,
    /// No odometry for [`ODOMETRY_TIMEOUT`]: the run must stop (exit 1).
    Timeout,
    /// Odometry comes, but no subscriber of the commands appeared within
    /// [`DISCOVERY_TIMEOUT`]: the robot would not hear us (exit 1).
    NotHeard,
    /// Ctrl-C: the run must stop (exit 130).
    Interrupted,
    /// DDS failed (the message).
    Failed(String),
}

impl End {
    /// The run cannot go on after this.
    pub fn is_fatal(&self) -> bool {
        matches!(
            self,
            End::Timeout | End::NotHeard | End::Interrupted | End::Failed(_)
        )
    }
}

/// One live episode.
#[derive(Debug)]
pub struct Episode {
    /// Its scores (from the samples taken before the end; an aborted or stopped episode
    /// counts the rest as diverged, so it is unfit); `None` if it never started.
    pub report: Option<EpisodeReport>,
    /// How it ended.
    pub end: End,
    /// Latencies and periods.
    pub timing: Timing,
    /// Commands a velocity or acceleration limit changed.
    pub limited: usize,
    /// The commands and odometry, when recording.
    pub bag: Option<EpisodeBag>,
}

/// The robot as the tuner sees it: commands out, odometry in.
pub struct Robot {
    // Declared first so that it is dropped last: the endpoints belong to it.
    commands: CommandPublisher,
    odometry: Subscription<Odometry>,
    waiter: Waiter,
    topics: Topics,
    settings: LoopSettings,
    /// The last odometry taken: its stamp and when it came.
    last: Option<(Time, Instant)>,
    /// The robot's command subscription has matched our publisher (commands arrive).
    heard: bool,
    /// Odometry messages in a row that came live (see [`Robot::count_fresh`]).
    fresh: usize,
    /// Commands published so far.
    sent: std::cell::Cell<u64>,
    participant: Participant,
}

impl std::fmt::Debug for Robot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Robot")
            .field("topics", &self.topics)
            .finish_non_exhaustive()
    }
}

/// When the first odometry came (`at` if this is it).
fn first_at(first: &mut Option<Instant>, at: Instant) -> Instant {
    *first.get_or_insert(at)
}

/// The measured velocity of an odometry message, as the controller's `f32`s.
pub fn measurement(odom: &Odometry) -> Twist<f32> {
    let (linear, angular) = odom.planar_velocity();
    // f32 → f64 → f32 is exact, so a robot that publishes f32 values (ros2 robot) is read
    // back exactly; a real robot's f64 values are rounded once, as firmware would.
    Twist::new(linear as f32, angular as f32)
}

impl Robot {
    /// Joins the robot's domain and opens its topics.
    ///
    /// # Errors
    /// DDS could not start or refused a topic.
    pub fn connect(topics: Topics, settings: LoopSettings) -> Result<Self, String> {
        let mut participant = Participant::join(topics.domain_id, "evopid_tuner")?;
        let commands = CommandPublisher::new(&mut participant, &topics)?;
        let odometry = participant.subscription(&topics.odom, "nav_msgs", "Odometry")?;
        let waiter = Waiter::for_odometry(&odometry)?;
        Ok(Self {
            commands,
            odometry,
            waiter,
            topics,
            settings,
            last: None,
            heard: false,
            fresh: 0,
            sent: std::cell::Cell::new(0),
            participant,
        })
    }

    /// The topics.
    pub fn topics(&self) -> &Topics {
        &self.topics
    }

    /// The stamp of a command sent now, in the robot's clock (which may be simulated
    /// time, or another machine's): the last odometry's stamp, plus in real time the
    /// time since it came. Wall time only before any odometry.
    fn stamp_now(&self) -> Time {
        match (self.settings.lockstep, self.last) {
            (true, Some((stamp, _))) => stamp,
            (false, Some((stamp, at))) => {
                let since = u64::try_from(at.elapsed().as_nanos()).unwrap_or(0);
                Time::from_nanos(stamp.as_nanos().saturating_add(since))
            }
            (_, None) => Time::from_nanos(link::wall_time_ns()),
        }
    }

    /// Publishes the velocity command `command`.
    ///
    /// # Errors
    /// DDS could not write it.
    pub fn send(&self, command: Twist<f32>) -> Result<Time, String> {
        let stamp = self.stamp_now();
        self.commands.publish(
            stamp,
            msg::Twist::planar(f64::from(command.linear), f64::from(command.angular)),
        )?;
        self.sent.set(self.sent.get() + 1);
        Ok(stamp)
    }

    /// Publishes a zero command; failures are ignored (this is the way out already).
    pub fn stop(&self) {
        let _ = self.send(Twist::new(0.0, 0.0));
        // Twice: a reliable writer retransmits, but a reader that matched late may have
        // missed the first.
        let _ = self.send(Twist::new(0.0, 0.0));
    }

    /// The next odometry message with a newer stamp than the last one, or how the wait
    /// ended. An odometry with the stamp already seen means a lockstep robot still waits
    /// for the answer: `resend` is published again.
    fn next_odometry(
        &mut self,
        timeout: Duration,
        stop: &AtomicBool,
        resend: Option<Twist<f32>>,
        skipped: &mut usize,
    ) -> Result<Wait<Odometry>, String> {
        let start = self.last.map_or_else(Instant::now, |(_, at)| at);
        let deadline = start + timeout;
        loop {
            let odometry = &self.odometry;
            let got = self.waiter.wait(deadline, stop, skipped, || {
                odometry
                    .take()
                    .map(|o| o.map(|(m, _)| m))
                    .map_err(|e| format!("cannot read odometry: {e:?}"))
            })?;
            match got {
                Wait::Got(odom, at) => {
                    let stamp = odom.header.stamp;
                    if let Some((last, _)) = self.last {
                        if stamp <= last {
                            if let (true, Some(c)) = (self.settings.lockstep, resend) {
                                self.send(c)?;
                            }
                            continue;
                        }
                    }
                    self.last = Some((stamp, at));
                    return Ok(Wait::Got(odom, at));
                }
                other => return Ok(other),
            }
        }
    }

    /// Waits for the first odometry and for the robot to subscribe our commands, then
    /// until the robot is at rest (in lockstep: exactly still, for at most
    /// [`LOCKSTEP_SETTLE_PERIODS`]), publishing a zero command for each odometry message
    /// meanwhile. Returns the odometry at rest.
    ///
    /// # Errors
    /// The end to report: no odometry (within [`DISCOVERY_TIMEOUT`] for the first
    /// message, [`ODOMETRY_TIMEOUT`] after), Ctrl-C or a DDS failure.
    pub fn wait_for_rest(&mut self, stop: &AtomicBool) -> Result<(Odometry, Instant), End> {
        let mut first = None;
        let mut resting = 0usize;
        loop {
            // Until the robot hears us, a lockstep robot only repeats its odometry: give
            // discovery its time before calling the odometry lost.
            let timeout = if self.heard && self.last.is_some() {
                ODOMETRY_TIMEOUT
            } else {
                DISCOVERY_TIMEOUT
            };
            let zero = Twist::new(0.0, 0.0);
            let previous_at = self.last.map(|(_, at)| at);
            let mut skipped = 0;
            match self.next_odometry(timeout, stop, Some(zero), &mut skipped) {
                Ok(Wait::Got(odom, at)) => {
                    if !self.heard {
                        // Acknowledged zeros: the robot's reader knows our writer.
                        self.heard = self.sent.get() > 0
                            && self.participant.matched_readers(self.commands.guid()) > 0
                            && self.commands.acknowledged();
                        let since_first = at.duration_since(first_at(&mut first, at));
                        if !self.heard && since_first > DISCOVERY_TIMEOUT {
                            return Err(End::NotHeard);
                        }
                    }
                    self.count_fresh(skipped, previous_at.map(|p| at.duration_since(p)));
                    let y = measurement(&odom);
                    resting = if safety::at_rest(y) { resting + 1 } else { 0 };
                    // Lockstep time is cheap: wait for exact rest (a reset plant), so that
                    // every episode starts from the same state, bounded for a simulator
                    // whose speeds never reach zero.
                    let settled = !self.settings.lockstep
                        || (y.linear == 0.0 && y.angular == 0.0)
                        || resting >= LOCKSTEP_SETTLE_PERIODS;
                    if self.heard && self.live() && resting > 0 && settled {
                        return Ok((odom, at));
                    }
                    self.send(zero).map_err(End::Failed)?;
                }
                Ok(Wait::Timeout) => return Err(End::Timeout),
                Ok(Wait::Interrupted) => return Err(End::Interrupted),
                Err(e) => return Err(End::Failed(e)),
            }
        }
    }

    /// Counts odometry messages that came one at a time about a period apart. A DDS
    /// writer may replay its history to a reader that just matched (RustDDS does, faster
    /// than real time and in bursts): those old messages must not start an episode.
    fn count_fresh(&mut self, skipped: usize, period: Option<Duration>) {
        let on_time = period.is_some_and(|p| p > FRESH_PERIOD.0 && p < FRESH_PERIOD.1);
        if skipped == 0 && on_time {
            self.fresh = self.fresh.saturating_add(1);
        } else {
            self.fresh = 0;
        }
    }

    /// The odometry arrives live (always, in lockstep, where the robot waits for us).
    fn live(&self) -> bool {
        self.settings.lockstep || self.fresh >= FRESH_MESSAGES
    }

    /// Runs `route` with the controller `config` (on `scalar`) from rest: waits for
    /// rest, runs one command per odometry, then publishes zero. With `record`, the
    /// episode's commands and odometry are kept as a bag.
    ///
    /// # Errors
    /// `config` is invalid for `scalar`.
    pub fn episode(
        &mut self,
        scalar: ScalarKind,
        config: &DualPidConfig<f32>,
        route: &Route,
        record: bool,
        stop: &AtomicBool,
        observer: &mut dyn Observer,
    ) -> Result<Episode, ConfigError> {
        // Built before anything moves: a bad configuration never reaches the robot.
        let mut controller = Controller::new(scalar, config)?;
        let bag = if record {
            match EpisodeBag::new(&self.topics.cmd, self.stamped(), &self.topics.odom) {
                Ok(b) => Some(b),
                Err(e) => return Ok(self.failed_before_start(End::Failed(e.0))),
            }
        } else {
            None
        };
        let (odom0, at0) = match self.wait_for_rest(stop) {
            Ok(v) => v,
            Err(end) => return Ok(self.failed_before_start(end)),
        };
        let y0 = measurement(&odom0);
        let mut plant = LivePlant {
            shaper: CommandShaper::new(self.settings.limits),
            watch: AbortWatch::new(self.settings.abort_error),
            setpoints: route.setpoints().map(|(_, r)| r).collect(),
            k: 0,
            stop,
            end: None,
            timing: Timing::default(),
            bag,
            last_command: Twist::new(0.0, 0.0),
            received_at: at0,
            robot: self,
        };
        plant.record_odometry(&odom0);
        if let Some(r) = plant.setpoints.first().copied() {
            if plant.watch.push(r, y0) {
                plant.finish(End::Aborted);
            }
        }
        let report = controller.run(&mut plant, route, y0, observer);
        let end = plant.end.take().unwrap_or(End::Completed);
        let timing = std::mem::take(&mut plant.timing);
        let limited = plant.shaper.limited();
        let bag = plant.bag.take();
        drop(plant);
        self.stop();
        Ok(Episode {
            report: Some(report),
            end,
            timing,
            limited,
            bag,
        })
    }

    fn stamped(&self) -> bool {
        self.topics.cmd_type == link::CommandType::TwistStamped
    }

    fn failed_before_start(&mut self, end: End) -> Episode {
        self.stop();
        Episode {
            report: None,
            end,
            timing: Timing::default(),
            limited: 0,
            bag: None,
        }
    }
}

/// The controller on its scalar type.
enum Controller {
    F32(DualPid<f32>),
    I16F16(DualPid<I16F16>),
}

impl Controller {
    fn new(scalar: ScalarKind, config: &DualPidConfig<f32>) -> Result<Self, ConfigError> {
        fn dual<T: Scalar>(config: &DualPidConfig<f32>) -> Result<DualPid<T>, ConfigError> {
            DualPid::new(DualPidConfig {
                linear: convert_config(&config.linear),
                angular: convert_config(&config.angular),
            })
        }
        Ok(match scalar {
            ScalarKind::F32 => Self::F32(dual(config)?),
            ScalarKind::I16f16 => Self::I16F16(dual(config)?),
        })
    }

    fn run<P: Plant>(
        &mut self,
        plant: &mut P,
        route: &Route,
        y0: Twist<f32>,
        observer: &mut dyn Observer,
    ) -> EpisodeReport {
        match self {
            Self::F32(pid) => plant_model::run_episode_carry_over(pid, plant, route, y0, observer),
            Self::I16F16(pid) => {
                plant_model::run_episode_carry_over(pid, plant, route, y0, observer)
            }
        }
    }
}

/// The robot during one episode, as a plant: `step` sends and waits.
struct LivePlant<'a> {
    robot: &'a mut Robot,
    shaper: CommandShaper,
    watch: AbortWatch,
    setpoints: Vec<Twist<f32>>,
    /// Index of the last measurement taken (`y_k`).
    k: usize,
    stop: &'a AtomicBool,
    end: Option<End>,
    timing: Timing,
    bag: Option<EpisodeBag>,
    last_command: Twist<f32>,
    received_at: Instant,
}

impl LivePlant<'_> {
    /// Ends the episode here: zero command, no more waiting.
    fn finish(&mut self, end: End) {
        self.robot.stop();
        self.end = Some(end);
    }

    fn log_time_ns(&self, stamp: Time) -> u64 {
        if self.robot.settings.lockstep {
            stamp.as_nanos()
        } else {
            link::wall_time_ns()
        }
    }

    fn record_odometry(&mut self, odom: &Odometry) {
        let t = self.log_time_ns(odom.header.stamp);
        if let Some(b) = self.bag.as_mut() {
            if let Err(BagError(e)) = b.bag.record(&mut b.odometry, t, odom) {
                self.end = Some(End::Failed(e));
            }
        }
    }

    fn record_command(&mut self, stamp: Time, command: Twist<f32>) {
        let t = self.log_time_ns(stamp);
        let twist = msg::Twist::planar(f64::from(command.linear), f64::from(command.angular));
        if let Some(b) = self.bag.as_mut() {
            let result = if self.robot.stamped() {
                b.bag
                    .record(&mut b.commands, t, &link::stamped(stamp, twist))
            } else {
                b.bag.record(&mut b.commands, t, &twist)
            };
            if let Err(BagError(e)) = result {
                self.end = Some(End::Failed(e));
            }
        }
    }
}

const STOPPED: Twist<f32> = Twist {
    linear: f32::NAN,
    angular: f32::NAN,
};

impl Plant for LivePlant<'_> {
    fn reset(&mut self) {}

    fn step(&mut self, output: Twist<f32>) -> Twist<f32> {
        if self.end.is_some() {
            return STOPPED;
        }
        let command = self.shaper.next(output);
        let stamp = match self.robot.send(command) {
            Ok(s) => s,
            Err(e) => {
                self.finish(End::Failed(e));
                return STOPPED;
            }
        };
        self.timing.latency(self.received_at.elapsed());
        self.last_command = command;
        self.record_command(stamp, command);
        let mut skipped = 0;
        let got =
            self.robot
                .next_odometry(ODOMETRY_TIMEOUT, self.stop, Some(command), &mut skipped);
        let (odom, at) = match got {
            Ok(Wait::Got(odom, at)) => (odom, at),
            Ok(Wait::Timeout) => {
                self.finish(End::Timeout);
                return STOPPED;
            }
            Ok(Wait::Interrupted) => {
                self.finish(End::Interrupted);
                return STOPPED;
            }
            Err(e) => {
                self.finish(End::Failed(e));
                return STOPPED;
            }
        };
        self.timing.period(at.duration_since(self.received_at));
        self.received_at = at;
        self.k += 1;
        self.record_odometry(&odom);
        let y = measurement(&odom);
        if let Some(r) = self.setpoints.get(self.k).copied() {
            if self.watch.push(r, y) {
                self.finish(End::Aborted);
                return STOPPED;
            }
        }
        y
    }
}
