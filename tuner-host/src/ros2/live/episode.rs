//! One live episode: the robot as a [`Plant`] whose `step` publishes the command and
//! waits for the next odometry, run through `plant_model::run_episode_carry_over` with
//! the controller on its scalar type.

use super::{measurement, Robot, ODOMETRY_TIMEOUT};
use crate::evaluation::fitness::convert_config;
use crate::evaluation::ScalarKind;
use crate::ros2::abort::{Abort, AbortRules, Watch};
use crate::ros2::bag::{BagError, EpisodeBag};
use crate::ros2::link::{self, CommandType};
use crate::ros2::msg::{self, Odometry, Time};
use crate::ros2::timing::Timing;
use crate::ros2::wait::Wait;
use pid_nostd::fixed::types::I16F16;
use pid_nostd::{ConfigError, DualPid, DualPidConfig, Scalar, Twist};
use plant_model::{CommandForm, CommandShaper};
use plant_model::{EpisodeReport, Observer, Plant, Route};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// How an episode ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// The whole route ran.
    Completed,
    /// An abort rule fired (which one, and why): scored unfit, the run goes on.
    Aborted(Abort),
    /// No odometry for [`ODOMETRY_TIMEOUT`]: the run must stop (exit 1).
    Timeout,
    /// Odometry comes, but no subscriber of the commands appeared within
    /// [`DISCOVERY_TIMEOUT`](super::DISCOVERY_TIMEOUT): the robot would not hear us (exit 1).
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
    /// counts the rest as diverged, so it is unfit); `None` if it never started or ran
    /// open loop ([`Robot::open_loop`]).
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

impl Robot {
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
            shaper: CommandShaper::new(self.settings.limits.for_setup(&self.setup)),
            form: self.setup.command,
            watch: Watch::new(self.settings.abort_error, self.settings.abort),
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
            if let Some(why) = plant.watch.push(r, y0, odom0.planar_position()) {
                plant.finish(End::Aborted(why));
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

    /// Runs `commands` open loop from rest, one per odometry, and records them with the
    /// odometry as a bag: the step test of `ros2 excite`. Each command is held to the
    /// velocity and acceleration limits (the `[controller]` setup's effort form: the
    /// command is sent as given, within them). No setpoint, so the error rules of a
    /// closed loop (`--abort-error`, RMS, oscillation) do not apply; `--max-distance`
    /// does, and every way out sends zero. The episode's `report` is `None`.
    pub fn open_loop(&mut self, commands: &[Twist<f32>], stop: &AtomicBool) -> Episode {
        let bag = match EpisodeBag::new(&self.topics.cmd, self.stamped(), &self.topics.odom) {
            Ok(b) => b,
            Err(e) => return self.failed_before_start(End::Failed(e.0)),
        };
        let (odom0, at0) = match self.wait_for_rest(stop) {
            Ok(v) => v,
            Err(end) => return self.failed_before_start(end),
        };
        let no_error_rule = AbortRules {
            rms: f32::INFINITY,
            oscillation: f32::INFINITY,
            max_distance_m: self.settings.abort.max_distance_m,
        };
        let mut plant = LivePlant {
            shaper: CommandShaper::new(self.settings.limits.for_setup(&self.setup)),
            form: CommandForm::Effort,
            watch: Watch::new(f32::INFINITY, no_error_rule),
            setpoints: commands.to_vec(),
            k: 0,
            stop,
            end: None,
            timing: Timing::default(),
            bag: Some(bag),
            last_command: Twist::new(0.0, 0.0),
            received_at: at0,
            robot: self,
        };
        plant.record_odometry(&odom0);
        if let Some(why) = plant.watch.push(
            Twist::new(0.0, 0.0),
            measurement(&odom0),
            odom0.planar_position(),
        ) {
            plant.finish(End::Aborted(why));
        }
        for &u in commands {
            if plant.end.is_some() {
                break;
            }
            plant.step(u);
        }
        let end = plant.end.take().unwrap_or(End::Completed);
        let timing = std::mem::take(&mut plant.timing);
        let limited = plant.shaper.limited();
        let bag = plant.bag.take();
        drop(plant);
        self.stop();
        Episode {
            report: None,
            end,
            timing,
            limited,
            bag,
        }
    }

    fn stamped(&self) -> bool {
        self.topics.cmd_type == CommandType::TwistStamped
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
    /// Velocity: the output accumulated into the command; effort: the output itself.
    form: CommandForm,
    watch: Watch,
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
        let command = match self.form {
            CommandForm::Velocity => self.shaper.next(output),
            CommandForm::Effort => self.shaper.hold(output),
        };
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
        let got = self.robot.next_odometry(
            ODOMETRY_TIMEOUT,
            None,
            self.stop,
            Some(command),
            &mut skipped,
        );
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
            if let Some(why) = self.watch.push(r, y, odom.planar_position()) {
                self.finish(End::Aborted(why));
                return STOPPED;
            }
        }
        y
    }
}
