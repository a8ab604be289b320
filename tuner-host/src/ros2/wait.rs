//! Waiting for a sample without spinning: DDS wakes a `mio` poll when data arrives, and
//! the wait ends at a deadline or when the stop flag (Ctrl-C) is set.

use super::link::CommandSubscription;
use super::msg::Odometry;
use ros2_client::rustdds::mio::{Events, Poll, PollOpt, Ready, Token};
use ros2_client::Subscription;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How often a wait looks at the stop flag (Ctrl-C), at most.
const STOP_CHECK: Duration = Duration::from_millis(20);

/// Blocks on one subscription until a sample arrives, a deadline passes or a stop flag is
/// set, without spinning: DDS wakes the poll when data arrives.
pub struct Waiter {
    poll: Poll,
    events: Events,
}

impl std::fmt::Debug for Waiter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Waiter").finish_non_exhaustive()
    }
}

/// How a wait ended.
#[derive(Debug)]
pub enum Wait<T> {
    /// A sample, and when it was taken.
    Got(T, Instant),
    /// The deadline passed first.
    Timeout,
    /// The stop flag was set.
    Interrupted,
}

impl Waiter {
    /// A waiter on the odometry subscription `odometry`.
    ///
    /// # Errors
    /// The OS poll could not be created.
    pub fn for_odometry(odometry: &Subscription<Odometry>) -> Result<Self, String> {
        let poll = Poll::new().map_err(|e| format!("poll: {e}"))?;
        poll.register(odometry, Token(0), Ready::readable(), PollOpt::edge())
            .map_err(|e| format!("poll: {e}"))?;
        Ok(Self {
            poll,
            events: Events::with_capacity(4),
        })
    }

    /// A waiter on the command subscription `commands`.
    ///
    /// # Errors
    /// The OS poll could not be created.
    pub fn for_commands(commands: &CommandSubscription) -> Result<Self, String> {
        let poll = Poll::new().map_err(|e| format!("poll: {e}"))?;
        commands
            .register(&poll, Token(0))
            .map_err(|e| format!("poll: {e}"))?;
        Ok(Self {
            poll,
            events: Events::with_capacity(4),
        })
    }

    /// Waits until `take` gives a sample (the newest of those waiting; how many older
    /// ones were passed over is added to `skipped`), `deadline` passes or `stop` is set.
    ///
    /// # Errors
    /// `take` failed.
    pub fn wait<T>(
        &mut self,
        deadline: Instant,
        stop: &AtomicBool,
        skipped: &mut usize,
        mut take: impl FnMut() -> Result<Option<T>, String>,
    ) -> Result<Wait<T>, String> {
        loop {
            // The stop flag first: a robot whose odometry never pauses must not keep a
            // Ctrl-C waiting.
            if stop.load(Ordering::SeqCst) {
                return Ok(Wait::Interrupted);
            }
            // Edge-triggered: drain everything before sleeping again.
            let mut newest = None;
            while let Some(sample) = take()? {
                if newest.is_some() {
                    *skipped += 1;
                }
                newest = Some(sample);
            }
            if let Some(sample) = newest {
                return Ok(Wait::Got(sample, Instant::now()));
            }
            let now = Instant::now();
            if now >= deadline {
                return Ok(Wait::Timeout);
            }
            let timeout = (deadline - now).min(STOP_CHECK);
            self.poll
                .poll(&mut self.events, Some(timeout))
                .map_err(|e| format!("poll: {e}"))?;
        }
    }
}
