//! `L` identical [`Fopdt`] plants as a structure of arrays, for the lanes of
//! [`run_episodes_ae`](crate::run_episodes_ae): a tuner runs one plant per candidate, all
//! with the same parameters, so the lanes share the coefficients and the dead time, and
//! each slot of the input history holds all `L` lanes' inputs side by side. Every lane
//! does exactly [`Fopdt::step`]'s operations in its order (`a·y + b·u`, then `+ b'·u'`
//! for a fractional dead time), so its bits are those of its own plant.

use crate::dead_time::HISTORY_LEN;
use crate::episode::LanePlants;
use crate::fopdt::Channel;
use crate::lanes::blend;
use crate::Fopdt;
use pid_nostd::Twist;

/// One channel of `L` lanes.
#[derive(Clone, Copy, Debug)]
struct ChannelLanes<const L: usize> {
    a: f32,
    b_whole: f32,
    b_fraction: f32,
    /// Whole samples of dead time, `<= 63` (`<= 62` with a fraction: validated).
    whole: usize,
    y: [f32; L],
    /// The last [`HISTORY_LEN`] inputs of every lane; `history[newest]` is the newest.
    history: [[f32; L]; HISTORY_LEN],
}

impl<const L: usize> ChannelLanes<L> {
    fn new(c: &Channel) -> Self {
        Self {
            a: c.a,
            b_whole: c.b_whole,
            b_fraction: c.b_fraction,
            whole: c.dead_time.whole,
            y: [0.0; L],
            history: [[0.0; L]; HISTORY_LEN],
        }
    }

    fn same_plant(c: &Channel, d: &Channel) -> bool {
        // Bits, not values: the lanes must do the very same operations.
        c.a.to_bits() == d.a.to_bits()
            && c.b_whole.to_bits() == d.b_whole.to_bits()
            && c.b_fraction.to_bits() == d.b_fraction.to_bits()
            && c.dead_time.whole == d.dead_time.whole
    }

    /// `Channel::step` on every lane; `newest` is the slot the inputs `u` go to.
    #[inline(always)]
    fn step(&mut self, newest: usize, u: [f32; L], active: &[bool; L]) -> [f32; L] {
        // `InputHistory::back`: 0 beyond the history.
        let back = |h: &[[f32; L]; HISTORY_LEN], samples: usize| {
            if samples >= HISTORY_LEN {
                return [0.0; L];
            }
            h.get((newest + HISTORY_LEN - samples) % HISTORY_LEN)
                .copied()
                .unwrap_or([0.0; L])
        };
        if let Some(slot) = self.history.get_mut(newest) {
            *slot = u;
        }
        let whole = back(&self.history, self.whole);
        let mut y = [0.0; L];
        for ((y, &old), &w) in y.iter_mut().zip(&self.y).zip(&whole) {
            *y = self.a * old + self.b_whole * w;
        }
        // A whole dead time keeps the two-term recursion (and its bits) exactly.
        if self.b_fraction != 0.0 {
            let before = back(&self.history, self.whole + 1);
            for (y, &w) in y.iter_mut().zip(&before) {
                *y += self.b_fraction * w;
            }
        }
        blend(active, &y, &mut self.y);
        y
    }
}

/// `L` [`Fopdt`] plants with the same parameters and no sensor noise, at rest, stepped
/// together (see the module documentation).
#[derive(Clone, Copy, Debug)]
pub struct FopdtLanes<const L: usize> {
    linear: ChannelLanes<L>,
    angular: ChannelLanes<L>,
    /// The history slot of the newest inputs, shared by every lane and channel.
    newest: usize,
}

impl<const L: usize> FopdtLanes<L> {
    /// `plants` as lanes, at rest; `None` if they differ in their parameters or have
    /// sensor noise (each lane would draw its own).
    pub fn from_rest(plants: &[Fopdt; L]) -> Option<Self> {
        let [first, rest @ ..] = plants.as_slice() else {
            return None;
        };
        let same = |p: &Fopdt| {
            ChannelLanes::<L>::same_plant(&p.linear, &first.linear)
                && ChannelLanes::<L>::same_plant(&p.angular, &first.angular)
                && p.noise.is_silent()
                && p.controller_setup().command == crate::CommandForm::Effort
        };
        if !same(first) || !rest.iter().all(same) {
            return None;
        }
        Some(Self {
            linear: ChannelLanes::new(&first.linear),
            angular: ChannelLanes::new(&first.angular),
            newest: 0,
        })
    }
}

impl<const L: usize> LanePlants<L> for FopdtLanes<L> {
    fn reset_lanes(&mut self) {
        for channel in [&mut self.linear, &mut self.angular] {
            channel.y = [0.0; L];
            channel.history = [[0.0; L]; HISTORY_LEN];
        }
        self.newest = 0;
    }

    #[inline(always)]
    fn step_lanes(
        &mut self,
        commands: &[Twist<f32>; L],
        active: &[bool; L],
        out: &mut [Twist<f32>; L],
    ) {
        let u = Twist::new(commands.map(|c| c.linear), commands.map(|c| c.angular));
        let mut y = Twist::new(out.map(|y| y.linear), out.map(|y| y.angular));
        self.step_lanes_soa(&u, active, &mut y);
        let lanes = out.iter_mut().zip(y.linear).zip(y.angular);
        for ((out, linear), angular) in lanes {
            *out = Twist::new(linear, angular);
        }
    }

    #[inline(always)]
    fn step_lanes_soa(
        &mut self,
        commands: &Twist<[f32; L]>,
        active: &[bool; L],
        out: &mut Twist<[f32; L]>,
    ) {
        // `InputHistory::push`: the slot after the newest, then the input.
        self.newest = (self.newest + 1) % HISTORY_LEN;
        let linear = self.linear.step(self.newest, commands.linear, active);
        let angular = self.angular.step(self.newest, commands.angular, active);
        blend(active, &linear, &mut out.linear);
        blend(active, &angular, &mut out.angular);
    }
}
