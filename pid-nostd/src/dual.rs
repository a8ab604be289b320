//! The two loops of a skid-steer (or any differential-drive) base: linear and angular
//! velocity, updated together.

use crate::{ConfigError, Pid, PidConfig, Scalar};

/// A pair of values for the two motion channels, as in ROS `geometry_msgs/Twist`
/// restricted to a planar base: forward velocity and yaw rate (or their setpoints,
/// commands, efforts).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Twist<T> {
    /// Linear (forward) channel, e.g. m/s.
    pub linear: T,
    /// Angular (yaw) channel, e.g. rad/s.
    pub angular: T,
}

impl<T> Twist<T> {
    /// A twist from its two channels.
    pub const fn new(linear: T, angular: T) -> Self {
        Self { linear, angular }
    }
}

/// The setup of both loops.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct DualPidConfig<T> {
    /// The linear-velocity loop.
    pub linear: PidConfig<T>,
    /// The angular-velocity loop.
    pub angular: PidConfig<T>,
}

impl<T> DualPidConfig<T> {
    /// Both configurations with every value converted by `f` (see [`PidConfig::map`]).
    pub fn map<U>(self, f: impl Fn(T) -> U) -> DualPidConfig<U> {
        DualPidConfig {
            linear: self.linear.map(&f),
            angular: self.angular.map(&f),
        }
    }
}

/// Two independent PID loops, linear and angular, updated together.
#[derive(Clone, Copy, Debug)]
pub struct DualPid<T: Scalar> {
    /// The linear-velocity loop.
    pub linear: Pid<T>,
    /// The angular-velocity loop.
    pub angular: Pid<T>,
}

impl<T: Scalar> DualPid<T> {
    /// Validates both configurations.
    ///
    /// # Errors
    /// The first [`ConfigError`] of the linear, then the angular configuration.
    ///
    /// ```
    /// use pid_nostd::{ConfigError, DualPid, DualPidConfig, Gains, PidConfig};
    ///
    /// let good = PidConfig::new(Gains::new(1.0_f32, 0.5, 0.0), 0.02, -1.0, 1.0);
    /// let bad = PidConfig { gains: Gains::new(1.0, f32::NAN, 0.0), ..good };
    /// assert!(DualPid::new(DualPidConfig { linear: good, angular: good }).is_ok());
    /// assert_eq!(
    ///     DualPid::new(DualPidConfig { linear: good, angular: bad }).err(),
    ///     Some(ConfigError::NonFinite("ki"))
    /// );
    /// ```
    pub fn new(config: DualPidConfig<T>) -> Result<Self, ConfigError> {
        Ok(Self {
            linear: Pid::new(config.linear)?,
            angular: Pid::new(config.angular)?,
        })
    }

    /// One step of both loops: each channel is [`Pid::update`] on its own pair.
    ///
    /// ```
    /// use pid_nostd::{DualPid, DualPidConfig, Gains, PidConfig, Twist};
    ///
    /// let linear = PidConfig::new(Gains::new(1.0_f32, 0.0, 0.0), 0.02, -1.0, 1.0);
    /// let angular = PidConfig::new(Gains::new(0.5_f32, 0.0, 0.0), 0.02, -0.2, 0.2);
    /// let mut pid = DualPid::new(DualPidConfig { linear, angular })?;
    /// let effort = pid.update(Twist::new(0.5, 1.0), Twist::new(0.25, 0.0));
    /// assert_eq!(effort, Twist::new(0.25, 0.2)); // angular limited to its own range
    /// assert!(pid.angular.terms().saturated && !pid.linear.terms().saturated);
    /// # Ok::<(), pid_nostd::ConfigError>(())
    /// ```
    pub fn update(&mut self, setpoint: Twist<T>, measurement: Twist<T>) -> Twist<T> {
        Twist {
            linear: self.linear.update(setpoint.linear, measurement.linear),
            angular: self.angular.update(setpoint.angular, measurement.angular),
        }
    }

    /// [`update`](DualPid::update) with measurements that may be missing: a `None`
    /// channel holds its last output (see [`Pid::update_or_hold`]).
    pub fn update_or_hold(
        &mut self,
        setpoint: Twist<T>,
        measurement: Twist<Option<T>>,
    ) -> Twist<T> {
        Twist {
            linear: self
                .linear
                .update_or_hold(setpoint.linear, measurement.linear),
            angular: self
                .angular
                .update_or_hold(setpoint.angular, measurement.angular),
        }
    }

    /// Resets both loops (see [`Pid::reset`]).
    pub fn reset(&mut self) {
        self.linear.reset();
        self.angular.reset();
    }
}
