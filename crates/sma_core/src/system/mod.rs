//! One system's equations: its context (fixed while it integrates), the electrical circuit and
//! resistance law (`electrical`), the right-hand side (`rhs`), the Liang-Rogers branch memory
//! (`branch`: branch choice, anchors, frontiers) and the projections after a step (`project`:
//! slack, clamps, re-equilibration).
//!
//! Per wire (docs/model.md, Wire model), with `q = (P_el - h(T) S (T - T_0)) / (rho c V)`:
//!
//! ```text
//! xi' = lT T' + lS sigma'          lT = dxi/dT, lS = dxi/dsigma on the active Liang-Rogers branch
//! T'  = q + (H/c) xi'              heat balance with latent heat (paper eq. 7)
//! sigma' = E(xi) (eps' - e xi')    rate constitutive law (paper eq. 5), e = eps_r (1 - g) on heating
//! ```
//!
//! `g = min(1, fatigue + trip * max(0, sigma/sigma_lim - 1))` is the part of the recovery that turns
//! into unrecoverable strain (docs/model.md, Bearing capacity). Wires of an SDS share its contraction
//! `x_s` (`eps' = -x_s'/L0` while taut); SDSs of a chain share its tension `F`. The system is linear
//! in the rates and is solved in closed form: `x_s' = -(F' + B_s)/K_s`, `X' = -S F' - C` with
//! `K_s = k_sil + sum A E/L0 (1 - e E lS/D)`, `B_s = sum A e E lT q / D`, `D = 1 - lT H/c + lS E e >= 1`,
//! `S = sum 1/K_s`, `C = sum B_s/K_s`, and `F'` from the load law. For one group of identical
//! wires against a spring this is the paper's eq. (8).

mod branch;
mod electrical;
mod project;
mod rhs;

pub use branch::anchor_coef;
pub(crate) use branch::{
    time_to_band_entry, update_branches, update_branches_core, update_wire_branch,
};
pub use electrical::resistance;
pub(crate) use electrical::{channel_currents, thermal};
pub use project::joint_pretension;
pub(crate) use project::{project, project_quiet};
pub(crate) use rhs::{rhs, rhs_core, sin_band, sin_quarter, READ_PER_WIRE};

use crate::load::Load;
use crate::num::Real;
use crate::params::WireConstsOf;
use crate::topology::Topology;

/// Series circuit of every channel (docs/model.md, Circuit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circuit {
    /// Sampling resistor, ohm.
    pub sampling_resistance: f64,
    /// Lead and switch resistance, ohm.
    pub lead_resistance: f64,
}

/// How the channel level is interpreted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveKind {
    /// Level is the channel current, A.
    Current,
    /// Level is the supply voltage, V, across wire strands + sampling + lead resistance.
    Voltage,
}

/// Everything fixed about a system while it integrates.
pub type SystemCtx<'a> = SystemCtxOf<'a, f64>;

/// [`SystemCtx`] over a number type (`f64` or lanes of several systems).
pub struct SystemCtxOf<'a, R> {
    /// Shape.
    pub topo: Topology,
    /// Per-wire constants of this system.
    pub consts: &'a [WireConstsOf<R>],
    /// Load law of every chain.
    pub load: &'a Load,
    /// Per-system multiplier on the load's force (or the joint's load torque).
    pub load_scale: R,
    /// Silicone stiffness in parallel with each SDS, N/m.
    pub silicone_stiffness: f64,
    /// Channel circuit.
    pub circuit: Circuit,
    /// Whether channel levels are currents or supply voltages.
    pub kind: DriveKind,
}

/// Per-step channel drive: level (A or V) and power factor (0/1 resolved PWM, duty averaged),
/// and the rate of a prescribed contraction (constant between breakpoints).
pub type StepDrive<'a> = StepDriveOf<'a, f64>;

#[cfg(test)]
impl<'a> SystemCtx<'a> {
    /// A current-driven system at load scale 1 without silicone or leads, behind a 1 ohm
    /// sampling resistor (the unit tests' system).
    pub(crate) fn bare(topo: Topology, consts: &'a [WireConstsOf<f64>], load: &'a Load) -> Self {
        SystemCtx {
            topo,
            consts,
            load,
            load_scale: 1.0,
            silicone_stiffness: 0.0,
            circuit: Circuit {
                sampling_resistance: 1.0,
                lead_resistance: 0.0,
            },
            kind: DriveKind::Current,
        }
    }
}

/// [`StepDrive`] over a number type.
pub struct StepDriveOf<'a, R> {
    /// Level per channel.
    pub level: &'a [R],
    /// Power factor per channel.
    pub factor: &'a [R],
    /// dX/dt of a prescribed load over the step, m/s (per lane: lanes of systems at their own
    /// times are between different breakpoints).
    pub load_rate: R,
    /// How close (rad) behind its frontier a wire already transforms: 0 for RK4, which ends its
    /// steps on the frontier; [`FRONT_TOLERANCE`] for the adaptive solver.
    pub front_tolerance: f64,
}

/// Per-wire work values of one right-hand-side evaluation (one struct per wire keeps them on
/// one or two cache lines and needs one bounds check, not one per array).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WireScratch<R> {
    pub(crate) lt: R,
    pub(crate) ls: R,
    pub(crate) inv_d: R,
    pub(crate) e_mod: R,
    pub(crate) e_tr: R,
    pub(crate) g: R,
    pub(crate) q: R,
    pub(crate) power: R,
    pub(crate) loss: R,
    /// Whether any lane of the wire transforms (else `lt`, `ls`, `inv_d`, `e_tr` and `g` are
    /// left as they were: the rates do not need them).
    pub(crate) transforming: bool,
}

/// Work arrays sized for one system, reused across steps.
pub(crate) type Scratch = ScratchOf<f64>;

/// [`Scratch`] over a number type.
#[derive(Debug, Clone, Default)]
pub(crate) struct ScratchOf<R> {
    pub(crate) w: Vec<WireScratch<R>>,
    pub(crate) inv_k: Vec<R>,
    pub(crate) b_s: Vec<R>,
    pub(crate) xdot_s: Vec<R>,
}

impl<R: Real> ScratchOf<R> {
    /// Work arrays for a topology (inlined into each dispatched kernel, as its lane type needs).
    #[inline(always)]
    pub(crate) fn new(topo: &Topology) -> Self {
        let w = topo.wires();
        let s = topo.sds();
        ScratchOf {
            w: vec![
                // Spelled out, not `..Default::default()`: that would be a call outside the
                // dispatched kernel.
                WireScratch {
                    lt: R::splat(0.0),
                    ls: R::splat(0.0),
                    inv_d: R::splat(1.0),
                    e_mod: R::splat(0.0),
                    e_tr: R::splat(0.0),
                    g: R::splat(0.0),
                    q: R::splat(0.0),
                    power: R::splat(0.0),
                    loss: R::splat(0.0),
                    transforming: false,
                };
                w
            ],
            inv_k: vec![R::splat(0.0); s],
            b_s: vec![R::splat(0.0); s],
            xdot_s: vec![R::splat(0.0); s],
        }
    }
}

/// Smallest SDS stiffness used in the solve, N/m (a fully slack SDS is re-tautened between steps).
pub(crate) const K_FLOOR: f64 = 1e-9;

/// How close (rad) to its frontier a wire counts as having reached it in the adaptive solver.
/// Without it, a wire that a step-end projection (a neighbour going slack, the SDS
/// re-equilibrated) leaves a hair behind its frontier made the solver land on it again and again
/// with steps of a few ns (about 1.5 % of scattered 4 x 4 AMMs exhausted their step budget while
/// cooling); the ground re-covered is below 1e-6 of the transformation. RK4 uses none: a first
/// stage counted as beyond while the others are not overshoots the end of the band.
pub(crate) const FRONT_TOLERANCE: f64 = 1e-6;
