//! Integrators for one system: fixed-step classical RK4 and adaptive Dormand-Prince 5(4) with
//! its own step size per system. Both stop exactly at PWM switch edges and at the kinks of a
//! prescribed load, so a discontinuous drive is a step boundary, never a source of error.
//! Branch choice happens before each step and slack/clamping after it (the `system` module).

//!
//! `integrate_system` walks a call from breakpoint to breakpoint; each segment between two is
//! an RK4 segment (even steps, shortened to land past a frontier) or a DP5 segment (its step
//! controller keeps the step size from one segment and call to the next).

mod dp5;
mod events;
pub(crate) mod lane_slots;
pub(crate) mod lanes;
pub(crate) mod lanes_dp5;
pub(crate) mod lanes_rk4;
mod rk4;

pub(crate) use rk4::{past_front, rk4_stages, FRONT_GAP};

use crate::num::Real;
use crate::physics::convection::wire_loss_slope;
use crate::system::{Scratch, ScratchOf, StepDrive, SystemCtx, SystemCtxOf, FRONT_TOLERANCE};
use crate::topology::{wd, wv};
use std::sync::atomic::{AtomicBool, Ordering};

/// Integration method and its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classical RK4 with steps of at most `dt` seconds (shortened to land on breakpoints and
    /// frontiers, and never beyond the thermal stability limit `2 / |dq/dT|`, sub-stepped evenly).
    Rk4 {
        /// Largest step, s.
        dt: f64,
    },
    /// Dormand-Prince 5(4), per-system step control on `atol + rtol*|y|` (max norm).
    Adaptive {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in SI units (stress in MPa: the absolute tolerance of a stress is `atol` MPa).
        atol: f64,
        /// Largest number of attempted steps per system and call.
        max_steps: u64,
        /// Smallest allowed step, s.
        h_min: f64,
        /// Largest allowed step, s.
        h_max: f64,
    },
}

/// Outcome of one system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Status {
    /// Integrated to the end.
    Ok = 0,
    /// The adaptive solver used `max_steps` before reaching the end.
    StepBudget = 1,
    /// The adaptive solver needed a step below `h_min`, or RK4's stability limit was below
    /// `dt / 1000`.
    StepTooSmall = 2,
    /// The state became NaN or infinite; the last finite state is kept.
    NonFinite = 3,
    /// A wire ended the call above [`MELTING_POINT`]: the numbers no longer describe a wire.
    OutOfRange = 4,
    /// A wire's stress exceeded [`BREAKING_STRESS`] at the end of a call (or at the start).
    Overstressed = 5,
}

/// No NiTi wire carries 10 GPa (ultimate tensile strengths are 0.75-1.9 GPa; the ideal
/// strength of a metal is near E/10): a stress beyond it is reported, never returned as a result.
pub const BREAKING_STRESS: f64 = 1e10;

/// Ni-Ti melts near 1310 C; a state beyond it is reported, never returned as a result.
pub const MELTING_POINT: f64 = 1310.0;

impl Status {
    /// From the stored code.
    pub fn from_code(c: u8) -> Status {
        match c {
            0 => Status::Ok,
            1 => Status::StepBudget,
            2 => Status::StepTooSmall,
            4 => Status::OutOfRange,
            5 => Status::Overstressed,
            _ => Status::NonFinite,
        }
    }
    /// In words.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::StepBudget => "step budget exhausted",
            Status::StepTooSmall => "step below minimum",
            Status::NonFinite => "non-finite state",
            Status::OutOfRange => "wire above its melting point (1310 C)",
            Status::Overstressed => "stress out of range (above 10 GPa)",
        }
    }
}

/// Channel drive of one system over one call: levels, duties and the PWM that applies them.
#[derive(Debug, Clone, Default)]
pub(crate) struct SysDrive {
    /// Level (A or V) per channel.
    pub level: Vec<f64>,
    /// Duty in [0, 1] per channel.
    pub duty: Vec<f64>,
    /// PWM period when the switch edges are resolved; `None` means cycle-averaged (power x duty).
    pub resolved_period: Option<f64>,
    /// Start of the call (PWM periods start here), s.
    pub t0: f64,
}

/// Weight of each state value in the error norm: `atol * scale` is its absolute tolerance.
/// Energy counters are quadratures and are not error-controlled.
pub(crate) fn error_scale(n_wires: usize, n_state: usize) -> Vec<f64> {
    let mut w = vec![1.0; n_state];
    for i in 0..n_wires {
        let b = i * wv::N;
        w[b + wv::SIG] = 1e6;
        w[b + wv::E_EL] = 0.0;
        w[b + wv::E_LOSS] = 0.0;
        w[b + wv::E_LAT] = 0.0;
    }
    w
}

/// Work arrays for one system, reused across systems of a block.
#[derive(Debug, Clone)]
pub(crate) struct Work {
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    scale: Vec<f64>,
    sc: Scratch,
    /// Wires held out of transformation over a step ending at a frontier, with their frontier.
    held: Vec<(usize, f64)>,
}

impl Work {
    /// Sized for a topology.
    pub(crate) fn new(topo: &crate::topology::Topology) -> Self {
        let n = topo.n_state();
        Work {
            k: (0..7).map(|_| vec![0.0; n]).collect(),
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            scale: error_scale(topo.wires(), n),
            sc: Scratch::new(topo),
            held: Vec::new(),
        }
    }
}

/// What one system's integration reports.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// Final status.
    pub status: Status,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive only).
    pub rejected: u64,
    /// Time reached, s (the end time unless the system failed).
    pub time: f64,
}

/// `h |lambda|` that RK4 steps may reach: on the negative real axis classical RK4 is stable up
/// to 2.785, and its amplification factor stays in (0, 1) there, so a cooling wire decays
/// monotonically; the margin covers the couplings [`stable_step`] leaves out.
const RK4_STABLE: f64 = 2.0;

/// The longest stable fixed step at state `y` (`sc` holds its thermal part): `RK4_STABLE` over
/// the largest thermal rate of a wire, `|d q/d T|` with `q = (P - h(T) S (T - T_0))/(rho c V)`
/// (convection with `h = h_0 + h_2 T^2`, or the bound of `physics::convection::wire_loss_slope`
/// on natural convection and radiation, and the Joule power's change with the resistance,
/// `|d ln R/d T|` times the power, which bounds it under a current and a voltage drive alike).
/// The latent heat only slows the temperature (its denominator is >= 1) and the mechanics is
/// solved in closed form, so the wire's heat balance is the stiff part. Infinite for a held
/// temperature.
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn stable_step<R: Real>(ctx: &SystemCtxOf<R>, y: &[R], sc: &ScratchOf<R>) -> R {
    let s = R::splat;
    let mut rate = s(0.0);
    let nw = ctx.consts.len();
    let beyond_linear = ctx.consts.first().is_some_and(|c| c.beyond_linear);
    let wires = ctx
        .consts
        .iter()
        .zip(y[..nw * wv::N].chunks_exact(wv::N))
        .zip(&sc.w[..nw]);
    for ((c, yw), w) in wires {
        let (t, xi) = (yw[wv::T], yw[wv::XI]);
        let dtr = t - c.t_ref;
        let convection = if beyond_linear {
            wire_loss_slope(c.natural, &c.loss, c.h0, c.h2, c.surface, t, c.ambient)
        } else {
            c.surface * (c.h0 + c.h2 * t * t + s(2.0) * c.h2 * t * (t - c.ambient))
        };
        let r_m = xi * c.r_m;
        let r_a = (s(1.0) - xi) * c.r_a;
        let r = r_m * (s(1.0) + c.alpha_m * dtr) + r_a * (s(1.0) + c.alpha_a * dtr);
        let dr = r_m * c.alpha_m + r_a * c.alpha_a;
        let joule = R::select(r.gt(s(0.0)), w.power * dr / r, s(0.0));
        let joule = joule.max(s(0.0) - joule);
        let convection = convection.max(s(0.0) - convection);
        rate = rate.max((convection + joule) * c.inv_heat_capacity);
    }
    R::select(rate.gt(s(0.0)), s(RK4_STABLE) / rate, s(f64::INFINITY))
}

/// Move wire `w`'s frontier back to its band angle if it is at most `gap` (rad) behind it.
fn meet_frontier(ctx: &SystemCtx, w: usize, y: &[f64], disc: &mut [f64], gap: f64) {
    let (c, yw, dw) = (
        &ctx.consts[w],
        &y[w * wv::N..],
        &mut disc[w * wd::N..(w + 1) * wd::N],
    );
    if dw[wd::BRANCH] > 0.5 {
        let psi = c.psi(yw[wv::T], yw[wv::SIG]);
        if psi > dw[wd::FRONT] && psi - dw[wd::FRONT] <= gap {
            dw[wd::FRONT] = psi;
        }
    } else {
        let phi = c.phi(yw[wv::T], yw[wv::SIG]);
        if phi < dw[wd::FRONT] && dw[wd::FRONT] - phi <= gap {
            dw[wd::FRONT] = phi;
        }
    }
}

/// Put every wire more than `tolerance` (rad) behind its branch's frontier (the wires the
/// right-hand side does not transform) out of reach of it for one step (its frontier moved to
/// infinity in `disc`), recording the wire and the frontier it had in `held`.
fn hold_behind_frontier(
    ctx: &SystemCtx,
    y: &[f64],
    disc: &mut [f64],
    tolerance: f64,
    held: &mut Vec<(usize, f64)>,
) {
    for (w, c) in ctx.consts.iter().enumerate() {
        let (yw, dw) = (&y[w * wv::N..], &mut disc[w * wd::N..(w + 1) * wd::N]);
        let front = dw[wd::FRONT];
        let cooling = dw[wd::BRANCH] > 0.5;
        let behind = if cooling {
            c.psi(yw[wv::T], yw[wv::SIG]) - front > tolerance
        } else {
            front - c.phi(yw[wv::T], yw[wv::SIG]) > tolerance
        };
        if behind {
            held.push((w, front));
            dw[wd::FRONT] = if cooling {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            };
        }
    }
}

/// Times closer than this to `t` are the same time.
pub(crate) fn tiny(t: f64) -> f64 {
    1e-12 * t.abs().max(1e-3)
}

/// The next time after `t` at which the drive or the load rate jumps, capped at `t_end`.
pub(crate) fn next_break(t: f64, t_end: f64, drive: &SysDrive, load_breaks: &[f64]) -> f64 {
    let eps = tiny(t);
    let mut tb = t_end;
    if let Some(p) = drive.resolved_period {
        let mut k = ((t - drive.t0) / p + 1e-9).floor();
        // Rounding can put the period's end at or before `t`: then `t` is in the next period
        // (without this, a step of zero length repeats forever).
        if drive.t0 + (k + 1.0) * p <= t + eps {
            k += 1.0;
        }
        tb = tb.min(drive.t0 + (k + 1.0) * p);
        for &d in &drive.duty {
            if d > 0.0 && d < 1.0 {
                let e = drive.t0 + (k + d) * p;
                if e > t + eps {
                    tb = tb.min(e);
                }
            }
        }
    }
    // The first breakpoint after t, by binary search (a table of 1e5 points stays cheap).
    if let Some(&b) = load_breaks.get(load_breaks.partition_point(|&b| b <= t + eps)) {
        tb = tb.min(b);
    }
    tb
}

/// Power factor of every channel on the interval around `tm` (no edge inside it).
pub(crate) fn factors(tm: f64, drive: &SysDrive, out: &mut [f64]) {
    match drive.resolved_period {
        Some(p) => {
            let phase = ((tm - drive.t0) / p).rem_euclid(1.0);
            for (f, &d) in out.iter_mut().zip(&drive.duty) {
                *f = if phase < d { 1.0 } else { 0.0 };
            }
        }
        None => out.copy_from_slice(&drive.duty),
    }
}

fn all_finite(y: &[f64]) -> bool {
    // No early exit: a branch-free pass over a short vector.
    y.iter().fold(true, |ok, v| ok & v.is_finite())
}

/// The ends of the equal steps of at most `dt` (up to rounding) that cut `[t, tb]`, the last
/// exactly `tb`: the fixed-step partition of an interval between breaks.
pub(crate) fn step_ends(t: f64, tb: f64, dt: f64) -> StepEnds {
    let n = (((tb - t) / dt) * (1.0 - 1e-12)).ceil().max(1.0) as u64;
    StepEnds { t, tb, n, k: 0 }
}

/// The iterator of [`step_ends`] (a type of its own, so that a resumable control can keep it).
#[derive(Debug, Clone)]
pub(crate) struct StepEnds {
    t: f64,
    tb: f64,
    n: u64,
    k: u64,
}

impl Iterator for StepEnds {
    type Item = f64;

    fn next(&mut self) -> Option<f64> {
        if self.k == self.n {
            return None;
        }
        self.k += 1;
        let (k, n) = (self.k, self.n);
        Some(if k == n {
            self.tb
        } else {
            self.t + (self.tb - self.t) * (k as f64 / n as f64)
        })
    }
}

/// Steps between two looks at the cancel flag, at most.
pub(crate) const CANCEL_EVERY: u64 = 512;
/// State values advanced between two looks at the cancel flag, at most: a large system looks
/// every few steps so that Ctrl-C stops it within milliseconds.
pub(crate) const CANCEL_WORK: u64 = 1 << 16;

/// One system's part of a call: its state (updated in place), its step size carried from the
/// last call (adaptive), and the span to integrate.
pub(crate) struct Job<'a> {
    /// State.
    pub y: &'a mut [f64],
    /// Discrete memory.
    pub disc: &'a mut [f64],
    /// Step size the adaptive solver proposes next (0: none yet).
    pub last_h: &'a mut f64,
    /// Start time, s.
    pub from: f64,
    /// End time, s.
    pub to: f64,
}

/// What a call shares among its systems: the method and the cancel flag.
#[derive(Clone, Copy)]
pub(crate) struct Run<'a> {
    /// Integration method.
    pub method: Method,
    /// Raised on Ctrl-C.
    pub cancel: &'a AtomicBool,
}

/// Where one system stands inside its call: the state, the time and the counters so far.
struct Progress<'a> {
    y: &'a mut [f64],
    disc: &'a mut [f64],
    t: f64,
    out: Outcome,
    cancel: &'a AtomicBool,
    cancel_every: u64,
}

impl Progress<'_> {
    /// After a step: whether the cancel flag is up (looked at every `cancel_every` attempts).
    fn cancelled(&mut self, attempts: u64) -> bool {
        if attempts.is_multiple_of(self.cancel_every) && self.cancel.load(Ordering::Relaxed) {
            self.out.time = self.t;
            true
        } else {
            false
        }
    }

    /// Stop the call with `status` at the current time.
    fn fail(&mut self, status: Status) {
        self.out.status = status;
        self.out.time = self.t;
    }
}

/// Whether a segment ran to its end or the call stops (failure or cancel, in `Progress::out`).
#[derive(PartialEq, Eq)]
enum Flow {
    Continue,
    Stop,
}

/// How the steps of a segment are chosen.
enum Stepper {
    /// Even RK4 steps of at most `dt`.
    Rk4 { dt: f64 },
    /// Dormand-Prince steps from the controller.
    Dp5(dp5::StepController),
}

/// Advance one system over its job. On failure the last finite state is kept.
pub(crate) fn integrate_system(
    ctx: &SystemCtx,
    job: Job,
    drive: &SysDrive,
    run: &Run,
    work: &mut Work,
) -> Outcome {
    let Job {
        y,
        disc,
        last_h,
        from: t_start,
        to: t_end,
    } = job;
    let breaks = ctx.load.breakpoints();
    let cancel_every = (CANCEL_WORK / (y.len() as u64).max(1)).clamp(1, CANCEL_EVERY);
    let mut p = Progress {
        y,
        disc,
        t: t_start,
        out: Outcome {
            status: Status::Ok,
            steps: 0,
            rejected: 0,
            time: t_start,
        },
        cancel: run.cancel,
        cancel_every,
    };
    // Power factors on the stack for the usual few channels (no allocation per call).
    let nc = drive.level.len();
    let (mut f_stack, mut f_heap) = ([0.0; 16], Vec::new());
    let factor: &mut [f64] = if nc <= f_stack.len() {
        &mut f_stack[..nc]
    } else {
        f_heap.resize(nc, 0.0);
        &mut f_heap
    };
    let h_start = if *last_h > 0.0 {
        *last_h
    } else {
        1e-4_f64.min(t_end - t_start)
    };
    let mut stepper = match run.method {
        Method::Rk4 { dt } => Stepper::Rk4 { dt },
        Method::Adaptive {
            rtol,
            atol,
            max_steps,
            h_min,
            h_max,
        } => Stepper::Dp5(dp5::StepController {
            h_prop: h_start,
            rtol,
            atol,
            max_steps,
            h_min,
            h_max,
        }),
    };
    while t_end - p.t > tiny(t_end) {
        let tb = next_break(p.t, t_end, drive, breaks);
        factors(0.5 * (p.t + tb), drive, factor);
        let load_rate = match ctx.load {
            crate::load::Load::Prescribed { t: ts, x: xs } => {
                crate::load::interp_hold(ts, xs, 0.5 * (p.t + tb)).1
            }
            _ => 0.0,
        };
        let flow = match &mut stepper {
            Stepper::Rk4 { dt } => {
                let sd = StepDrive {
                    level: &drive.level,
                    factor,
                    load_rate,
                    front_tolerance: 0.0,
                };
                rk4::segment(ctx, &sd, tb, *dt, &mut p, work)
            }
            Stepper::Dp5(ctl) => {
                let sd = StepDrive {
                    level: &drive.level,
                    factor,
                    load_rate,
                    front_tolerance: FRONT_TOLERANCE,
                };
                let flow = dp5::segment(ctx, &sd, tb, ctl, &mut p, work);
                if flow == Flow::Continue {
                    *last_h = ctl.h_prop;
                }
                flow
            }
        };
        if flow == Flow::Stop {
            return p.out;
        }
    }
    p.out.time = t_end;
    p.out
}
