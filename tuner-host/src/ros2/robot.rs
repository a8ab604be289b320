//! `tuner-host ros2 robot`: a plant-model preset served as a ROS 2 robot. It takes
//! velocity commands and publishes odometry at 50 Hz in real time, or, in lockstep,
//! advances one period per command and publishes `/clock` (`rosgraph_msgs/msg/Clock`).
//!
//! The command received is the plant's own input ([`AnyPlant::step_input`]): the shaping
//! of the plant's `[controller]` section (velocity form: the accumulation, within its
//! limits) is done by the sender, as `tuner-host ros2` does it, so a lockstep episode is
//! the offline one, bit for bit, in either command form. For `morse-like` that is MORSE's
//! actuator command; for a `fopdt` in velocity form the velocity command; in effort form
//! the effort (for `husky` m/s read as motor effort, a robot with no velocity loop of its
//! own: 1.0 is full effort, about 1 m/s).

use super::link::{self, CommandSubscription, CommandType, Participant, Topics};
use super::msg::{Clock, Header, Odometry, Quaternion, Time, Twist, TwistWithCovariance};
use super::wait::{Wait, Waiter};
use pid_nostd::Twist as Velocity;
use plant_model::{AnyPlant, Plant, SAMPLE_TIME_S};
use ros2_client::Publisher;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A real-time robot stops when no command came for this long (as ROS 2's
/// `diff_drive_controller` does with its `cmd_vel_timeout`).
pub const COMMAND_TIMEOUT: Duration = Duration::from_millis(500);

/// A lockstep robot that got no command for this long publishes its odometry again (same
/// stamp), so a tuner that started late, or whose command was lost, hears from it.
pub const LOCKSTEP_REPEAT: Duration = Duration::from_millis(100);

/// The control period as a `Duration`.
const PERIOD: Duration = Duration::from_millis(20);

/// How the robot runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotSettings {
    /// One period per command, `/clock` published.
    pub lockstep: bool,
    /// The plant.
    pub plant: AnyPlant,
}

/// The pose integrated from the velocities, so odometry looks like a robot's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Pose2d {
    x_m: f64,
    y_m: f64,
    yaw_rad: f64,
}

impl Pose2d {
    fn advance(&mut self, v: Velocity<f32>) {
        let dt = f64::from(SAMPLE_TIME_S);
        let (linear, angular) = (f64::from(v.linear), f64::from(v.angular));
        self.x_m += linear * self.yaw_rad.cos() * dt;
        self.y_m += linear * self.yaw_rad.sin() * dt;
        self.yaw_rad += angular * dt;
    }
}

/// The served robot: its plant and ROS endpoints.
struct Server {
    commands: CommandSubscription,
    waiter: Waiter,
    odometry: Publisher<Odometry>,
    clock: Option<Publisher<Clock>>,
    plant: AnyPlant,
    pose: Pose2d,
    velocity: Velocity<f32>,
    _participant: Participant,
}

impl Server {
    fn step(&mut self, command: Velocity<f32>) {
        // A non-finite command stops the robot rather than poisoning its state.
        let command = if command.linear.is_finite() && command.angular.is_finite() {
            command
        } else {
            Velocity::new(0.0, 0.0)
        };
        self.velocity = self.plant.step_input(command);
        self.pose.advance(self.velocity);
    }

    fn publish(&self, stamp: Time) -> Result<(), String> {
        if let Some(clock) = &self.clock {
            clock
                .publish(Clock { clock: stamp })
                .map_err(|e| format!("cannot publish /clock: {e:?}"))?;
        }
        let yaw = self.pose.yaw_rad;
        let mut odom = Odometry {
            header: Header {
                stamp,
                frame_id: "odom".into(),
            },
            child_frame_id: "base_link".into(),
            twist: TwistWithCovariance {
                twist: Twist::planar(
                    f64::from(self.velocity.linear),
                    f64::from(self.velocity.angular),
                ),
                ..TwistWithCovariance::default()
            },
            ..Odometry::default()
        };
        odom.pose.pose.position.x = self.pose.x_m;
        odom.pose.pose.position.y = self.pose.y_m;
        odom.pose.pose.orientation = Quaternion {
            x: 0.0,
            y: 0.0,
            z: (yaw / 2.0).sin(),
            w: (yaw / 2.0).cos(),
        };
        self.odometry
            .publish(odom)
            .map_err(|e| format!("cannot publish odometry: {e:?}"))
    }
}

/// A command as the robot takes it: its stamp (`None` for `Twist`) and the velocity.
type Received = (Option<Time>, Velocity<f32>);

/// The next command received, as the plant's `f32`s (the f64 a sender wrote from an f32
/// converts back exactly).
fn take_command(commands: &CommandSubscription) -> Result<Option<Received>, String> {
    Ok(commands
        .take()?
        .map(|(stamp, t)| (stamp, Velocity::new(t.linear.x as f32, t.angular.z as f32))))
}

/// Serves `settings.plant` on `topics` until `stop` is set.
///
/// # Errors
/// DDS could not start, refused a topic, or failed to publish.
pub fn serve(topics: &Topics, settings: RobotSettings, stop: &AtomicBool) -> Result<(), String> {
    let mut participant = Participant::join(topics.domain_id, "evopid_robot")?;
    let commands = CommandSubscription::new(&mut participant, topics)?;
    let waiter = Waiter::for_commands(&commands)?;
    let odometry = participant.publisher(&topics.odom, "nav_msgs", "Odometry")?;
    let clock = if settings.lockstep {
        Some(participant.publisher("/clock", "rosgraph_msgs", "Clock")?)
    } else {
        None
    };
    let mut plant = settings.plant;
    plant.reset();
    let mut server = Server {
        commands,
        waiter,
        odometry,
        clock,
        plant,
        pose: Pose2d::default(),
        velocity: Velocity::new(0.0, 0.0),
        _participant: participant,
    };
    if settings.lockstep {
        lockstep(&mut server, topics.cmd_type, stop)
    } else {
        real_time(&mut server, stop)
    }
}

/// 50 Hz on the wall clock: each period takes the newest command (held while none
/// comes, zero after [`COMMAND_TIMEOUT`]), steps the plant and publishes odometry.
fn real_time(server: &mut Server, stop: &AtomicBool) -> Result<(), String> {
    let mut command = Velocity::new(0.0, 0.0);
    let mut last_command_at = Instant::now();
    let mut next_tick = Instant::now();
    while !stop.load(Ordering::SeqCst) {
        while let Some((_, c)) = take_command(&server.commands)? {
            command = c;
            last_command_at = Instant::now();
        }
        if last_command_at.elapsed() > COMMAND_TIMEOUT {
            command = Velocity::new(0.0, 0.0);
        }
        server.step(command);
        server.publish(Time::from_nanos(link::wall_time_ns()))?;
        next_tick += PERIOD;
        let now = Instant::now();
        if next_tick > now {
            std::thread::sleep(next_tick - now);
        } else if now - next_tick > PERIOD {
            // Fell more than a period behind (machine stalled): start the grid again
            // rather than publishing a burst.
            next_tick = now;
        }
    }
    Ok(())
}

/// Simulated time: starts at 0, advances one period per command that answers the
/// current time (its stamp equal to the last odometry's; any `Twist` command, which has
/// no stamp), and repeats the odometry while no such command comes.
fn lockstep(server: &mut Server, cmd_type: CommandType, stop: &AtomicBool) -> Result<(), String> {
    let period_ns = PERIOD.as_nanos() as u64;
    let mut now_ns: u64 = 0;
    server.publish(Time::from_nanos(now_ns))?;
    let mut skipped = 0;
    loop {
        let deadline = Instant::now() + LOCKSTEP_REPEAT;
        let got = {
            let commands = &server.commands;
            server
                .waiter
                .wait(deadline, stop, &mut skipped, || take_command(commands))?
        };
        match got {
            Wait::Got((stamp, command), _) => {
                let answers_now = match (cmd_type, stamp) {
                    (CommandType::TwistStamped, Some(s)) => s.as_nanos() == now_ns,
                    _ => true,
                };
                if answers_now {
                    server.step(command);
                    now_ns += period_ns;
                    server.publish(Time::from_nanos(now_ns))?;
                }
            }
            Wait::Timeout => server.publish(Time::from_nanos(now_ns))?,
            Wait::Interrupted => return Ok(()),
        }
    }
}
