//! The C view of the configuration, the values and the telemetry: `#[repr(C)]` structs of
//! `float` and `uint32_t`, so any bits C writes are a valid value here, and the
//! conversions to and from `pid-nostd`'s types.
//!
//! Enumerations are `uint32_t` fields with `PID_*` constants (a Rust `enum` would make an
//! out-of-range value from C undefined behaviour); an unknown value is refused with
//! `PID_ERROR_UNKNOWN_VALUE` and the field's code. The zero value of each is the default.

use crate::error::{
    PID_CHANNEL_ANGULAR, PID_ERROR_UNKNOWN_VALUE, PID_FIELD_ANTI_WINDUP, PID_FIELD_DERIVATIVE_ON,
};
use pid_nostd::{AntiWindup, DerivativeOn, DualPidConfig, Gains, PidConfig, Terms, Twist};

/// `anti_windup`: direction-aware conditional integration (the default).
pub const PID_ANTI_WINDUP_CONDITIONAL: u32 = 0;
/// `anti_windup`: back-calculation with time constant `tracking_time_s`.
pub const PID_ANTI_WINDUP_BACK_CALCULATION: u32 = 1;
/// `anti_windup`: none beyond the integrator limits (for comparisons only).
pub const PID_ANTI_WINDUP_NONE: u32 = 2;

/// `derivative_on`: the D term differentiates −measurement (the default, no setpoint kick).
pub const PID_DERIVATIVE_ON_MEASUREMENT: u32 = 0;
/// `derivative_on`: the D term differentiates the error.
pub const PID_DERIVATIVE_ON_ERROR: u32 = 1;

/// The three gains, parallel form `u = kp·e + ki·∫e dt + kd·de/dt`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGainsF32 {
    /// Proportional gain (≥ 0).
    pub kp: f32,
    /// Integral gain, per second (≥ 0).
    pub ki: f32,
    /// Derivative gain, seconds (≥ 0).
    pub kd: f32,
}

/// One loop's whole setup: `pid-nostd`'s `PidConfig<f32>` field for field. Fill it with
/// `pid_config_new` and change what differs from the defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidConfigF32 {
    /// The gains.
    pub gains: PidGainsF32,
    /// Time between two updates, s (> 0); 0.02 for 50 Hz.
    pub sample_time_s: f32,
    /// Lowest output (inclusive).
    pub output_min: f32,
    /// Highest output (inclusive); equal to `output_min` pins the output.
    pub output_max: f32,
    /// Lowest value of the integral term, output units. Default: `output_min`.
    pub integral_min: f32,
    /// Highest value of the integral term, output units. Default: `output_max`.
    pub integral_max: f32,
    /// `PID_ANTI_WINDUP_CONDITIONAL` (default), `_BACK_CALCULATION` or `_NONE`.
    pub anti_windup: u32,
    /// Back-calculation's tracking time constant, s (> 0); ignored by the other schemes.
    pub tracking_time_s: f32,
    /// `PID_DERIVATIVE_ON_MEASUREMENT` (default) or `PID_DERIVATIVE_ON_ERROR`.
    pub derivative_on: u32,
    /// Time constant of the D term's low-pass filter, s (≥ 0; 0 = no filter).
    pub derivative_filter_s: f32,
    /// Setpoint weight `b` of the P term `kp·(b·r − y)`. Default: 1.
    pub setpoint_weight: f32,
    /// Feed-forward gain on the setpoint. Default: 0.
    pub feed_forward: f32,
    /// Largest output change per second (> 0), or 0 (the default) for no slew limit.
    pub output_rate_limit: f32,
}

/// Both loops of a skid-steer base.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualPidConfigF32 {
    /// The linear-velocity loop.
    pub linear: PidConfigF32,
    /// The angular-velocity loop.
    pub angular: PidConfigF32,
}

/// A value per motion channel: forward velocity and yaw rate (or their setpoints,
/// measurements, efforts).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PidTwistF32 {
    /// Linear (forward) channel, e.g. m/s.
    pub linear: f32,
    /// Angular (yaw) channel, e.g. rad/s.
    pub angular: f32,
}

/// The terms behind the last output, and the controller's state that telemetry wants.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PidTermsF32 {
    /// Proportional term `kp·(b·r − y)`.
    pub p: f32,
    /// Integral term that entered the last output.
    pub i: f32,
    /// Derivative term, after its filter.
    pub d: f32,
    /// Feed-forward term.
    pub ff: f32,
    /// The output returned (after the limits and the slew limit).
    pub output: f32,
    /// The integral term the next update starts from.
    pub integral: f32,
    /// 1 when the output was limited (`output != p + i + d + ff`), else 0.
    pub saturated: u32,
}

impl From<PidGainsF32> for Gains<f32> {
    fn from(g: PidGainsF32) -> Self {
        Gains::new(g.kp, g.ki, g.kd)
    }
}

impl From<Gains<f32>> for PidGainsF32 {
    fn from(g: Gains<f32>) -> Self {
        Self {
            kp: g.kp,
            ki: g.ki,
            kd: g.kd,
        }
    }
}

impl From<PidTwistF32> for Twist<f32> {
    fn from(t: PidTwistF32) -> Self {
        Twist::new(t.linear, t.angular)
    }
}

impl From<Twist<f32>> for PidTwistF32 {
    fn from(t: Twist<f32>) -> Self {
        Self {
            linear: t.linear,
            angular: t.angular,
        }
    }
}

impl PidTermsF32 {
    pub(crate) fn new(terms: Terms<f32>, integral: f32) -> Self {
        Self {
            p: terms.p,
            i: terms.i,
            d: terms.d,
            ff: terms.ff,
            output: terms.output,
            integral,
            saturated: u32::from(terms.saturated),
        }
    }
}

/// The `pid-nostd` configuration, or the status code of an enumeration field that holds
/// no known value (`PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ANTI_WINDUP`, ...); the other
/// fields are `Pid::new`'s to check. `tracking_time_s` is dropped unless back-calculation
/// uses it, and an `output_rate_limit` of 0 is `None`.
impl TryFrom<PidConfigF32> for PidConfig<f32> {
    type Error = i32;

    fn try_from(c: PidConfigF32) -> Result<Self, i32> {
        let anti_windup = match c.anti_windup {
            PID_ANTI_WINDUP_CONDITIONAL => AntiWindup::Conditional,
            PID_ANTI_WINDUP_BACK_CALCULATION => AntiWindup::BackCalculation {
                tracking_time_s: c.tracking_time_s,
            },
            PID_ANTI_WINDUP_NONE => AntiWindup::None,
            _ => return Err(PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ANTI_WINDUP),
        };
        let derivative_on = match c.derivative_on {
            PID_DERIVATIVE_ON_MEASUREMENT => DerivativeOn::Measurement,
            PID_DERIVATIVE_ON_ERROR => DerivativeOn::Error,
            _ => return Err(PID_ERROR_UNKNOWN_VALUE | PID_FIELD_DERIVATIVE_ON),
        };
        Ok(PidConfig {
            gains: c.gains.into(),
            sample_time_s: c.sample_time_s,
            output_min: c.output_min,
            output_max: c.output_max,
            integral_min: c.integral_min,
            integral_max: c.integral_max,
            anti_windup,
            derivative_on,
            derivative_filter_s: c.derivative_filter_s,
            setpoint_weight: c.setpoint_weight,
            feed_forward: c.feed_forward,
            // 0 is "none" in C (a zeroed field); `pid-nostd` refuses `Some(0)` anyway.
            output_rate_limit: (c.output_rate_limit != 0.0).then_some(c.output_rate_limit),
        })
    }
}

impl From<PidConfig<f32>> for PidConfigF32 {
    fn from(c: PidConfig<f32>) -> Self {
        let (anti_windup, tracking_time_s) = match c.anti_windup {
            AntiWindup::Conditional => (PID_ANTI_WINDUP_CONDITIONAL, 0.0),
            AntiWindup::BackCalculation { tracking_time_s } => {
                (PID_ANTI_WINDUP_BACK_CALCULATION, tracking_time_s)
            }
            AntiWindup::None => (PID_ANTI_WINDUP_NONE, 0.0),
        };
        Self {
            gains: c.gains.into(),
            sample_time_s: c.sample_time_s,
            output_min: c.output_min,
            output_max: c.output_max,
            integral_min: c.integral_min,
            integral_max: c.integral_max,
            anti_windup,
            tracking_time_s,
            derivative_on: match c.derivative_on {
                DerivativeOn::Measurement => PID_DERIVATIVE_ON_MEASUREMENT,
                DerivativeOn::Error => PID_DERIVATIVE_ON_ERROR,
            },
            derivative_filter_s: c.derivative_filter_s,
            setpoint_weight: c.setpoint_weight,
            feed_forward: c.feed_forward,
            output_rate_limit: c.output_rate_limit.unwrap_or(0.0),
        }
    }
}

impl DualPidConfigF32 {
    /// Both configurations, or the first bad field's code (angular ones marked).
    pub(crate) fn to_rust(self) -> Result<DualPidConfig<f32>, i32> {
        Ok(DualPidConfig {
            linear: self.linear.try_into()?,
            angular: self
                .angular
                .try_into()
                .map_err(|code: i32| code | PID_CHANNEL_ANGULAR)?,
        })
    }
}

impl From<DualPidConfig<f32>> for DualPidConfigF32 {
    fn from(c: DualPidConfig<f32>) -> Self {
        Self {
            linear: c.linear.into(),
            angular: c.angular.into(),
        }
    }
}
