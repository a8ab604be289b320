//! Several robots in one run (issue 29, docs/fleet.md): one [`Robot`] per namespace, each
//! on its own thread with its own DDS participant and its own safety, fed episodes by
//! [`Fleet::run`].
//!
//! A robot is created, driven and dropped on its thread, so every way out of that thread
//! (the end of the run, a dropped robot, a panic unwinding) runs `Robot`'s drop: a zero
//! command, acknowledged. One participant per robot is the simplest correct choice: a
//! participant is a few threads and sockets, and the robots' episodes never wait on each
//! other's writers or readers.
//!
//! *Robot faults* (no odometry, never heard, never at rest, DDS) end an episode without a
//! score: the job is run again on another robot (or, pinned, on the same one), and a robot
//! with `max_failures` faults is dropped. *Candidate faults* (an aborted episode) are
//! results: they are scored unfit by the caller and do not count against the robot.

use super::link::Topics;
pub use super::live::NotReady;
use super::live::{End, Episode, LoopSettings, Robot};
use crate::evaluation::ScalarKind;
use pid_nostd::{ConfigError, DualPidConfig};
use plant_model::{ControllerSetup, Route};
use std::collections::VecDeque;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// One episode to run.
#[derive(Clone, Debug)]
pub struct Job {
    /// The caller's number for it (unique within one [`Fleet::run`]).
    pub id: usize,
    /// The controller.
    pub config: DualPidConfig<f32>,
    /// The route.
    pub route: Route,
    /// Keep the episode's bag.
    pub record: bool,
    /// The robot to run it on; `None`: whichever is free.
    pub target: Option<usize>,
    /// Only `target` may run it (`--fleet`, `ros2 evaluate`): dropped with that robot.
    pub pinned: bool,
}

/// A finished job.
#[derive(Debug)]
pub struct Done {
    /// The job's id.
    pub id: usize,
    /// The robot that ran it (an index into the namespaces given).
    pub robot: usize,
    /// The episode (completed or aborted), or the configuration the controller refused.
    pub episode: Result<Episode, ConfigError>,
}

/// What [`Fleet::run`] finished, and what ended it early.
#[derive(Debug, Default)]
pub struct Outcome {
    /// The finished jobs, by id.
    pub done: Vec<Done>,
    /// The end that stopped the run (Ctrl-C, no robot left, the only robot's fault), with
    /// the topics of the robot it came from.
    pub fatal: Option<(End, Topics)>,
}

struct Worker {
    name: String,
    topics: Topics,
    jobs: Option<Sender<Job>>,
    handle: Option<JoinHandle<()>>,
    busy: Option<Job>,
    faults: usize,
}

/// The robots of a run.
pub struct Fleet {
    workers: Vec<Worker>,
    done: Receiver<(usize, Done)>,
    max_failures: usize,
}

impl std::fmt::Debug for Fleet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fleet")
            .field("robots", &self.names())
            .finish_non_exhaustive()
    }
}

/// What every robot of a fleet is driven with.
#[derive(Clone, Debug)]
pub struct FleetSettings {
    /// The loop's settings (each robot has its own safety state built from them).
    pub settings: LoopSettings,
    /// The `[controller]` setup of the plant the gains are for.
    pub setup: ControllerSetup,
    /// The controller's number type.
    pub scalar: ScalarKind,
    /// Robot faults after which a robot is dropped (at least 1).
    pub max_failures: usize,
}

/// A robot's folder name: its namespace without the leading `/`, with `/` as `_`
/// (`/a200_0000` → `a200_0000`; the root namespace → `root`).
pub fn folder_name(namespace: &str) -> String {
    let name = namespace.trim_matches('/').replace('/', "_");
    if name.is_empty() {
        "root".into()
    } else {
        name
    }
}

/// Why [`Fleet::connect`] failed: the first robot, in the order given, that could not
/// join, with its namespace and topics.
#[derive(Clone, Debug, PartialEq)]
pub struct ConnectError {
    /// The robot's namespace.
    pub robot: String,
    /// Its topics.
    pub topics: Topics,
    /// Why.
    pub why: NotReady,
}

/// A robot's thread: connects, waits until the robot is ready (it sends odometry, hears
/// our commands, and is at rest: [`Robot::wait_for_rest`]), answers `ready` with its
/// limits line, runs jobs until its queue closes, then stops the robot (and drops it:
/// zero again, acknowledged).
fn serve(
    index: usize,
    topics: Topics,
    fleet: FleetSettings,
    stop: Arc<AtomicBool>,
    jobs: Receiver<Job>,
    done: Sender<(usize, Done)>,
    ready: Sender<Result<String, NotReady>>,
) {
    // Every robot is ready before the first episode: its DDS discovery (seconds on a
    // loaded machine) is not counted against the odometry timeout of an episode.
    let mut robot = match Robot::connect_ready(&topics, fleet.settings, fleet.setup, &stop) {
        Ok(r) => r,
        Err(why) => {
            let _ = ready.send(Err(why));
            return;
        }
    };
    let _ = ready.send(Ok(robot.limits_line()));
    while let Ok(job) = jobs.recv() {
        let episode = robot.episode(
            fleet.scalar,
            &job.config,
            &job.route,
            job.record,
            &stop,
            &mut (),
        );
        let d = Done {
            id: job.id,
            robot: index,
            episode,
        };
        if done.send((index, d)).is_err() {
            break;
        }
    }
    robot.stop();
}

impl Fleet {
    /// Connects one robot per `(namespace, topics)`, each on its own thread, all at once,
    /// and waits until every one is ready for a first episode (odometry comes, our
    /// commands are heard, the robot is at rest; within
    /// [`DISCOVERY_TIMEOUT`](super::live::DISCOVERY_TIMEOUT) for the first odometry).
    /// Returns the fleet and the first robot's limits line (every robot has the same
    /// limits).
    ///
    /// # Errors
    /// The first robot, in the order given, whose DDS could not start or that was not
    /// ready; every robot is stopped before this returns.
    pub fn connect(
        robots: Vec<(String, Topics)>,
        fleet: &FleetSettings,
        stop: &Arc<AtomicBool>,
    ) -> Result<(Self, String), ConnectError> {
        let (done_tx, done) = mpsc::channel();
        let mut this = Self {
            workers: Vec::new(),
            done,
            max_failures: fleet.max_failures.max(1),
        };
        let mut answers = Vec::new();
        for (index, (name, topics)) in robots.into_iter().enumerate() {
            let (jobs_tx, jobs) = mpsc::channel();
            let (ready_tx, ready) = mpsc::channel();
            let (t, f, s, d) = (topics.clone(), fleet.clone(), stop.clone(), done_tx.clone());
            let handle = std::thread::Builder::new()
                .name(format!("robot-{index}"))
                .spawn(move || serve(index, t, f, s, jobs, d, ready_tx));
            let handle = match handle {
                Ok(h) => h,
                Err(e) => {
                    let why = NotReady::Dds(format!("cannot start its thread: {e}"));
                    return Err(ConnectError {
                        robot: name,
                        topics,
                        why,
                    });
                }
            };
            answers.push(ready);
            this.workers.push(Worker {
                name,
                topics,
                jobs: Some(jobs_tx),
                handle: Some(handle),
                busy: None,
                faults: 0,
            });
        }
        let mut line = String::new();
        for (w, ready) in this.workers.iter().zip(answers) {
            let answer = ready
                .recv()
                .unwrap_or_else(|_| Err(NotReady::Dds("its thread ended".into())));
            match answer {
                Ok(l) if line.is_empty() => line = l,
                Ok(_) => {}
                // Dropping the fleet stops every robot that did connect.
                Err(why) => {
                    return Err(ConnectError {
                        robot: w.name.clone(),
                        topics: w.topics.clone(),
                        why,
                    })
                }
            }
        }
        Ok((this, line))
    }

    /// The namespaces, in the order given.
    pub fn names(&self) -> Vec<&str> {
        self.workers.iter().map(|w| w.name.as_str()).collect()
    }

    /// Robots given (dropped ones included).
    pub fn len(&self) -> usize {
        self.workers.len()
    }

    /// `true` for an empty fleet (never: `connect` makes at least one robot).
    pub fn is_empty(&self) -> bool {
        self.workers.is_empty()
    }

    /// The robots still in the run.
    pub fn alive(&self) -> Vec<usize> {
        self.workers
            .iter()
            .enumerate()
            .filter(|(_, w)| w.jobs.is_some())
            .map(|(i, _)| i)
            .collect()
    }

    /// The topics of robot `i`.
    pub fn topics(&self, i: usize) -> Option<&Topics> {
        self.workers.get(i).map(|w| &w.topics)
    }

    /// Runs `jobs`, each on a free robot it may run on, until all finished or the run
    /// must stop. Returns with every robot idle.
    pub fn run(&mut self, jobs: Vec<Job>) -> Outcome {
        let mut pending: VecDeque<Job> = jobs.into();
        let mut out = Outcome::default();
        loop {
            if out.fatal.is_none() {
                self.assign(&mut pending);
            }
            if self.workers.iter().all(|w| w.busy.is_none()) {
                break;
            }
            match self.done.recv_timeout(Duration::from_millis(100)) {
                Ok((i, d)) => {
                    let job = self.workers.get_mut(i).and_then(|w| w.busy.take());
                    self.finished(i, d, job, &mut pending, &mut out);
                }
                Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => {
                    self.reap(&mut pending, &mut out);
                }
            }
        }
        out.done.sort_by_key(|d| d.id);
        out
    }

    fn finished(
        &mut self,
        i: usize,
        d: Done,
        job: Option<Job>,
        pending: &mut VecDeque<Job>,
        out: &mut Outcome,
    ) {
        let end = match &d.episode {
            Ok(ep) if ep.end.is_fatal() => ep.end.clone(),
            _ => {
                out.done.push(d);
                return;
            }
        };
        if end == End::Interrupted {
            if let Some(t) = self.topics(i).cloned() {
                out.fatal.get_or_insert((end, t));
            }
            return;
        }
        if let Some(job) = job {
            pending.push_front(self.rerouted(job, i));
        }
        self.fault(i, end, out);
    }

    /// A job robot `i` could not finish, to run again: on another robot (the next one
    /// still in the run, so that `--deterministic` stays so), unless pinned.
    fn rerouted(&self, mut job: Job, i: usize) -> Job {
        if !job.pinned {
            let alive = self.alive();
            job.target = alive
                .iter()
                .copied()
                .find(|&r| r > i)
                .or_else(|| alive.first().copied())
                .filter(|&r| r != i)
                .or(Some(i));
        }
        job
    }

    /// Counts a robot fault on robot `i`; drops the robot at the limit.
    fn fault(&mut self, i: usize, end: End, out: &mut Outcome) {
        let one = self.workers.len() == 1;
        let max = self.max_failures;
        let Some(w) = self.workers.get_mut(i) else {
            return;
        };
        let topics = w.topics.clone();
        if one {
            // No other robot to go on with: the run stops as a one-robot run always has.
            out.fatal.get_or_insert((end, topics));
            return;
        }
        w.faults += 1;
        if w.faults < max {
            return;
        }
        // Closing its queue ends its thread, which stops and drops the robot.
        w.jobs = None;
        let (name, faults) = (w.name.clone(), w.faults);
        let left = self.alive().len();
        eprintln!(
            "fleet: dropped robot {name} after {faults} robot faults (last: {}); going on with {left} robots",
            describe(&end, &topics)
        );
        if left == 0 {
            out.fatal.get_or_insert((end, topics));
        }
    }

    /// A busy robot whose thread ended (a panic: its robot was stopped while unwinding)
    /// is dropped and its job run again elsewhere.
    fn reap(&mut self, pending: &mut VecDeque<Job>, out: &mut Outcome) {
        let max = self.max_failures;
        let mut dead = Vec::new();
        for (i, w) in self.workers.iter_mut().enumerate() {
            let ended = w.handle.as_ref().is_none_or(JoinHandle::is_finished);
            if ended && w.busy.is_some() {
                w.faults = max.saturating_sub(1);
                dead.push((i, w.busy.take()));
            }
        }
        for (i, job) in dead {
            if let Some(job) = job {
                pending.push_front(self.rerouted(job, i));
            }
            self.fault(i, End::Failed("its thread ended".into()), out);
            if let Some(w) = self.workers.get_mut(i) {
                w.jobs = None;
            }
        }
    }

    /// Gives each idle robot the first pending job it may run.
    fn assign(&mut self, pending: &mut VecDeque<Job>) {
        let alive = self.alive();
        if alive.is_empty() {
            pending.clear();
            return;
        }
        // Jobs meant for a dropped robot: pinned ones go with it, the others move.
        pending.retain_mut(|j| match j.target {
            Some(t) if !alive.contains(&t) => {
                j.target = alive.get(j.id % alive.len()).copied();
                !j.pinned
            }
            _ => true,
        });
        for (index, w) in self.workers.iter_mut().enumerate() {
            if w.busy.is_some() || w.jobs.is_none() {
                continue;
            }
            let mine = |j: &Job| j.target.is_none_or(|t| t == index);
            let Some(job) = pending
                .iter()
                .position(mine)
                .and_then(|p| pending.remove(p))
            else {
                continue;
            };
            let sent = w
                .jobs
                .as_ref()
                .is_some_and(|tx| tx.send(job.clone()).is_ok());
            if sent {
                w.busy = Some(job);
            } else {
                w.jobs = None;
                pending.push_front(job);
            }
        }
    }
}

/// Closes every robot's queue and waits for the threads: each stops its robot.
impl Drop for Fleet {
    fn drop(&mut self) {
        for w in &mut self.workers {
            w.jobs = None;
        }
        for w in &mut self.workers {
            if let Some(h) = w.handle.take() {
                let _ = h.join();
            }
        }
    }
}

/// A robot fault in a few words.
fn describe(end: &End, topics: &Topics) -> String {
    match end {
        End::Timeout => format!(
            "no odometry on {} for {} s",
            topics.odom,
            super::live::ODOMETRY_TIMEOUT.as_secs_f32()
        ),
        End::NotHeard => format!("no subscriber of {}", topics.cmd),
        End::Failed(e) => e.clone(),
        End::Completed | End::Aborted(_) | End::Interrupted => format!("{end:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::folder_name;

    #[test]
    fn a_robot_folder_is_its_namespace_without_slashes() {
        assert_eq!(folder_name("/a200_0000"), "a200_0000");
        assert_eq!(folder_name("/lab/r1"), "lab_r1");
        assert_eq!(folder_name("/"), "root");
    }
}
