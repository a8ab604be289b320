//! The `husky` preset: a physical model of the Clearpath Husky A200 skid-steer base, driven
//! by motor effort.
//!
//! Model (per 50 Hz sample the efforts are held, zero-order hold):
//!
//! ```text
//! efforts      u_l = clamp(lin − ang, −1, 1),  u_r = clamp(lin + ang, −1, 1)
//! motor force  F_s = G·Kt·(u_s·V − Kt·G·v_s)/R        G = gear_ratio / wheel_radius
//! side speeds  v_l = v − ω·B/2,  v_r = v + ω·B/2     B = track_m
//! rolling      R_s = (Fc/2)·sgn(v_s) per side        Fc = Crr·m·g + 2·G·τ_f
//! translation  m·dv/dt = F_l + F_r − R_l − R_r
//! yaw          J·dω/dt = (B/2)(F_r − F_l − R_r + R_l) − M_lat
//! lateral      M_lat = μ·m·g·(L/2) · ½·(f(α_l) + f(α_r)) · sgn(ω)       L = wheelbase_m
//! slip angle   tan α_s = v_y / |v_s|,  v_y = |ω|·L/2 (each wheel's sideways speed)
//! law          f(α) = tan α / sqrt(tan²α + t0²) = v_y / sqrt(v_y² + t0²·v_s²)
//!              t0 = tan(lateral_slip_angle_ref_rad)   (default 45°: f = sin α)
//! ```
//!
//! **Skid-steer turning resistance.** Turning, each wheel's contact slides sideways at
//! `v_y = |ω|·L/2` while it rolls at its side's speed `v_s`; the tyre's lateral force
//! follows the slip angle `α = atan(v_y/|v_s|)`: about proportional to it at small angles
//! (cornering stiffness `μ·N/t0` per rad), saturating at the sliding friction `μ·N` as the
//! wheel slides sideways (Wong, *Theory of Ground Vehicles*, ch. 1, lateral force against
//! slip angle; Kozłowski & Pazderski 2004, "Modeling and control of a 4-wheel
//! skid-steering mobile robot", Int. J. Appl. Math. Comput. Sci. 14(4), lateral forces of
//! the skidding wheels). With the default t0 = 1 the force is `μ·N·sin α`: the friction
//! opposes the contact's whole velocity, the lateral slide and the rolling speed together
//! (Coulomb's law on the sliding direction with the wheel's own rolling included). Spinning
//! in place every wheel slips at `atan(L/B)` = 42.7° (f = 0.678) whatever the rate, so the
//! resistance there is Coulomb-like and has to be broken away; driving at speed the slip
//! angles are small and turning is much cheaper (0.3 m/s with 0.3 rad/s: α = 11° and 20°,
//! f = 0.20 and 0.33, 39 % of the spin's moment; differential effort 0.25 against 0.55 to
//! spin at the same 0.3 rad/s). The lateral forces cancel in the body's lateral direction
//! (symmetric footprint, centre of rotation at the centre: the centripetal force `m·v·ω`,
//! under 10 % of `μ·m·g` on the paper's routes, and the load transfer are left out), so
//! they only load the yaw.
//!
//! **Envelope.** Full effort drives a side at 1.0 m/s, so a side at speed `s` already
//! needs an effort of about `s` against the back-EMF; the turning moment comes on top. The
//! paper's test route ends at 0.7 m/s with 0.7 rad/s (outer side 0.89 m/s): it would need
//! an outer effort of 1.065 with this law (1.37 with a constant turning resistance), so
//! the outer side saturates and the robot holds 0.7 rad/s at ≈ 0.60 m/s (0.31 m/s with a
//! constant resistance). No saturating law concave in `tan α` (linear at small slip, as
//! tyres are) can do better than 1.03 there with the spin calibrated to 2.0 rad/s: the
//! test route's end lies just outside a 1.0 m/s, 2.0 rad/s skid-steer's envelope, while
//! the train route's end (0.3 m/s with 0.3 rad/s: efforts 0.09 and 0.58) and hard turns at
//! moderate speed (0.3 m/s with 0.7 rad/s: 0.89) are inside.
//!
//! The winding inductance is left out (its time constant, milliseconds, is far below the
//! sample time), and so are traction limits and longitudinal wheel slip.
//!
//! Integration: `substeps` steps per sample (1 kHz by default) of an implicit Euler step
//! in the back-EMF damping, with an exact treatment of the Coulomb terms (Karnopp's
//! stick–slip as a projection): when the friction impulse of the step can stop the
//! velocity it is set to zero, otherwise reduced by that impulse. The lateral law is split
//! by its elasticity `e = d ln f / d ln |ω|` (0 spinning in place, 1 driving straight):
//! the part `f·(1 − e)` is a Coulomb impulse in that projection, the part `f·e` a viscous
//! damping taken implicitly along with the back-EMF, so the stiff small-slip regime
//! (a yaw time constant of milliseconds at low speed) is stable and exact in steady state,
//! and the spin still sticks below breakaway. The slip-dependent coefficients (that split,
//! and how the rolling friction divides between `v` and `ω`, from the sides' directions)
//! are evaluated four times per sample (every 5 ms at the default 1 kHz) at the state
//! reached (from rest: at the state the first substep's drive gives, the direction the
//! robot starts in) and held in between: exact in steady state, a lag of at most 5 ms in
//! transients (the speed and yaw time constants are mostly 15–80 ms). Evaluating them
//! every substep changes the AE of well-damped episodes by at most 2.5 % (of loops in a
//! stick–slip limit cycle by up to 20 %) but costs 2.6 times as much. The scheme is
//! stable for any step, never chatters around zero, and coasting can only lose speed.
//!
//! Measurement: each side's travel is counted by an encoder (`encoder_counts_per_m`;
//! travel rounded to whole counts, the remainder carried over; rounding is symmetric, so
//! a spin in place measures no translation), the velocity estimate is counts per sample
//! period, and the estimate reaches the controller one sample late (plus
//! `extra_delay_samples`), as from a motor MCU reporting its previous period; optional
//! Gaussian noise on top.

use crate::command::CommandForm;
use crate::controller_setup::ControllerSetup;
use crate::delay::DelayLine;
use crate::lanes::F32s;
use crate::noise::NoiseSource;
use crate::{HuskyParams, Plant, PlantError, SAMPLE_TIME_S};
use pid_nostd::Twist;

/// Evaluations of the slip-dependent coefficients per sample (see the module docs).
const SCHEDULES_PER_SAMPLE: u16 = 4;

/// Standard gravity, m/s².
const GRAVITY_M_S2: f32 = 9.806_65;

/// The Husky physical model. Create it with [`Husky::new`]; it starts at rest.
///
/// Two DC-motor sides with back-EMF, rolling and drivetrain Coulomb friction per side, and
/// a skid-steer turning resistance from the tyres' slip angles: each wheel's lateral force
/// is `μ·N·f(α)`, `tan α = (|ω|·L/2) / |v_side|`, `f = tan α / sqrt(tan²α + t0²)` (default
/// `f = sin α`), so spinning in place (α = 42.7° at every wheel) needs far more effort than
/// turning at speed (full differential effort spins at 2.0 rad/s, 0.35 does not break a
/// spin away, while 0.3 m/s with 0.3 rad/s takes efforts 0.09 and 0.58). The paper's test
/// route's end, 0.7 m/s with 0.7 rad/s, needs an outer-side effort of 1.065: it saturates
/// and 0.7 rad/s is held at ≈ 0.60 m/s. Equations, sources, integration scheme and
/// accuracy are documented in the source of this module (`src/husky.rs`); the
/// calibration on [`HuskyParams`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Husky {
    params: HuskyParams,
    c: Coefficients,
    /// Forward velocity, m/s.
    linear_m_s: f32,
    /// Yaw rate, rad/s.
    angular_rad_s: f32,
    /// Encoder counts not yet whole (fraction of a count), left and right.
    residue_left: f32,
    residue_right: f32,
    delay: DelayLine,
    noise: NoiseSource,
    setup: ControllerSetup,
}

/// Every per-step constant, fixed by the parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Coefficients {
    substeps: u16,
    /// Substeps between evaluations of the slip-dependent coefficients.
    schedule_every: u16,
    /// Integration step, s.
    h: f32,
    /// Velocity gain per substep and unit of `(u_l + u_r)`: `h·a/m`, a = G·Kt·V/R.
    linear_drive: f32,
    /// Implicit damping factor `1 / (1 + h·2b/m)`, b = (G·Kt)²/R.
    linear_decay: f32,
    /// Velocity loss per substep of both sides' rolling friction `Fc` acting on `v`,
    /// already times `linear_decay`.
    linear_friction: f32,
    /// Yaw-rate gain per substep and unit of `(u_r − u_l)`: `h·(B/2)·a/J`.
    angular_drive: f32,
    /// `1 / (1 + h·b·B²/(2J))`.
    angular_decay: f32,
    /// `1 + h·b·B²/(2J)`.
    angular_inv_decay: f32,
    /// Yaw-rate loss per substep of both sides' rolling friction acting on `ω` (sides
    /// rolling in opposite directions: moment `(B/2)·Fc`), `h·(B/2)·Fc/J`.
    angular_friction: f32,
    /// Yaw-rate loss per substep of the lateral tyre forces at full sliding, per unit of
    /// `½(f_l + f_r)`: `h·μ·m·g·(L/2)/J`.
    lateral_friction: f32,
    /// `t0²`, t0 = `tan(lateral_slip_angle_ref_rad)`: the rolling-speed weight of the law.
    slip_ref_sq: f32,
    /// Half the wheelbase `L/2`, m: the lever of the lateral forces.
    half_wheelbase: f32,
    half_track: f32,
    counts_per_m: f32,
    /// m/s per count per sample: `1 / (counts_per_m · T)`.
    speed_per_count: f32,
    inv_track: f32,
}

impl Coefficients {
    fn new(p: &HuskyParams) -> Self {
        let h = SAMPLE_TIME_S / f32::from(p.substeps);
        let g = p.gear_ratio / p.wheel_radius_m;
        let force_per_effort =
            g * p.torque_constant_nm_per_a * p.battery_voltage_v / p.winding_resistance_ohm;
        let gk = g * p.torque_constant_nm_per_a;
        let damping = gk * gk / p.winding_resistance_ohm;
        let half_track = 0.5 * p.track_m;
        let half_wheelbase = 0.5 * p.wheelbase_m;
        let weight = p.mass_kg * GRAVITY_M_S2;
        let coulomb_force =
            p.rolling_resistance_coeff * weight + 2.0 * g * p.drivetrain_friction_nm;
        let linear_decay = 1.0 / (1.0 + h * 2.0 * damping / p.mass_kg);
        let angular_inv_decay =
            1.0 + h * damping * p.track_m * p.track_m * 0.5 / p.yaw_inertia_kg_m2;
        let angular_decay = 1.0 / angular_inv_decay;
        let slip_ref = libm::tanf(p.lateral_slip_angle_ref_rad);
        Self {
            substeps: p.substeps,
            schedule_every: (p.substeps / SCHEDULES_PER_SAMPLE).max(1),
            h,
            linear_drive: h * force_per_effort / p.mass_kg,
            linear_decay,
            linear_friction: h * coulomb_force / p.mass_kg * linear_decay,
            angular_drive: h * half_track * force_per_effort / p.yaw_inertia_kg_m2,
            angular_decay,
            angular_inv_decay,
            angular_friction: h * half_track * coulomb_force / p.yaw_inertia_kg_m2,
            lateral_friction: h * p.lateral_friction_coeff * weight * half_wheelbase
                / p.yaw_inertia_kg_m2,
            slip_ref_sq: slip_ref * slip_ref,
            half_wheelbase,
            half_track,
            counts_per_m: p.encoder_counts_per_m,
            speed_per_count: 1.0 / (p.encoder_counts_per_m * SAMPLE_TIME_S),
            inv_track: 1.0 / p.track_m,
        }
    }
}

/// A velocity after a Coulomb impulse `loss`: stuck at 0 when the impulse can stop it.
#[inline(always)]
fn coulomb<const L: usize>(velocity: F32s<L>, loss: F32s<L>) -> F32s<L> {
    let slides = velocity - velocity.sign_onto(loss);
    velocity.abs().le(loss).select(F32s::splat(0.0), slides)
}

/// -1, 0 or 1.
#[inline(always)]
fn sign<const L: usize>(x: F32s<L>) -> F32s<L> {
    let zero = F32s::splat(0.0);
    let positive = x.gt(zero).select(F32s::splat(1.0), zero);
    x.lt(zero).select(F32s::splat(-1.0), positive)
}

/// One side's part of the lateral law, given the wheels' sideways speed `vy = |ω|·L/2`,
/// the side's rolling speed `vs` and the body's forward speed `fwd`: `(coulomb, viscous)`
/// with `f = vy / sqrt(vy² + t0²·vs²)`, `e = clamp(t0²·vs·fwd / (vy² + t0²·vs²), 0, 1)`
/// (the elasticity `d ln f / d ln |ω|` at fixed `fwd`), `coulomb = f·(1 − e)` and
/// `viscous = f·e / |ω| = e·(L/2) / sqrt(vy² + t0²·vs²)`, s/m·m = s; both 0 when
/// `vy² + t0²·vs² <= 0` (computed anyway and dropped: no branch, so the lanes vectorise).
#[inline(always)]
fn lateral_side<const L: usize>(
    c: &Coefficients,
    vy: F32s<L>,
    vs: F32s<L>,
    fwd: F32s<L>,
) -> (F32s<L>, F32s<L>) {
    let d2 = vy * vy + c.slip_ref_sq * (vs * vs);
    let inv = d2.sqrt().recip();
    let e = (c.slip_ref_sq * (vs * fwd) * (inv * inv)).clamp(0.0, 1.0);
    let still = d2.le(F32s::splat(0.0));
    let zero = F32s::splat(0.0);
    (
        still.select(zero, vy * inv * (1.0 - e)),
        still.select(zero, c.half_wheelbase * inv * e),
    )
}

/// The slip-dependent coefficients, held over `schedule_every` substeps (module docs).
#[derive(Clone, Copy)]
struct Schedule<const L: usize> {
    /// Velocity loss per substep (times `linear_decay`) of the rolling friction on `v`.
    linear_loss: F32s<L>,
    /// Yaw-rate loss per substep of the Coulomb-like friction on `ω`: rolling plus the
    /// Coulomb part of the lateral law.
    angular_loss: F32s<L>,
    /// `1 / (1 + h·b·B²/(2J) + h·c_v/J)`: back-EMF and the lateral law's viscous part.
    angular_factor: F32s<L>,
}

impl<const L: usize> Schedule<L> {
    /// The coefficients at the state `(v, w)`, or, from rest, at the state the pushes give
    /// after one substep (the direction the robot starts in).
    #[inline(always)]
    fn new(c: &Coefficients, v: F32s<L>, w: F32s<L>, pushes: &Pushes<L>) -> Self {
        let zero = F32s::splat(0.0);
        let rest = v.eq(zero).and(w.eq(zero));
        let v = rest.select(pushes.linear * c.linear_decay, v);
        let w = rest.select(pushes.angular * c.angular_decay, w);
        let spin = w * c.half_track;
        let (left, right) = (v - spin, v + spin);
        // Rolling friction, Fc/2 on each side against that side's speed: on `v` when both
        // sides roll the same way, on `ω` when they roll opposite ways.
        let (sign_left, sign_right) = (sign(left), sign(right));
        let same = 0.5 * (sign_left + sign_right).abs();
        let opposite = 0.5 * (sign_right - sign_left).abs();
        let vy = w.abs() * c.half_wheelbase;
        let (coulomb_left, viscous_left) = lateral_side(c, vy, left, v);
        let (coulomb_right, viscous_right) = lateral_side(c, vy, right, v);
        let k = 0.5 * c.lateral_friction;
        Self {
            linear_loss: c.linear_friction * same,
            angular_loss: c.angular_friction * opposite + k * (coulomb_left + coulomb_right),
            angular_factor: (F32s::splat(c.angular_inv_decay) + k * (viscous_left + viscous_right))
                .recip(),
        }
    }
}

/// The velocity change per substep the held efforts drive, per lane.
struct Pushes<const L: usize> {
    linear: F32s<L>,
    angular: F32s<L>,
}

/// `x` limited to [-1, 1]; NaN becomes 0 (a broken command must not drive the motors).
#[inline]
fn effort(x: f32) -> f32 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-1.0, 1.0)
    }
}

impl Husky {
    /// Validates `params` and returns the robot at rest.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad field (see [`HuskyParams::validate`]).
    pub fn new(params: HuskyParams) -> Result<Self, PlantError> {
        params.validate()?;
        Ok(Self {
            params,
            c: Coefficients::new(&params),
            linear_m_s: 0.0,
            angular_rad_s: 0.0,
            residue_left: 0.0,
            residue_right: 0.0,
            delay: DelayLine::new(1 + usize::from(params.extra_delay_samples)),
            noise: NoiseSource::new(params.noise),
            setup: ControllerSetup::HUSKY,
        })
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &HuskyParams {
        &self.params
    }

    /// The same model with the controller setup `setup` (its `[controller]` section).
    /// The model takes motor effort, so the setup must be in effort form.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad key; `command` for velocity form.
    pub fn with_controller(mut self, setup: ControllerSetup) -> Result<Self, PlantError> {
        setup.validate()?;
        if setup.command != CommandForm::Effort {
            return Err(PlantError::Invalid {
                name: "command",
                reason: "must be \"effort\" for husky (the model takes motor effort)",
            });
        }
        self.setup = setup;
        Ok(self)
    }

    /// The controller setup the model is tuned with.
    pub fn controller_setup(&self) -> &ControllerSetup {
        &self.setup
    }

    /// The true body velocity now (not the delayed, quantized measurement): forward m/s,
    /// yaw rad/s.
    pub fn true_velocity(&self) -> Twist<f32> {
        Twist::new(self.linear_m_s, self.angular_rad_s)
    }

    /// The efforts a channel pair maps to, left and right, as the motor drivers see them.
    #[inline]
    pub fn side_efforts(command: Twist<f32>) -> (f32, f32) {
        (
            effort(effort(command.linear) - effort(command.angular)),
            effort(effort(command.linear) + effort(command.angular)),
        )
    }
}

impl Husky {
    /// The end of a sample for this plant: velocities `v`, `w` and the sides' travel in
    /// the period, to encoder counts, the velocity estimate, noise and delay.
    #[inline]
    fn measure(&mut self, v: f32, w: f32, travel_left: f32, travel_right: f32) -> Twist<f32> {
        let c = &self.c;
        self.linear_m_s = v;
        self.angular_rad_s = w;

        let counts_left = self.residue_left + travel_left * c.counts_per_m;
        let counts_right = self.residue_right + travel_right * c.counts_per_m;
        let whole_left = round_half_away(counts_left);
        let whole_right = round_half_away(counts_right);
        self.residue_left = counts_left - whole_left;
        self.residue_right = counts_right - whole_right;
        let speed_left = whole_left * c.speed_per_count;
        let speed_right = whole_right * c.speed_per_count;
        let estimate = Twist::new(
            0.5 * (speed_left + speed_right),
            (speed_right - speed_left) * c.inv_track,
        );
        let estimate = self.noise.apply(estimate);
        self.delay.push(estimate)
    }
}

/// `libm::roundf` (to the nearest whole number, halves away from zero), bit for bit, as
/// code the compiler can inline: libm's own formula, `trunc(x + copysign(0.5 − 2⁻²⁵, x))`
/// with its truncation by a mask of the significand (all 2³² inputs compared with
/// `libm::roundf` 0.2.16 once, and the test below on every 997th). An out-of-line
/// call per lane and side was a tenth of a tuner's Husky run.
#[inline(always)]
pub(crate) fn round_half_away(x: f32) -> f32 {
    let half = (0.5_f32 - 0.25 * f32::EPSILON).to_bits() | (x.to_bits() & 0x8000_0000);
    let y = x + f32::from_bits(half);
    let bits = y.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    if exponent >= 23 {
        return y;
    }
    let mask = match u32::try_from(exponent) {
        Ok(e) => !(0x007f_ffff_u32 >> e),
        Err(_) => 0x8000_0000,
    };
    f32::from_bits(bits & mask)
}

/// The substeps of one sample for `L` plants with the same coefficients `c`, lane by lane
/// the very operations of one plant, on all lanes at once (see [`F32s`]). `v`, `w` go in
/// as the state at the start of the sample and come out at its end; returns each lane's
/// travel of the left and right sides.
#[inline(always)]
fn substeps<const L: usize>(
    c: &Coefficients,
    v: &mut F32s<L>,
    w: &mut F32s<L>,
    pushes: &Pushes<L>,
) -> (F32s<L>, F32s<L>) {
    let mut travel_left = F32s::splat(0.0);
    let mut travel_right = F32s::splat(0.0);
    let mut schedule = Schedule::new(c, *v, *w, pushes);
    let mut held = c.schedule_every;
    for _ in 0..c.substeps {
        if held == 0 {
            schedule = Schedule::new(c, *v, *w, pushes);
            held = c.schedule_every;
        }
        held -= 1;
        *v = coulomb((*v + pushes.linear) * c.linear_decay, schedule.linear_loss);
        *w = coulomb(*w + pushes.angular, schedule.angular_loss) * schedule.angular_factor;
        let spin = *w * c.half_track;
        travel_left = travel_left + (*v - spin) * c.h;
        travel_right = travel_right + (*v + spin) * c.h;
    }
    (travel_left, travel_right)
}

impl Plant for Husky {
    fn reset(&mut self) {
        self.linear_m_s = 0.0;
        self.angular_rad_s = 0.0;
        self.residue_left = 0.0;
        self.residue_right = 0.0;
        self.delay.reset();
        self.noise.reset();
    }

    fn step(&mut self, command: Twist<f32>) -> Twist<f32> {
        let mut out = [Twist::new(0.0, 0.0)];
        Self::step_lanes(core::array::from_mut(self), &[command], &[true], &mut out);
        let [y] = out;
        y
    }

    /// The lanes' substeps interleaved (see `substeps`) when they share their
    /// coefficients, as a tuner's lanes do; lane by lane otherwise.
    #[inline(always)]
    fn step_lanes<const L: usize>(
        plants: &mut [Self; L],
        commands: &[Twist<f32>; L],
        active: &[bool; L],
        out: &mut [Twist<f32>; L],
    ) {
        let Some(first) = plants.first() else {
            return;
        };
        let c = first.c;
        if L > 1 && plants.iter().any(|p| p.c != c) {
            for (((plant, command), on), y) in plants.iter_mut().zip(commands).zip(active).zip(out)
            {
                let mut one = [*y];
                Self::step_lanes(core::array::from_mut(plant), &[*command], &[*on], &mut one);
                let [one] = one;
                *y = one;
            }
            return;
        }
        let mut pushes = Pushes::<L> {
            linear: F32s::splat(0.0),
            angular: F32s::splat(0.0),
        };
        let lanes = pushes.linear.0.iter_mut().zip(pushes.angular.0.iter_mut());
        for (command, (linear, angular)) in commands.iter().zip(lanes) {
            let (left, right) = Self::side_efforts(*command);
            *linear = c.linear_drive * (left + right);
            *angular = c.angular_drive * (right - left);
        }
        let mut v = F32s::<L>::splat(0.0);
        let mut w = F32s::<L>::splat(0.0);
        for ((plant, v), w) in plants.iter().zip(&mut v.0).zip(&mut w.0) {
            (*v, *w) = (plant.linear_m_s, plant.angular_rad_s);
        }
        let (travel_left, travel_right) = substeps(&c, &mut v, &mut w, &pushes);
        let (v, w, travel_left, travel_right) = (v.0, w.0, travel_left.0, travel_right.0);
        let lanes = plants.iter_mut().zip(active).zip(out);
        let ends = v.iter().zip(&w).zip(travel_left.iter().zip(&travel_right));
        for (((plant, &on), y), ((&v, &w), (&tl, &tr))) in lanes.zip(ends) {
            if on {
                *y = plant.measure(v, w, tl, tr);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::round_half_away;

    /// Bit for bit `libm::roundf` on every 997th bit pattern (4.3 million, every exponent,
    /// both signs, NaNs and infinities) and on the halves and near-halves around 0 and 1.
    #[test]
    fn round_half_away_is_libm_roundf() {
        let edges = [
            0.5_f32,
            0.49999997,
            0.50000006,
            1.5,
            2.5,
            -0.5,
            -0.49999997,
            -2.5,
        ];
        let sampled = (0..=u32::MAX).step_by(997).map(f32::from_bits);
        for x in edges.into_iter().chain(sampled) {
            assert_eq!(
                round_half_away(x).to_bits(),
                libm::roundf(x).to_bits(),
                "{:#010x}",
                x.to_bits()
            );
        }
    }
}
