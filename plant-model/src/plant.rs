//! The plant interface, and the four presets behind one type.

use crate::controller_setup::ControllerSetup;
use crate::PlantError;
use crate::{
    Fopdt, FopdtParams, Husky, HuskyParams, MorseLike, MorseLikeParams, Sopdt, SopdtParams,
};
use pid_nostd::Twist;

/// A discrete-time plant sampled at 50 Hz.
pub trait Plant {
    /// Back to rest: all velocities 0, delay lines empty, noise restarted from its seed.
    fn reset(&mut self);

    /// Holds `command` over one control period (zero-order hold) and returns the
    /// measurement at its end.
    fn step(&mut self, command: Twist<f32>) -> Twist<f32>;

    /// One period of `L` plants in lockstep (the lanes of
    /// [`run_episodes`](crate::run_episodes)): for each lane whose `active` is `true`,
    /// `out[i] = plants[i].step(commands[i])` exactly, bit for bit; inactive lanes are
    /// left untouched (plant and `out`). The default steps the lanes one after the other;
    /// a preset overrides it to interleave the lanes' arithmetic (independent chains the
    /// processor can overlap or vectorise) without changing any lane's operations.
    fn step_lanes<const L: usize>(
        plants: &mut [Self; L],
        commands: &[Twist<f32>; L],
        active: &[bool; L],
        out: &mut [Twist<f32>; L],
    ) where
        Self: Sized,
    {
        for (((plant, &command), &on), y) in plants.iter_mut().zip(commands).zip(active).zip(out) {
            if on {
                *y = plant.step(command);
            }
        }
    }
}

impl<P: Plant + ?Sized> Plant for &mut P {
    fn reset(&mut self) {
        (**self).reset();
    }

    fn step(&mut self, command: Twist<f32>) -> Twist<f32> {
        (**self).step(command)
    }
}

/// Any of the four presets, chosen at run time (by name on the host's command line).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyPlant {
    /// The physical Husky model (effort in, velocity out).
    Husky(Husky),
    /// The MORSE-like kinematic plant with accumulated command (the paper's setting).
    MorseLike(MorseLike),
    /// First order plus dead time on both channels.
    Fopdt(Fopdt),
    /// Second order (two lags) plus dead time on both channels.
    Sopdt(Sopdt),
}

impl AnyPlant {
    /// The preset names [`AnyPlant::preset`] knows.
    pub const PRESETS: [&'static str; 4] = ["husky", "morse-like", "fopdt", "sopdt"];

    /// The preset `name` (`"husky"`, `"morse-like"`, `"fopdt"` or `"sopdt"`) with its default
    /// parameters, or `None` for another name.
    pub fn preset(name: &str) -> Option<AnyPlant> {
        match name {
            "husky" => Husky::new(HuskyParams::default()).ok().map(Self::Husky),
            "morse-like" => MorseLike::new(MorseLikeParams::default())
                .ok()
                .map(Self::MorseLike),
            "fopdt" => Fopdt::new(FopdtParams::default(), FopdtParams::default())
                .ok()
                .map(Self::Fopdt),
            "sopdt" => Sopdt::new(SopdtParams::default(), SopdtParams::default())
                .ok()
                .map(Self::Sopdt),
            _ => None,
        }
    }

    /// The preset name of this plant, as accepted by [`AnyPlant::preset`].
    pub fn name(&self) -> &'static str {
        match self {
            Self::Husky(_) => "husky",
            Self::MorseLike(_) => "morse-like",
            Self::Fopdt(_) => "fopdt",
            Self::Sopdt(_) => "sopdt",
        }
    }

    /// The controller setup this plant is tuned with (its `[controller]` section; the
    /// preset's own unless [`AnyPlant::with_controller`] set another).
    pub fn controller_setup(&self) -> ControllerSetup {
        match self {
            Self::Husky(p) => *p.controller_setup(),
            Self::MorseLike(p) => *p.controller_setup(),
            Self::Fopdt(p) => *p.controller_setup(),
            Self::Sopdt(p) => *p.controller_setup(),
        }
    }

    /// The same plant with the controller setup `setup`.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad key, or `command` for a form the
    /// preset cannot take (`husky` takes effort, `morse-like` accumulates velocity).
    pub fn with_controller(self, setup: ControllerSetup) -> Result<Self, PlantError> {
        Ok(match self {
            Self::Husky(p) => Self::Husky(p.with_controller(setup)?),
            Self::MorseLike(p) => Self::MorseLike(p.with_controller(setup)?),
            Self::Fopdt(p) => Self::Fopdt(p.with_controller(setup)?),
            Self::Sopdt(p) => Self::Sopdt(p.with_controller(setup)?),
        })
    }

    /// One period with `command` as the plant's own input, past the controller setup's
    /// command shaping: what a robot served on ROS 2 does with the `cmd_vel` it receives
    /// (the sender shaped it). In effort form the same as [`Plant::step`].
    pub fn step_input(&mut self, command: Twist<f32>) -> Twist<f32> {
        match self {
            Self::Husky(p) => p.step(command),
            Self::MorseLike(p) => p.step_velocity_command(command),
            Self::Fopdt(p) => p.step_input(command),
            Self::Sopdt(p) => p.step_input(command),
        }
    }
}

impl Plant for AnyPlant {
    fn reset(&mut self) {
        match self {
            Self::Husky(p) => p.reset(),
            Self::MorseLike(p) => p.reset(),
            Self::Fopdt(p) => p.reset(),
            Self::Sopdt(p) => p.reset(),
        }
    }

    fn step(&mut self, command: Twist<f32>) -> Twist<f32> {
        match self {
            Self::Husky(p) => p.step(command),
            Self::MorseLike(p) => p.step(command),
            Self::Fopdt(p) => p.step(command),
            Self::Sopdt(p) => p.step(command),
        }
    }
}

impl From<Husky> for AnyPlant {
    fn from(p: Husky) -> Self {
        Self::Husky(p)
    }
}

impl From<MorseLike> for AnyPlant {
    fn from(p: MorseLike) -> Self {
        Self::MorseLike(p)
    }
}

impl From<Fopdt> for AnyPlant {
    fn from(p: Fopdt) -> Self {
        Self::Fopdt(p)
    }
}

impl From<Sopdt> for AnyPlant {
    fn from(p: Sopdt) -> Self {
        Self::Sopdt(p)
    }
}
