//! `ros2 tune`'s objective: each batch of candidates scored by live episodes on the
//! fleet (one robot or several, docs/fleet.md), rows of `episodes.csv` and bags kept.

use super::fleet::FleetScore;
use crate::evaluation::fitness::{config_for, fitness_of, Rerun, UNFIT};
use crate::evaluation::Objective;
use crate::failure::Failure;
use crate::genome::{Channel, Fitness, Genome};
use crate::outputs::atomic as output;
use crate::ros2::abort::Abort;
use crate::ros2::fleet::{folder_name, Done, Fleet, Job};
use crate::ros2::link::Topics;
use crate::ros2::live::{End, Episode};
use crate::ros2::timing::Timing;
use plant_model::{AnyPlant, Route};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Columns of `episodes.csv` (`robot` last, so the older columns keep their places).
pub const EPISODE_HEADER: [&str; 18] = [
    "episode",
    "generation",
    "kp_linear",
    "ki_linear",
    "kd_linear",
    "kp_angular",
    "ki_angular",
    "kd_angular",
    "ae_linear",
    "ae_angular",
    "end",
    "limited",
    "latency_median_ms",
    "latency_max_ms",
    "period_median_ms",
    "period_max_ms",
    "jitter_max_ms",
    "robot",
];

/// How a batch is spread over the robots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spread {
    /// Each candidate on whichever robot is free.
    Free,
    /// Candidate i on robot i mod N.
    RoundRobin,
    /// Every candidate on every robot, scored by the mean or the worst.
    Every(FleetScore),
}

const UNFIT_PAIR: Fitness = Fitness {
    linear: UNFIT,
    angular: UNFIT,
};

/// Candidates scored by live episodes.
pub struct LiveObjective {
    pub fleet: Fleet,
    pub spread: Spread,
    pub plant: AnyPlant,
    pub log_dir: Option<PathBuf>,
    pub stop: Arc<AtomicBool>,
    /// Rows of `episodes.csv`.
    pub rows: Vec<Vec<String>>,
    pub generation: usize,
    /// Candidates sent so far (`--deterministic`'s i).
    pub candidates: usize,
    /// What ended the run, if an episode did, and on which robot's topics.
    pub fatal: Option<(End, Topics)>,
    /// A bag that could not be written.
    pub log_error: Option<Failure>,
    pub complete: bool,
    pub timing: Timing,
    /// `--fleet`: the winner's re-runs, each robot's AE per route.
    pub reruns: Vec<(Route, Vec<(String, Fitness)>)>,
}

impl LiveObjective {
    /// The objective of a run on `fleet`, nothing run yet.
    pub fn new(
        fleet: Fleet,
        spread: Spread,
        plant: AnyPlant,
        log_dir: Option<PathBuf>,
        stop: Arc<AtomicBool>,
    ) -> Self {
        Self {
            fleet,
            spread,
            plant,
            log_dir,
            stop,
            rows: Vec::new(),
            generation: 0,
            candidates: 0,
            fatal: None,
            log_error: None,
            complete: true,
            timing: Timing::default(),
            reruns: Vec::new(),
        }
    }

    /// `--fleet`: the winner on every robot still in the run, scored as the candidates
    /// were (mean or worst); each robot's AE is kept for the gains file.
    fn rerun_every(
        &mut self,
        score: FleetScore,
        config: &pid_nostd::DualPidConfig<f32>,
        route: &Route,
    ) -> Result<Fitness, Rerun> {
        let alive = self.fleet.alive();
        let jobs = alive
            .iter()
            .map(|&r| Job {
                id: r,
                config: *config,
                route: route.clone(),
                record: false,
                target: Some(r),
                pinned: true,
            })
            .collect();
        let outcome = self.fleet.run(jobs);
        let names: Vec<String> = self.fleet.names().iter().map(|s| s.to_string()).collect();
        let mut per = Vec::new();
        for &r in &alive {
            let name = names.get(r).cloned().unwrap_or_default();
            let Some(done) = outcome.done.iter().find(|d| d.robot == r) else {
                continue;
            };
            match rerun_result(&done.episode) {
                Ok(f) => per.push((name, f)),
                Err(Rerun::Stopped(why)) => {
                    return Err(Rerun::Stopped(format!("{name}: {why}")));
                }
                Err(Rerun::Failed(why)) => return Err(Rerun::Failed(format!("{name}: {why}"))),
            }
        }
        if per.is_empty() {
            let why = outcome
                .fatal
                .map_or("dropped".into(), |(e, _)| format!("{e:?}"));
            return Err(Rerun::Failed(format!("the episode did not finish: {why}")));
        }
        let all: Vec<Fitness> = per.iter().map(|(_, f)| *f).collect();
        self.reruns.push((route.clone(), per));
        Ok(combine(score, &all))
    }
    /// The jobs of a batch: id `i` per candidate, or `i * N + r` for robot `r` of `N`.
    fn jobs(&mut self, batch: &[Genome]) -> Vec<Job> {
        let n = self.fleet.len().max(1);
        let record = self.log_dir.is_some();
        let mut jobs = Vec::new();
        for (i, genome) in batch.iter().enumerate() {
            let config = config_for(&self.plant, genome);
            let job = |id, target, pinned| Job {
                id,
                config,
                route: crate::routes::train(),
                record,
                target,
                pinned,
            };
            match self.spread {
                Spread::Free => jobs.push(job(i, None, false)),
                Spread::RoundRobin => jobs.push(job(i, Some((self.candidates + i) % n), false)),
                Spread::Every(_) => jobs.extend((0..n).map(|r| job(i * n + r, Some(r), true))),
            }
        }
        self.candidates += batch.len();
        jobs
    }

    /// One finished episode: its row, its bag, its fitness.
    fn record(&mut self, genome: &Genome, robot: usize, mut episode: Episode) -> Fitness {
        let number = self.rows.len() + 1;
        let name = self
            .fleet
            .names()
            .get(robot)
            .copied()
            .unwrap_or("/")
            .to_string();
        if let (Some(dir), Some(bag)) = (&self.log_dir, episode.bag.take()) {
            // Several robots: a folder each. The folders are made with the first bag, so
            // a run refused before its first episode leaves none.
            let dir = if self.fleet.len() > 1 {
                dir.join(folder_name(&name))
            } else {
                dir.clone()
            };
            let path = dir.join(format!("episode-{number:04}.mcap"));
            let written = match output::create_dir(&dir) {
                Err(e) => Err((format!("--log {e}"), e.to_string())),
                Ok(()) => bag
                    .bag
                    .write(&path)
                    .map_err(|e| (format!("--log {}: {e}", path.display()), e.0)),
            };
            if let Err((message, why)) = written {
                self.log_error = Some(Failure::new(message));
                let topics = self.fleet.topics(robot).cloned();
                if let Some(t) = topics {
                    self.fatal = Some((End::Failed(why), t));
                }
                self.stop.store(true, Ordering::SeqCst);
            }
        }
        if let End::Aborted(why @ Abort::Distance { .. }) = &episode.end {
            // A stop the person at the robot should hear about at once (see
            // docs/live-safety.md): the robot is now away from its start.
            eprintln!("stopped: episode {number} ({name}): {why}; zero command sent, scored unfit");
        }
        let fitness = match (&episode.end, &episode.report) {
            (End::Completed, Some(report)) => fitness_of(report),
            _ => UNFIT_PAIR,
        };
        self.timing.extend(&episode.timing);
        self.rows.push(row(
            number,
            self.generation,
            genome,
            &fitness,
            &episode,
            name,
        ));
        fitness
    }
}

/// A row of `episodes.csv`.
fn row(
    number: usize,
    generation: usize,
    genome: &Genome,
    fitness: &Fitness,
    episode: &Episode,
    robot: String,
) -> Vec<String> {
    let t = episode.timing.summary();
    let mut row = vec![number.to_string(), generation.to_string()];
    for channel in [Channel::Linear, Channel::Angular] {
        let g = genome.gains(channel);
        row.extend([g.kp, g.ki, g.kd].map(|v| format!("{v:?}")));
    }
    row.push(format!("{:?}", fitness.linear));
    row.push(format!("{:?}", fitness.angular));
    row.push(
        match episode.end {
            End::Aborted(_) => "aborted",
            _ => "completed",
        }
        .into(),
    );
    row.push(episode.limited.to_string());
    for v in [
        t.latency.median_ms,
        t.latency.max_ms,
        t.period.median_ms,
        t.period.max_ms,
        t.jitter.max_ms,
    ] {
        row.push(format!("{v:.3}"));
    }
    row.push(robot);
    row
}

/// The score of a candidate from its robots' scores: unfit on a channel if any robot was.
fn combine(score: FleetScore, all: &[Fitness]) -> Fitness {
    if all.is_empty() {
        return UNFIT_PAIR;
    }
    let pick = |f: fn(&Fitness) -> f32| -> f32 {
        let v: Vec<f32> = all.iter().map(f).collect();
        if v.iter().any(|&x| x >= UNFIT) {
            return UNFIT;
        }
        match score {
            FleetScore::Worst => v.iter().copied().fold(0.0, f32::max),
            // In f64: the sum of f32 AEs cannot overflow or lose the order of addition.
            FleetScore::Mean => {
                (v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64) as f32
            }
        }
    };
    Fitness {
        linear: pick(|f| f.linear),
        angular: pick(|f| f.angular),
    }
}

impl Objective for LiveObjective {
    fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness> {
        self.complete = true;
        if self.fatal.is_some() {
            self.complete = false;
            return vec![UNFIT_PAIR; batch.len()];
        }
        let jobs = self.jobs(batch);
        let outcome = self.fleet.run(jobs);
        if let Some(f) = outcome.fatal {
            self.stop.store(true, Ordering::SeqCst);
            self.fatal.get_or_insert(f);
            self.complete = false;
        }
        let n = self.fleet.len().max(1);
        let mut per: Vec<Vec<Fitness>> = vec![Vec::new(); batch.len()];
        let mut ran = vec![false; batch.len()];
        for Done { id, robot, episode } in outcome.done {
            let i = match self.spread {
                Spread::Every(_) => id / n,
                _ => id,
            };
            let Some(genome) = batch.get(i) else { continue };
            if let Some(r) = ran.get_mut(i) {
                *r = true;
            }
            // A configuration the controller refuses never reaches the robot: unfit.
            let f = match episode {
                Ok(ep) => self.record(genome, robot, ep),
                Err(_) => UNFIT_PAIR,
            };
            if let Some(p) = per.get_mut(i) {
                p.push(f);
            }
        }
        if ran.iter().any(|r| !r) {
            self.complete = false;
        }
        self.generation += 1;
        per.iter()
            .map(|all| match self.spread {
                Spread::Every(score) => combine(score, all),
                _ => all.first().copied().unwrap_or(UNFIT_PAIR),
            })
            .collect()
    }

    fn complete(&self) -> bool {
        self.complete
    }

    /// The winner on the first robot still in the run, from rest: what the summary,
    /// report and gains file lead with (the model's figures follow).
    fn rerun(
        &mut self,
        config: &pid_nostd::DualPidConfig<f32>,
        route: &Route,
    ) -> Option<Result<Fitness, Rerun>> {
        let Some(&first) = self.fleet.alive().first() else {
            return Some(Err(Rerun::Failed("no robot left in the run".into())));
        };
        if let (Spread::Every(score), true) = (self.spread, self.fleet.len() > 1) {
            return Some(self.rerun_every(score, config, route));
        }
        let job = Job {
            id: 0,
            config: *config,
            route: route.clone(),
            record: false,
            target: Some(first),
            pinned: true,
        };
        let mut outcome = self.fleet.run(vec![job]);
        let Some(done) = outcome.done.pop() else {
            let why = outcome
                .fatal
                .map_or("dropped".into(), |(e, _)| format!("{e:?}"));
            return Some(Err(Rerun::Failed(format!(
                "the episode did not finish: {why}"
            ))));
        };
        Some(rerun_result(&done.episode))
    }

    fn rerun_robots(&self, route: &Route) -> Vec<(String, Fitness)> {
        self.reruns
            .iter()
            .rev()
            .find(|(r, _)| r == route)
            .map(|(_, per)| per.clone())
            .unwrap_or_default()
    }
}

/// A re-run episode's AE pair, or why it has none.
fn rerun_result(episode: &Result<Episode, pid_nostd::ConfigError>) -> Result<Fitness, Rerun> {
    let ep = match episode {
        Ok(ep) => ep,
        Err(e) => return Err(Rerun::Failed(format!("invalid configuration: {e:?}"))),
    };
    match (&ep.end, &ep.report) {
        (End::Completed, Some(report)) => Ok(fitness_of(report)),
        (End::Aborted(why), _) => Err(Rerun::Stopped(format!(
            "aborted by the live safety ({why})"
        ))),
        (end, _) => Err(Rerun::Failed(format!(
            "the episode did not finish: {end:?}"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_worst_of_a_fleet_is_per_channel_and_unfit_if_any_robot_was() {
        let a = Fitness {
            linear: 1.0,
            angular: 4.0,
        };
        let b = Fitness {
            linear: 3.0,
            angular: 2.0,
        };
        let w = combine(FleetScore::Worst, &[a, b]);
        assert_eq!((w.linear, w.angular), (3.0, 4.0));
        let m = combine(FleetScore::Mean, &[a, b]);
        assert_eq!((m.linear, m.angular), (2.0, 3.0));
        let u = combine(FleetScore::Mean, &[a, UNFIT_PAIR]);
        assert_eq!((u.linear, u.angular), (UNFIT, UNFIT));
    }
}
