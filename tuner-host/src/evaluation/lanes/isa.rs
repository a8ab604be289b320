//! The instructions the lockstep lanes run on, chosen once per process at run time: the
//! build assumes only the target's baseline (SSE2 on x86-64: an `f32` lane group of 8 is
//! two registers per value), and on a processor with AVX2 the same episode runner, the
//! same controller and plant code, is also compiled with AVX enabled (8 lanes in one `ymm`
//! register per value).
//!
//! Same bits either way: every lane operation is the scalar IEEE operation (`+`, `−`, `×`,
//! `÷`, `sqrt`, compares, bit selects), each correctly rounded on any instruction set, and
//! Rust never fuses `a·b + c` into a fused multiply-add unless the code asks for
//! `mul_add` (it does not; `fma` is not enabled here either). `tests/suite/lanes_isa.rs` runs
//! both on the same populations and compares the bits; `tests/suite/bit_identical.rs` holds the
//! results to the golden hashes recorded before any of this.
//!
//! The only `unsafe` of the crate is here: calling a function compiled for AVX2, after
//! checking that the processor has it.
#![allow(unsafe_code)]

use pid_nostd::DualPidLanes;
use plant_model::{AverageError, LanePlants, Route};

/// Which instruction set the lane loops run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneIsa {
    /// The target's baseline, what the build assumes (SSE2 on x86-64).
    Baseline,
    /// AVX2 on x86-64 where the processor has it; anywhere else the same as
    /// [`Baseline`](LaneIsa::Baseline).
    Avx2,
}

/// Set to `baseline`, the tuner runs its lanes on [`LaneIsa::Baseline`] even where the
/// processor has more: to measure what AVX2 brings on one binary (the results are the same
/// bits). Unset, or any other value: [`LaneIsa::best`] detects.
pub const ISA_VARIABLE: &str = "EVOPID_LANE_ISA";

impl LaneIsa {
    /// The widest this processor runs: [`Avx2`](LaneIsa::Avx2) on an x86-64 with AVX2,
    /// else [`Baseline`](LaneIsa::Baseline) (also when [`ISA_VARIABLE`] is `baseline`).
    pub fn best() -> Self {
        static FORCED_BASELINE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        let forced = *FORCED_BASELINE
            .get_or_init(|| std::env::var_os(ISA_VARIABLE).is_some_and(|v| v == "baseline"));
        if !forced && avx2_detected() {
            Self::Avx2
        } else {
            Self::Baseline
        }
    }
}

/// The processor has AVX2 (std caches the `cpuid` answer: a load and a bit test).
fn avx2_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`plant_model::run_episodes_ae`] on `isa` (the baseline where `isa`'s instructions are
/// missing): the same results, bit for bit.
pub(crate) fn run_episodes_ae<P: LanePlants<L>, const L: usize>(
    isa: LaneIsa,
    controllers: &mut DualPidLanes<L>,
    plants: &mut P,
    route: &Route,
) -> [AverageError; L] {
    #[cfg(target_arch = "x86_64")]
    if isa == LaneIsa::Avx2 && avx2_detected() {
        // SAFETY: the processor has AVX2 (checked on this line), the one condition for
        // running code compiled with `target_feature(enable = "avx2")`.
        return unsafe { avx2::run_episodes_ae(controllers, plants, route) };
    }
    let _ = isa;
    plant_model::run_episodes_ae(controllers, plants, route)
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use pid_nostd::{DualPidLanes, Twist};
    use plant_model::{AverageError, LaneControllers, LanePlants, Route};

    /// The controllers under another type, so that the generic runner is instantiated
    /// anew for this module alone; a function called from one place is inlined into it,
    /// hence compiled with its caller's AVX2. (The baseline's instance is another one.)
    struct OnAvx2<'a, const L: usize>(&'a mut DualPidLanes<L>);

    impl<const L: usize> LaneControllers<L> for OnAvx2<'_, L> {
        #[inline(always)]
        fn reset(&mut self) {
            LaneControllers::<L>::reset(self.0);
        }

        #[inline(always)]
        fn update(
            &mut self,
            setpoint: Twist<f32>,
            measurements: &[Twist<f32>; L],
            active: &[bool; L],
            commands: &mut [Twist<f32>; L],
        ) {
            LaneControllers::<L>::update(self.0, setpoint, measurements, active, commands);
        }

        #[inline(always)]
        fn update_lanes(
            &mut self,
            setpoint: Twist<f32>,
            measurements: &Twist<[f32; L]>,
            active: &[bool; L],
        ) -> Twist<[f32; L]> {
            LaneControllers::<L>::update_lanes(self.0, setpoint, measurements, active)
        }
    }

    /// [`plant_model::run_episodes_ae`] compiled for AVX2.
    ///
    /// # Safety
    /// The processor must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run_episodes_ae<P: LanePlants<L>, const L: usize>(
        controllers: &mut DualPidLanes<L>,
        plants: &mut P,
        route: &Route,
    ) -> [AverageError; L] {
        plant_model::run_episodes_ae(&mut OnAvx2(controllers), plants, route)
    }
}
