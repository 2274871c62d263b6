//! Integrators for one system: fixed-step classical RK4 and adaptive Dormand-Prince 5(4) with
//! its own step size per system. Both stop exactly at PWM switch edges and at the kinks of a
//! prescribed load, so a discontinuous drive is a step boundary, never a source of error.
//! Branch choice happens before each step and slack/clamping after it (see [`crate::system`]).

pub mod lanes;

use crate::num::Real;
use crate::system::{
    project, rhs, rhs_core, thermal, update_branches, update_branches_core, Scratch, ScratchOf,
    StepDrive, StepDriveOf, SystemCtx, SystemCtxOf, FRONT_TOLERANCE,
};
use crate::topology::wv;
use std::sync::atomic::{AtomicBool, Ordering};

/// Integration method and its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classical RK4 with steps of at most `dt` seconds (shortened to land on breakpoints).
    Rk4 {
        /// Largest step, s.
        dt: f64,
    },
    /// Dormand-Prince 5(4), per-system step control on `atol + rtol*|y|` (max norm).
    Adaptive {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in SI units (stress in MPa, see [`error_scale`]).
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
    /// The adaptive solver needed a step below `h_min`.
    StepTooSmall = 2,
    /// The state became NaN or infinite; the last finite state is kept.
    NonFinite = 3,
    /// A wire ended the call above [`MELTING_POINT`]: the numbers no longer describe a wire.
    OutOfRange = 4,
}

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
        }
    }
}

/// Channel drive of one system over one call: levels, duties and the PWM that applies them.
#[derive(Debug, Clone, Default)]
pub struct SysDrive {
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
pub fn error_scale(n_wires: usize, n_state: usize) -> Vec<f64> {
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
pub struct Work {
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    scale: Vec<f64>,
    sc: Scratch,
}

impl Work {
    /// Sized for `ctx`'s topology.
    pub fn new(topo: &crate::topology::Topology) -> Self {
        let n = topo.n_state();
        Work {
            k: (0..7).map(|_| vec![0.0; n]).collect(),
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            scale: error_scale(topo.wires(), n),
            sc: Scratch::new(topo),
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

fn tiny(t: f64) -> f64 {
    1e-12 * t.abs().max(1e-3)
}

/// The next time after `t` at which the drive or the load rate jumps, capped at `t_end`.
fn next_break(t: f64, t_end: f64, drive: &SysDrive, load_breaks: &[f64]) -> f64 {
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
    if let Some(&b) = load_breaks.iter().find(|&&b| b > t + eps) {
        tb = tb.min(b);
    }
    tb
}

/// Power factor of every channel on the interval around `tm` (no edge inside it).
fn factors(tm: f64, drive: &SysDrive, out: &mut [f64]) {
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

const CANCEL_EVERY: u64 = 512;
/// State values advanced between two looks at the cancel flag, at most: a large system looks
/// every few steps so that Ctrl-C stops it within milliseconds.
const CANCEL_WORK: u64 = 1 << 16;

/// Advance one system from `t_start` to `t_end`. On failure the last finite state is kept.
#[allow(clippy::too_many_arguments)]
pub fn integrate_system(
    ctx: &SystemCtx,
    y: &mut [f64],
    disc: &mut [f64],
    t_start: f64,
    t_end: f64,
    drive: &SysDrive,
    method: Method,
    last_h: &mut f64,
    work: &mut Work,
    cancel: &AtomicBool,
) -> Outcome {
    let breaks = ctx.load.breakpoints();
    let cancel_every = (CANCEL_WORK / (y.len() as u64).max(1)).clamp(1, CANCEL_EVERY);
    let mut out = Outcome {
        status: Status::Ok,
        steps: 0,
        rejected: 0,
        time: t_start,
    };
    let mut t = t_start;
    // Power factors on the stack for the usual few channels (no allocation per call).
    let nc = drive.level.len();
    let (mut f_stack, mut f_heap) = ([0.0; 16], Vec::new());
    let factor: &mut [f64] = if nc <= f_stack.len() {
        &mut f_stack[..nc]
    } else {
        f_heap.resize(nc, 0.0);
        &mut f_heap
    };
    let mut h_prop = if *last_h > 0.0 {
        *last_h
    } else {
        1e-4_f64.min(t_end - t_start)
    };
    while t_end - t > tiny(t_end) {
        let tb = next_break(t, t_end, drive, breaks);
        factors(0.5 * (t + tb), drive, factor);
        let load_rate = match ctx.load {
            crate::load::Load::Prescribed { t: ts, x: xs } => {
                crate::load::interp_hold(ts, xs, 0.5 * (t + tb)).1
            }
            _ => 0.0,
        };
        match method {
            Method::Rk4 { dt } => {
                let sd = StepDrive {
                    level: &drive.level,
                    factor,
                    load_rate,
                    front_tolerance: 0.0,
                };
                let mut splits = 0;
                while tb - t > tiny(tb) {
                    // An even partition of what is left of the segment, unless a wire resumes
                    // transforming (reaches its frontier) inside the step: its rate jumps there,
                    // so the step ends just past it. Even a tiny remaining gap matters (a first
                    // stage behind the frontier drops a sixth of the step's transformation);
                    // a few splits in a row land past it, and more are refused so that a wire
                    // whose rate estimate keeps missing cannot stall the integration.
                    let n = (((tb - t) / dt) * (1.0 - 1e-12)).ceil().max(1.0);
                    update_branches(ctx, y, disc, &sd, &mut work.sc);
                    rhs_core(ctx, t, y, disc, &sd, &mut work.k[0], &mut work.sc);
                    let h_even = (tb - t) / n;
                    let to_band = time_to_band_entry(ctx, y, disc, &work.k[0], false, 1e-9);
                    let split = to_band < h_even && splits < MAX_SPLITS;
                    splits = if split { splits + 1 } else { 0 };
                    let (h, t_new) = if split {
                        (to_band, t + to_band)
                    } else if n == 1.0 {
                        (h_even, tb)
                    } else {
                        (h_even, t + h_even)
                    };
                    rk4_step(ctx, t, h, y, disc, &sd, work);
                    if !all_finite(&work.ynew) {
                        out.status = Status::NonFinite;
                        out.time = t;
                        return out;
                    }
                    y.copy_from_slice(&work.ynew);
                    project(ctx, t_new, y, disc);
                    t = t_new;
                    out.steps += 1;
                    if out.steps % cancel_every == 0 && cancel.load(Ordering::Relaxed) {
                        out.time = t;
                        return out;
                    }
                }
                t = tb;
            }
            Method::Adaptive {
                rtol,
                atol,
                max_steps,
                h_min,
                h_max,
            } => {
                // What the first stage of the next attempt can reuse.
                let mut k0 = K0::Stale;
                while tb - t > tiny(tb) {
                    if out.steps + out.rejected >= max_steps {
                        out.status = Status::StepBudget;
                        out.time = t;
                        return out;
                    }
                    let mut h = h_prop.min(h_max);
                    let clipped = h >= tb - t - tiny(tb);
                    if clipped {
                        h = tb - t;
                    }
                    let sd = StepDrive {
                        level: &drive.level,
                        factor,
                        load_rate,
                        front_tolerance: FRONT_TOLERANCE,
                    };
                    match k0 {
                        K0::Fresh => {}
                        K0::Fsal => {
                            // The last stage was evaluated at this y with this branch memory and
                            // drive: unless a wire changes branch, it is the first stage.
                            if update_branches_core(ctx, y, disc, &work.sc) {
                                rhs_core(ctx, t, y, disc, &sd, &mut work.k[0], &mut work.sc);
                            } else {
                                work.k.swap(0, 6);
                            }
                        }
                        K0::Stale => {
                            thermal(ctx, y, &sd, &mut work.sc);
                            update_branches_core(ctx, y, disc, &work.sc);
                            rhs_core(ctx, t, y, disc, &sd, &mut work.k[0], &mut work.sc);
                        }
                    }
                    // Land just inside a transformation band instead of stepping over it.
                    let to_band =
                        time_to_band_entry(ctx, y, disc, &work.k[0], true, FRONT_TOLERANCE);
                    let (h, clipped) = if to_band < h {
                        (to_band, false)
                    } else {
                        (h, clipped)
                    };
                    let err = dp5_step(ctx, t, h, y, disc, &sd, work, rtol, atol);
                    let finite = err.is_finite() && all_finite(&work.ynew);
                    if finite && err <= 1.0 {
                        t = if clipped { tb } else { t + h };
                        y.copy_from_slice(&work.ynew);
                        k0 = if project(ctx, t, y, disc) {
                            K0::Stale
                        } else {
                            K0::Fsal
                        };
                        out.steps += 1;
                        let grow = if err == 0.0 {
                            5.0
                        } else {
                            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                        };
                        // A step shortened to land on a breakpoint says nothing about the next one.
                        h_prop = if clipped {
                            h_prop.max(h * grow)
                        } else {
                            h * grow
                        };
                    } else {
                        // y and the branch memory are unchanged: so is the first stage.
                        k0 = K0::Fresh;
                        out.rejected += 1;
                        let shrink = if finite {
                            (0.9 * err.powf(-0.25)).clamp(0.1, 0.9)
                        } else {
                            0.25
                        };
                        h_prop = h * shrink;
                        if h_prop < h_min {
                            out.status = if finite {
                                Status::StepTooSmall
                            } else {
                                Status::NonFinite
                            };
                            out.time = t;
                            return out;
                        }
                    }
                    if (out.steps + out.rejected) % cancel_every == 0
                        && cancel.load(Ordering::Relaxed)
                    {
                        out.time = t;
                        return out;
                    }
                }
                *last_h = h_prop;
            }
        }
    }
    out.time = t_end;
    out
}

/// What the first stage of an adaptive step can reuse.
#[derive(Clone, Copy)]
enum K0 {
    /// Nothing: compute the thermal part, the branches and the first stage.
    Stale,
    /// `k[6]` and the thermal scratch are at this `y` with this branch memory (FSAL).
    Fsal,
    /// `k[0]` and the branches are current (the last attempt was rejected).
    Fresh,
}

/// Most consecutive RK4 steps shortened to land past a frontier.
const MAX_SPLITS: u32 = 8;

/// Time until the first wire behind the point where its branch transforms reaches it, by linear
/// extrapolation of its band angle, overshooting by 0.1 % so the step ends just past it; infinite
/// if none is heading there. That point is the branch's frontier (the furthest angle it has
/// transformed to) or, for a fresh branch, the band's edge; `band_edges: false` leaves out the
/// edges, where the rate kinks only in its derivative (sin 0 = 0). Gaps up to `gap_floor` (rad)
/// count as reached.
pub(crate) fn time_to_band_entry<R: Real>(
    ctx: &SystemCtxOf<R>,
    y: &[R],
    disc: &[R],
    dy: &[R],
    band_edges: bool,
    gap_floor: f64,
) -> R {
    use crate::topology::wd;
    use std::f64::consts::PI;
    let s = R::splat;
    let mut best = s(f64::INFINITY);
    let nw = ctx.consts.len();
    let wires = ctx
        .consts
        .iter()
        .zip(y[..nw * wv::N].chunks_exact(wv::N))
        .zip(dy[..nw * wv::N].chunks_exact(wv::N))
        .zip(disc[..nw * wd::N].chunks_exact(wd::N));
    for (((c, yw), dyw), dw) in wires {
        let (t, sig, t_rate, sig_rate) = (yw[wv::T], yw[wv::SIG], dyw[wv::T], dyw[wv::SIG]);
        // The branch transforms from its frontier on (0 or pi for a fresh branch).
        let front = dw[wd::FRONT];
        let cooling = dw[wd::BRANCH].gt(s(0.5));
        let fresh = R::select_mask(cooling, front.ge(s(PI)), s(0.0).ge(front));
        let skip = R::and(R::mask(!band_edges), fresh);
        let (gap, rate) = R::choose2(
            cooling,
            || {
                let psi = c.a_m * (t - c.m_f) + c.b_m * sig;
                (psi - front.min(s(PI)), -(c.a_m * t_rate + c.b_m * sig_rate))
            },
            || {
                let phi = c.a_a * (t - c.a_s) + c.b_a * sig;
                (front.max(s(0.0)) - phi, c.a_a * t_rate + c.b_a * sig_rate)
            },
        );
        let hit = R::and(R::not(skip), R::and(gap.gt(s(gap_floor)), rate.gt(s(0.0))));
        best = R::choose(hit, || best.min(gap / rate * s(1.001) + s(1e-9)), || best);
    }
    best
}

fn rk4_step(
    ctx: &SystemCtx,
    t: f64,
    h: f64,
    y: &[f64],
    disc: &[f64],
    sd: &StepDrive,
    work: &mut Work,
) {
    let Work {
        k, ytmp, ynew, sc, ..
    } = work;
    let (k1, rest) = k.split_at_mut(1);
    let (k2, rest) = rest.split_at_mut(1);
    let (k3, rest) = rest.split_at_mut(1);
    rk4_stages(
        ctx,
        t,
        h,
        y,
        disc,
        sd,
        (&k1[0], &mut k2[0], &mut k3[0], &mut rest[0]),
        ytmp,
        ynew,
        sc,
    );
}

/// One classical RK4 step from `y` into `ynew`, given the first stage `k[0]` (the caller sizes
/// the step from it).
#[allow(clippy::too_many_arguments)]
pub(crate) fn rk4_stages<R: Real>(
    ctx: &SystemCtxOf<R>,
    t: f64,
    h: f64,
    y: &[R],
    disc: &[R],
    sd: &StepDriveOf<R>,
    k: (&[R], &mut [R], &mut [R], &mut [R]),
    ytmp: &mut [R],
    ynew: &mut [R],
    sc: &mut ScratchOf<R>,
) {
    let n = y.len();
    let (k1, k2, k3, k4) = (&k.0[..n], &mut k.1[..n], &mut k.2[..n], &mut k.3[..n]);
    let (ytmp, ynew) = (&mut ytmp[..n], &mut ynew[..n]);
    let hh = R::splat(0.5 * h);
    for ((o, &yi), &ki) in ytmp.iter_mut().zip(y).zip(k1.iter()) {
        *o = yi + hh * ki;
    }
    rhs(ctx, t + 0.5 * h, ytmp, disc, sd, k2, sc);
    for ((o, &yi), &ki) in ytmp.iter_mut().zip(y).zip(k2.iter()) {
        *o = yi + hh * ki;
    }
    rhs(ctx, t + 0.5 * h, ytmp, disc, sd, k3, sc);
    let hf = R::splat(h);
    for ((o, &yi), &ki) in ytmp.iter_mut().zip(y).zip(k3.iter()) {
        *o = yi + hf * ki;
    }
    rhs(ctx, t + h, ytmp, disc, sd, k4, sc);
    let h6 = R::splat(h / 6.0);
    let two = R::splat(2.0);
    let ks = k1.iter().zip(k2.iter()).zip(k3.iter()).zip(k4.iter());
    for ((o, &yi), (((&a, &b), &c), &d)) in ynew.iter_mut().zip(y).zip(ks) {
        *o = yi + h6 * (a + two * b + two * c + d);
    }
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

#[allow(clippy::too_many_arguments)]
fn dp5_step(
    ctx: &SystemCtx,
    t: f64,
    h: f64,
    y: &[f64],
    disc: &[f64],
    sd: &StepDrive,
    work: &mut Work,
    rtol: f64,
    atol: f64,
) -> f64 {
    // k[0] holds the derivative at (t, y), computed by the caller.
    let Work {
        k,
        ytmp,
        ynew,
        sc,
        scale,
        ..
    } = work;
    let n = y.len();
    for i in 0..n {
        ytmp[i] = y[i] + h * A21 * k[0][i];
    }
    rhs(ctx, t + C2 * h, ytmp, disc, sd, &mut k[1], sc);
    for i in 0..n {
        ytmp[i] = y[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
    }
    rhs(ctx, t + C3 * h, ytmp, disc, sd, &mut k[2], sc);
    for i in 0..n {
        ytmp[i] = y[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
    }
    rhs(ctx, t + C4 * h, ytmp, disc, sd, &mut k[3], sc);
    for i in 0..n {
        ytmp[i] = y[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
    }
    rhs(ctx, t + C5 * h, ytmp, disc, sd, &mut k[4], sc);
    for i in 0..n {
        ytmp[i] = y[i]
            + h * (A61 * k[0][i] + A62 * k[1][i] + A63 * k[2][i] + A64 * k[3][i] + A65 * k[4][i]);
    }
    rhs(ctx, t + h, ytmp, disc, sd, &mut k[5], sc);
    for i in 0..n {
        ynew[i] =
            y[i] + h * (B1 * k[0][i] + B3 * k[2][i] + B4 * k[3][i] + B5 * k[4][i] + B6 * k[5][i]);
    }
    rhs(ctx, t + h, ynew, disc, sd, &mut k[6], sc);
    let mut err: f64 = 0.0;
    for i in 0..n {
        if scale[i] == 0.0 {
            continue;
        }
        let e = h
            * (E1 * k[0][i]
                + E3 * k[2][i]
                + E4 * k[3][i]
                + E5 * k[4][i]
                + E6 * k[5][i]
                + E7 * k[6][i]);
        let tol = atol * scale[i] + rtol * y[i].abs().max(ynew[i].abs());
        err = err.max(e.abs() / tol);
    }
    if err.is_nan() {
        f64::INFINITY
    } else {
        err
    }
}
