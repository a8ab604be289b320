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

mod episode;

pub use episode::{End, Episode};

use super::abort::AbortRules;
use super::link::{self, CommandPublisher, Participant, Topics};
use super::msg::{self, Odometry, Time};
use super::safety::{self, CommandLimits};
use super::wait::{Wait, Waiter};
use pid_nostd::Twist;
use plant_model::ControllerSetup;
use ros2_client::Subscription;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// No odometry for this long stops the robot and the run (SPEC §8).
pub const ODOMETRY_TIMEOUT: Duration = Duration::from_millis(500);

/// How long to wait for the first odometry message: DDS discovery takes a moment.
pub const DISCOVERY_TIMEOUT: Duration = Duration::from_secs(10);

/// How long a robot commanded zero may take to come to rest before an episode (wall
/// time): one that does not (on a slope, pushed, a simulator drifting) stops the run.
pub const REST_TIMEOUT: Duration = Duration::from_secs(30);

/// How long the way out waits for the robot to acknowledge the last zero command.
const STOP_FLUSH: Duration = Duration::from_millis(500);

/// Odometry messages in a row that must come one at a time, a period apart, before the
/// first real-time episode starts (0.2 s).
const FRESH_MESSAGES: usize = 10;

/// The periods that count as "a period apart": 10 to 30 ms.
const FRESH_PERIOD: (Duration, Duration) = (Duration::from_millis(10), Duration::from_millis(30));

/// In lockstep, the most periods to wait at rest for speeds of exactly zero (5 s of
/// simulated time).
const LOCKSTEP_SETTLE_PERIODS: usize = 250;

/// Why a robot could not join a run ([`Robot::connect_ready`]).
#[derive(Clone, Debug, PartialEq)]
pub enum NotReady {
    /// Its DDS could not start (the message).
    Dds(String),
    /// It was not ready for a first episode: no odometry, not hearing our commands,
    /// never at rest, or Ctrl-C meanwhile (the end, as an episode would have ended).
    End(End),
}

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
    /// The other abort rules (RMS, oscillation, distance).
    pub abort: AbortRules,
}

/// The robot as the tuner sees it: commands out, odometry in.
pub struct Robot {
    // Fields drop in declaration order: the endpoints first, the participant they belong
    // to last (declared last).
    commands: CommandPublisher,
    odometry: Subscription<Odometry>,
    waiter: Waiter,
    topics: Topics,
    settings: LoopSettings,
    /// The `[controller]` section of the plant the gains were tuned on: the command form
    /// and the limits the live loop shapes its commands with (with `settings.limits`).
    setup: ControllerSetup,
    /// The last odometry taken: its stamp and when it came.
    last: Option<(Time, Instant)>,
    /// When the robot last showed it is there: the last odometry taken, or in lockstep
    /// any odometry, a repeat of the last stamp too (a lockstep robot repeats its
    /// odometry while it waits for a command: alive, and asking again).
    alive_at: Option<Instant>,
    /// The robot hears our commands: it acknowledged one written after its command
    /// subscription had matched, and in lockstep it also answered one (a newer stamp).
    heard: bool,
    /// A command was written while the robot's subscription was matched (so its
    /// acknowledgment means the robot knows our writer).
    sent_matched: bool,
    /// The newest stamp of a command sent (lockstep: odometry stamped later answers it).
    sent_stamp: std::cell::Cell<Option<Time>>,
    /// In lockstep: odometry came stamped later than a command we sent.
    answered: bool,
    /// How long after the first odometry the robot must hear us ([`End::NotHeard`]).
    hear_within: Duration,
    /// Odometry messages in a row that came live (see [`Robot::count_fresh`]).
    fresh: usize,
    /// Commands published so far.
    sent: std::cell::Cell<u64>,
    /// The last command published was not zero: the robot may be moving on it.
    moving: std::cell::Cell<bool>,
    participant: Participant,
}

/// However the tuner lets go of the robot (an error, a panic unwinding, the end of the
/// run), the last command it leaves on the robot is zero, and it waits up to 0.5 s for the
/// robot to acknowledge it before the participant leaves the graph.
impl Drop for Robot {
    fn drop(&mut self) {
        if self.moving.get() {
            self.stop();
        }
        if self.sent.get() > 0 {
            self.commands.flush(STOP_FLUSH);
        }
    }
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
            setup: ControllerSetup::MORSE,
            last: None,
            alive_at: None,
            heard: false,
            sent_matched: false,
            sent_stamp: std::cell::Cell::new(None),
            answered: false,
            hear_within: DISCOVERY_TIMEOUT,
            fresh: 0,
            sent: std::cell::Cell::new(0),
            moving: std::cell::Cell::new(false),
            participant,
        })
    }

    /// Runs the episodes with the controller setup `setup` (the `[controller]` section of
    /// the plant the gains were tuned on): its command form, and its limits within the
    /// command line's. Until this is called, the setup is `morse-like`'s (velocity form,
    /// the command line's limits alone).
    pub fn set_controller(&mut self, setup: ControllerSetup) {
        self.setup = setup;
    }

    /// The command form and the limits in force, one line for stderr.
    pub fn limits_line(&self) -> String {
        let l = self.settings.limits.for_setup(&self.setup);
        format!(
            "live: command={} linear=[{}, {}] angular=[{}, {}] max_linear_accel={} max_angular_accel={}",
            self.setup.command.name(),
            l.linear.output_min,
            l.linear.output_max,
            l.angular.output_min,
            l.angular.output_max,
            l.linear.rate_limit,
            l.angular.rate_limit
        )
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
        self.sent_stamp
            .set(Some(self.sent_stamp.get().map_or(stamp, |s| s.max(stamp))));
        self.moving
            .set(command.linear != 0.0 || command.angular != 0.0);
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
    ///
    /// The wait times out `timeout` after the robot last showed it is there
    /// ([`Robot::alive_at`]), or after `not_before` if that is later: a robot left idle
    /// between episodes (the tuner busy elsewhere) is not lost for the time nobody
    /// listened to it.
    fn next_odometry(
        &mut self,
        timeout: Duration,
        not_before: Option<Instant>,
        stop: &AtomicBool,
        resend: Option<Twist<f32>>,
        skipped: &mut usize,
    ) -> Result<Wait<Odometry>, String> {
        loop {
            let since = match (self.alive_at, not_before) {
                (Some(a), Some(n)) => a.max(n),
                (Some(t), None) | (None, Some(t)) => t,
                (None, None) => Instant::now(),
            };
            let deadline = since + timeout;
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
                            if self.settings.lockstep {
                                // Alive and asking again, once it is known to hear us
                                // (before, a robot that never hears us must time out).
                                if self.heard {
                                    self.alive_at = Some(at);
                                }
                                if let Some(c) = resend {
                                    self.send(c)?;
                                }
                            }
                            continue;
                        }
                    }
                    if self.sent_stamp.get().is_some_and(|s| stamp > s) {
                        self.answered = true;
                    }
                    self.last = Some((stamp, at));
                    self.alive_at = Some(at);
                    return Ok(Wait::Got(odom, at));
                }
                other => return Ok(other),
            }
        }
    }

    /// Waits for the first odometry and for the robot to subscribe our commands, then
    /// until the robot is at rest (in lockstep: exactly still, for at most
    /// 5 s of simulated time), publishing a zero command for each odometry message
    /// meanwhile. Returns the odometry at rest.
    ///
    /// # Errors
    /// The end to report: no odometry (within [`DISCOVERY_TIMEOUT`] for the first
    /// message, [`ODOMETRY_TIMEOUT`] after), Ctrl-C or a DDS failure.
    pub fn wait_for_rest(&mut self, stop: &AtomicBool) -> Result<(Odometry, Instant), End> {
        // The robot was commanded zero since the last episode: its odometry is late
        // only from now on.
        let entered = Instant::now();
        let mut first = None;
        let mut resting = 0usize;
        // The rest timeout counts from when the robot hears us (discovery has its own).
        let mut heard_at = self.heard.then(Instant::now);
        let mut last_y = None;
        loop {
            if let (Some(at), Some(y)) = (heard_at, last_y) {
                if at.elapsed() > REST_TIMEOUT {
                    return Err(End::Failed(self.not_at_rest(y, resting)));
                }
            }
            // Until the robot hears us, a lockstep robot only repeats its odometry: give
            // discovery its time before calling the odometry lost.
            let timeout = match (self.heard, self.last.is_some()) {
                (true, true) => ODOMETRY_TIMEOUT,
                // Odometry came: the robot has `hear_within` to hear (answer) us.
                (false, true) => self.hear_within,
                // No odometry yet: as long for the first message (a third of the
                // discovery window on the first tries of `connect_ready`).
                (_, false) => self.hear_within,
            };
            let zero = Twist::new(0.0, 0.0);
            let previous_at = self.last.map(|(_, at)| at);
            let mut skipped = 0;
            match self.next_odometry(timeout, Some(entered), stop, Some(zero), &mut skipped) {
                Ok(Wait::Got(odom, at)) => {
                    if !self.heard {
                        // Acknowledged zeros written to a matched reader: the robot's
                        // reader knows our writer. In lockstep the robot must also have
                        // answered one: the whole round trip works, not only our half.
                        self.heard = self.sent_matched
                            && self.commands.acknowledged()
                            && (self.answered || !self.settings.lockstep);
                        let since_first = at.duration_since(first_at(&mut first, at));
                        if !self.heard && since_first > self.hear_within {
                            return Err(End::NotHeard);
                        }
                        if self.heard {
                            heard_at = Some(at);
                        }
                    }
                    self.count_fresh(skipped, previous_at.map(|p| at.duration_since(p)));
                    let y = measurement(&odom);
                    last_y = Some(y);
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
                    if !self.heard && !self.sent_matched {
                        self.sent_matched =
                            self.participant.matched_readers(self.commands.guid()) > 0;
                    }
                    self.send(zero).map_err(End::Failed)?;
                }
                // Odometry came, but a lockstep robot never answered: it does not hear us.
                Ok(Wait::Timeout) if !self.heard && self.last.is_some() => {
                    return Err(End::NotHeard)
                }
                Ok(Wait::Timeout) => return Err(End::Timeout),
                Ok(Wait::Interrupted) => return Err(End::Interrupted),
                Err(e) => return Err(End::Failed(e)),
            }
        }
    }

    /// Connects to the robot and waits until it is ready for a first episode: odometry
    /// comes, the robot hears our commands (and in lockstep answers them), and it is at
    /// rest. A robot whose odometry comes but that does not hear us within a third of
    /// [`DISCOVERY_TIMEOUT`] is joined again with a new participant (DDS discovery of a
    /// fresh participant's endpoints can stall for seconds on a loaded machine: seen on
    /// 2 cores, a lockstep robot answering none of 100 commands in 10 s, while its
    /// odometry reached us), twice at most, saying so on stderr.
    ///
    /// # Errors
    /// DDS could not start, or the end to report: no odometry within
    /// [`DISCOVERY_TIMEOUT`], not heard after the last try, never at rest, Ctrl-C.
    pub fn connect_ready(
        topics: &Topics,
        settings: LoopSettings,
        setup: ControllerSetup,
        stop: &AtomicBool,
    ) -> Result<Self, NotReady> {
        const TRIES: u32 = 3;
        for attempt in 1..=TRIES {
            let mut robot = Self::connect(topics.clone(), settings).map_err(NotReady::Dds)?;
            robot.set_controller(setup);
            if attempt < TRIES {
                robot.hear_within = DISCOVERY_TIMEOUT / TRIES;
            }
            match robot.wait_for_rest(stop) {
                Ok(_) => {
                    robot.hear_within = DISCOVERY_TIMEOUT;
                    return Ok(robot);
                }
                Err(End::NotHeard) if attempt < TRIES => eprintln!(
                    "live: odometry on {} but our commands on {} not heard within {:.1} s; \
                     joining the domain again (try {} of {TRIES})",
                    topics.odom,
                    topics.cmd,
                    (DISCOVERY_TIMEOUT / TRIES).as_secs_f32(),
                    attempt + 1
                ),
                // No odometry at all yet: discovery may have stalled the same way.
                Err(End::Timeout) if attempt < TRIES && robot.last.is_none() => eprintln!(
                    "live: no odometry on {} within {:.1} s; joining the domain again (try {} of {TRIES})",
                    topics.odom,
                    (DISCOVERY_TIMEOUT / TRIES).as_secs_f32(),
                    attempt + 1
                ),
                Err(end) => return Err(NotReady::End(end)),
            }
        }
        Err(NotReady::End(End::NotHeard))
    }

    /// Why [`Robot::wait_for_rest`] gave up after [`REST_TIMEOUT`], from the last odometry
    /// `y` and the periods it has been at rest.
    fn not_at_rest(&self, y: Twist<f32>, resting: usize) -> String {
        let secs = REST_TIMEOUT.as_secs();
        if resting == 0 {
            format!(
                "the robot did not come to rest (both speeds under {} m/s or rad/s) within {secs} s \
                 of zero commands on {}: last odometry on {} linear {} m/s, angular {} rad/s",
                safety::REST_SPEED,
                self.topics.cmd,
                self.topics.odom,
                y.linear,
                y.angular
            )
        } else if !self.live() {
            format!(
                "the odometry on {} did not arrive one message per period (10 to 30 ms apart, \
                 {FRESH_MESSAGES} in a row) within {secs} s: is it published at 50 Hz?",
                self.topics.odom
            )
        } else {
            format!(
                "in lockstep the robot did not stand exactly still within {secs} s of zero \
                 commands on {} (last odometry linear {} m/s, angular {} rad/s)",
                self.topics.cmd, y.linear, y.angular
            )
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
}
