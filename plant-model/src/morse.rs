//! The `morse-like` preset: the plant the paper actually tuned on, as read in SPEC §1.
//!
//! MORSE's kinematic `v_omega` actuator sets the robot's velocity to the last command it
//! received; the paper's state machine *accumulated* the PID output into that command
//! (`command += PID(e)`). Per 50 Hz sample `k`, with the PID output `u_k`:
//!
//! ```text
//! c_k      = c_{k−1} + u_k                      accumulated velocity command
//! target_k = c_{k−d}                            d = extra_delay_samples
//! v_{k+1}  = v_k + clamp(α·(target_k − v_k), ±a_max·T)
//!            α = 1 − exp(−T/lag_time_constant_s) (1 when the lag is 0)
//! y_{k+1}  = v_{k+1}                            exact odometry, optional noise
//! ```
//!
//! With lag 0, no extra delay and no acceleration limit, `y_{k+1} = c_k`: the velocity of
//! a period is the command of the period before (MORSE's one frame late), and a P-only
//! controller gives `e_{k+1} = (1 − kp)·e_k`.

use crate::command::{CommandForm, CommandShaper};
use crate::controller_setup::ControllerSetup;
use crate::delay::{DelayLine, MAX_DELAY_SAMPLES};
use crate::error::{at_most, non_negative, positive_or_inf, PlantError};
use crate::noise::{NoiseSource, SensorNoise};
use crate::{Plant, SAMPLE_TIME_S};
use pid_nostd::Twist;

/// Parameters of the [`MorseLike`] plant.
///
/// Defaults: the Husky diff-drive controller's acceleration limits
/// (`husky_control/config/control.yaml`: 3.0 m/s², 6.0 rad/s²), a short lag of one frame
/// (0.02 s), and 3 extra samples of delay (80 ms from command to measured velocity in
/// all). The delay is **calibrated**, not measured: with it the paper's experiment 2 lands
/// within ±40 % of the paper's AE train (paper: linear 0.0312, angular 0.0253; here 0.0267
/// and 0.0200–0.0201 for seeds 1–3, with k_p ≈ 0.12 and 0.17 against the paper's
/// 0.08–0.12), and k_i collapses as in the paper (see the README's reproduction of
/// Table 3). A latency of that order is what a ROS topic round trip through MORSE's
/// frames plausibly adds.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct MorseLikeParams {
    /// Time constant of the first-order lag from command to velocity, s (>= 0; 0 = none).
    pub lag_time_constant_s: f32,
    /// Samples between the accumulated command and the velocity target beyond the
    /// inherent one frame (<= 63).
    pub extra_delay_samples: u8,
    /// Largest change of linear velocity, m/s² (> 0; `inf` for no limit).
    pub max_linear_accel_m_s2: f32,
    /// Largest change of yaw rate, rad/s² (> 0; `inf` for no limit).
    pub max_angular_accel_rad_s2: f32,
    /// Sensor noise on the measured velocities (off by default).
    pub noise: SensorNoise,
}

impl Default for MorseLikeParams {
    fn default() -> Self {
        Self {
            lag_time_constant_s: 0.02,
            extra_delay_samples: 3,
            max_linear_accel_m_s2: 3.0,
            max_angular_accel_rad_s2: 6.0,
            noise: SensorNoise::new(0.0, 0.0, 0),
        }
    }
}

impl MorseLikeParams {
    /// The idealised kinematic actuator: no lag, no extra delay, no acceleration limit.
    /// The velocity of each period is exactly the command of the period before.
    pub const IDEAL: Self = Self {
        lag_time_constant_s: 0.0,
        extra_delay_samples: 0,
        max_linear_accel_m_s2: f32::INFINITY,
        max_angular_accel_rad_s2: f32::INFINITY,
        noise: SensorNoise::new(0.0, 0.0, 0),
    };

    /// Checks every field.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad field.
    pub fn validate(&self) -> Result<(), PlantError> {
        non_negative(self.lag_time_constant_s, "lag_time_constant_s")?;
        at_most(
            usize::from(self.extra_delay_samples),
            MAX_DELAY_SAMPLES - 1,
            "extra_delay_samples",
            "must be <= 63",
        )?;
        positive_or_inf(self.max_linear_accel_m_s2, "max_linear_accel_m_s2")?;
        positive_or_inf(self.max_angular_accel_rad_s2, "max_angular_accel_rad_s2")?;
        self.noise.validate()
    }
}

/// The MORSE-like kinematic plant with an accumulating command. Starts at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorseLike {
    params: MorseLikeParams,
    /// Lag factor per sample, `1 − exp(−T/τ)`.
    alpha: f32,
    /// Largest velocity change per sample, linear and angular.
    max_step: Twist<f32>,
    /// The accumulated command (`c_k = c_{k−1} + u_k`, unlimited by default).
    command: CommandShaper,
    /// The velocity command of the last period (accumulated or told).
    told: Twist<f32>,
    setup: ControllerSetup,
    velocity: Twist<f32>,
    delay: DelayLine,
    noise: NoiseSource,
}

impl MorseLike {
    /// Validates `params` and returns the plant at rest.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad field.
    pub fn new(params: MorseLikeParams) -> Result<Self, PlantError> {
        params.validate()?;
        let alpha = if params.lag_time_constant_s > 0.0 {
            1.0 - libm::expf(-SAMPLE_TIME_S / params.lag_time_constant_s)
        } else {
            1.0
        };
        Ok(Self {
            params,
            alpha,
            max_step: Twist::new(
                params.max_linear_accel_m_s2 * SAMPLE_TIME_S,
                params.max_angular_accel_rad_s2 * SAMPLE_TIME_S,
            ),
            command: CommandShaper::new(ControllerSetup::MORSE.command_limits()),
            told: Twist::new(0.0, 0.0),
            setup: ControllerSetup::MORSE,
            velocity: Twist::new(0.0, 0.0),
            delay: DelayLine::new(usize::from(params.extra_delay_samples)),
            noise: NoiseSource::new(params.noise),
        })
    }

    /// The parameters the plant was built from.
    pub fn params(&self) -> &MorseLikeParams {
        &self.params
    }

    /// The accumulated velocity command (what MORSE's actuator was last told).
    pub fn command(&self) -> Twist<f32> {
        self.told
    }

    /// The same plant with the controller setup `setup` (its `[controller]` section),
    /// which must be in velocity form: the plant accumulates the controller's output into
    /// its velocity command, within the setup's limits.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad key; `command` for effort form.
    pub fn with_controller(mut self, setup: ControllerSetup) -> Result<Self, PlantError> {
        setup.validate()?;
        if setup.command != CommandForm::Velocity {
            return Err(PlantError::Invalid {
                name: "command",
                reason: "must be \"velocity\" for morse-like (it accumulates its command)",
            });
        }
        self.setup = setup;
        self.command = CommandShaper::new(setup.command_limits());
        Ok(self)
    }

    /// The controller setup the plant is tuned with.
    pub fn controller_setup(&self) -> &ControllerSetup {
        &self.setup
    }

    /// The true velocity now.
    pub fn velocity(&self) -> Twist<f32> {
        self.velocity
    }
}

/// `v` moved toward `target` by the lag, the move limited to `±max_step`.
#[inline]
fn approach(v: f32, target: f32, alpha: f32, max_step: f32) -> f32 {
    let change = alpha * (target - v);
    // Comparisons, not `clamp`: `max_step` may be +inf, and a NaN must pass through (to be
    // reported as divergence), not panic or be replaced by a limit.
    let limited = if change > max_step {
        max_step
    } else if change < -max_step {
        -max_step
    } else {
        change
    };
    v + limited
}

impl Plant for MorseLike {
    fn reset(&mut self) {
        self.command.reset();
        self.told = Twist::new(0.0, 0.0);
        self.velocity = Twist::new(0.0, 0.0);
        self.delay.reset();
        self.noise.reset();
    }

    #[inline]
    fn step(&mut self, command: Twist<f32>) -> Twist<f32> {
        let velocity = self.command.next(command);
        self.advance(velocity)
    }
}

impl MorseLike {
    /// One period with the velocity command set to `velocity` instead of accumulated:
    /// MORSE's actuator as a ROS robot sees it, the accumulation being done by whoever
    /// sends the command (`tuner-host ros2`). Feeding it the running sum of the PID
    /// outputs, added in `f32` in the same order, gives exactly [`Plant::step`]'s result.
    pub fn step_velocity_command(&mut self, velocity: Twist<f32>) -> Twist<f32> {
        self.advance(velocity)
    }

    /// The period under the velocity command `command`: delay, lag and acceleration limit.
    fn advance(&mut self, command: Twist<f32>) -> Twist<f32> {
        self.told = command;
        let target = self.delay.push(command);
        self.velocity = Twist::new(
            approach(
                self.velocity.linear,
                target.linear,
                self.alpha,
                self.max_step.linear,
            ),
            approach(
                self.velocity.angular,
                target.angular,
                self.alpha,
                self.max_step.angular,
            ),
        );
        self.noise.apply(self.velocity)
    }
}
