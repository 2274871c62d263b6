//! Fixed-step RK4 of `N` systems in lock-step, every state value stored as a lane type `L`
//! ([`LaneVec`]) so that the right-hand side runs on vector registers (`N`, `L` and the
//! instruction set are chosen at run time by [`crate::dispatch`]). The equations are not
//! repeated here: the stages are [`rk4_stages`] and [`crate::system::rhs`] over `L`, the same
//! code as for one system, so a system gives the same bits in a lane as on its own. What a lane cannot share with its
//! neighbours leaves the lock-step: a step shortened to land past a wire's frontier, or a
//! non-finite step; the caller finishes that system alone from where it left ([`Lane::Left`]).
//! The branch choice before a step and the projection after it run on each lane with the scalar
//! code of [`crate::system`].
//!
//! Used for the common case: no breakpoints (no prescribed load), no joint, cycle-averaged PWM,
//! where every system's steps are the same even partition of the call.

#![allow(clippy::needless_range_loop)] // lane loops index several per-lane arrays at once

use super::lane_slots::{load_lane, store_lane};
use super::{
    past_front, rk4_stages, stable_step, tiny, Outcome, Status, CANCEL_EVERY, CANCEL_WORK,
    FRONT_GAP,
};
use crate::load::Load;
use crate::num::{LaneVec, Real};
use crate::params::{WireConsts, WireConstsOf};
use crate::system::{
    project, project_quiet, rhs_core, thermal, time_to_band_entry, update_wire_branch, Circuit,
    DriveKind, ScratchOf, StepDriveOf, SystemCtx, SystemCtxOf,
};
use crate::topology::{wd, wv, Topology};
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether the lane kernel handles a call: fixed-step RK4 without breakpoints, averaged PWM.
pub fn eligible(load: &Load, resolved_pwm: bool) -> bool {
    !resolved_pwm && !matches!(load, Load::Prescribed { .. } | Load::Joint(_))
}

/// One system of a lane group.
pub struct LaneSys<'a> {
    /// Its wires' constants.
    pub consts: &'a [WireConsts],
    /// Its load multiplier.
    pub load_scale: f64,
    /// Its state (updated in place).
    pub y: &'a mut [f64],
    /// Its discrete memory (updated in place).
    pub disc: &'a mut [f64],
    /// Channel levels.
    pub level: &'a [f64],
    /// Channel duties (cycle-averaged power factors).
    pub duty: &'a [f64],
}

/// How a lane ended.
#[derive(Debug, Clone, Copy)]
pub enum Lane {
    /// Integrated to the end of the call, or stopped by the cancel flag.
    Done(Outcome),
    /// Left the lock-step at `time` after `steps` steps (its state is stored there): the
    /// caller integrates it alone from `time` on.
    Left {
        /// Time reached.
        time: f64,
        /// Steps taken so far.
        steps: u64,
    },
}

/// Work arrays of a lane group, reused across groups.
pub struct LaneWork<L> {
    k: [Vec<L>; 4],
    ytmp: Vec<L>,
    ynew: Vec<L>,
    y: Vec<L>,
    disc: Vec<L>,
    consts: Vec<WireConstsOf<L>>,
    level: Vec<L>,
    factor: Vec<L>,
    sc: ScratchOf<L>,
    ybuf: Vec<f64>,
    dbuf: Vec<f64>,
}

impl<L: Real> LaneWork<L> {
    /// Sized for a topology (inlined into each dispatched kernel, as its lane type needs).
    #[inline(always)]
    pub fn new(topo: &Topology) -> Self {
        let (n, nd, nc) = (topo.n_state(), topo.n_disc(), topo.channels());
        let z = L::default();
        LaneWork {
            k: std::array::from_fn(|_| vec![z; n]),
            ytmp: vec![z; n],
            ynew: vec![z; n],
            y: vec![z; n],
            disc: vec![z; nd],
            consts: Vec::with_capacity(topo.wires()),
            level: vec![z; nc],
            factor: vec![z; nc],
            sc: ScratchOf::new(topo),
            ybuf: vec![0.0; n],
            dbuf: vec![0.0; nd],
        }
    }
}

/// Everything about the systems' surroundings shared by a lane group.
#[derive(Clone, Copy)]
pub struct Shared<'a> {
    /// Shape.
    pub topo: Topology,
    /// Load law.
    pub load: &'a Load,
    /// Silicone stiffness, N/m.
    pub silicone_stiffness: f64,
    /// Channel circuit.
    pub circuit: Circuit,
    /// Level interpretation.
    pub kind: DriveKind,
}

/// Every value of `dst` from the systems' values `src`, system `l` into lane `l`: each vector
/// built at once, where [`LaneVec::set`] per lane and value would take `N` inserts.
#[inline(always)]
fn gather<const N: usize, L: LaneVec<N>>(src: [&[f64]; N], dst: &mut [L]) {
    let n = dst.len();
    let src: [&[f64]; N] = std::array::from_fn(|l| &src[l][..n]);
    for (i, d) in dst.iter_mut().enumerate() {
        *d = L::from_fn(|l| src[l][i]);
    }
}

/// Lane `l` of every value of `src` into `dst[l]`, for the lanes `keep` marks.
#[inline(always)]
fn scatter<const N: usize, L: LaneVec<N>>(src: &[L], dst: [&mut [f64]; N], keep: &[bool; N]) {
    let n = src.len();
    let dst = dst.map(|d| &mut d[..n]);
    for (i, v) in src.iter().enumerate() {
        for l in 0..N {
            if keep[l] {
                dst[l][i] = v.lane(l);
            }
        }
    }
}

/// Which lanes of `v` are all finite, by a sum of every value: a value that is not finite
/// makes it infinite or NaN. A sum that overflows flags a lane whose values are finite, which
/// then goes on alone (where the exact check passes): slower, never different.
#[inline(always)]
fn finite_lanes<const N: usize, L: LaneVec<N>>(v: &[L]) -> L::Mask {
    let mut acc = [L::default(); 8];
    let chunks = v.chunks_exact(8);
    for (a, &x) in acc.iter_mut().zip(chunks.remainder()) {
        *a += x;
    }
    for c in chunks {
        for (a, &x) in acc.iter_mut().zip(c) {
            *a += x;
        }
    }
    let sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    sum.finite()
}

/// Advance `N` systems, all at time `t_start`, to `t_end` with RK4 steps of at most `dt`.
/// Inlined into the kernel of each instruction set of [`crate::dispatch`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn integrate_lanes<const N: usize, L: LaneVec<N>>(
    sh: &Shared,
    sys: &mut [LaneSys; N],
    t_start: f64,
    t_end: f64,
    dt: f64,
    work: &mut LaneWork<L>,
    cancel: &AtomicBool,
) -> [Lane; N] {
    let topo = sh.topo;
    let nw = topo.wires();
    let LaneWork {
        k,
        ytmp,
        ynew,
        y,
        disc,
        consts,
        level,
        factor,
        sc,
        ybuf,
        dbuf,
    } = work;
    gather(std::array::from_fn(|l| &*sys[l].y), y);
    gather(std::array::from_fn(|l| &*sys[l].disc), disc);
    gather(std::array::from_fn(|l| sys[l].level), level);
    gather(std::array::from_fn(|l| sys[l].duty), factor);
    consts.clear();
    consts.extend(
        (0..nw).map(|w| WireConstsOf::from_lanes(std::array::from_fn(|l| &sys[l].consts[w]))),
    );
    let ctx = SystemCtxOf {
        topo,
        consts,
        load: sh.load,
        load_scale: L::from_fn(|l| sys[l].load_scale),
        silicone_stiffness: sh.silicone_stiffness,
        circuit: sh.circuit,
        kind: sh.kind,
    };
    let sd = StepDriveOf {
        level,
        factor,
        load_rate: L::splat(0.0),
        front_tolerance: 0.0,
    };
    let cancel_every = (CANCEL_WORK / (y.len() as u64).max(1)).clamp(1, CANCEL_EVERY);
    let mut result = [Lane::Left {
        time: t_start,
        steps: 0,
    }; N];
    let mut active = [true; N];
    let mut steps = 0u64;
    let mut t = t_start;
    // The one segment of the call (no breakpoints), cut as the scalar integrator cuts it.
    let tb = t_end;
    let leave = |l: usize,
                 t: f64,
                 steps: u64,
                 y: &[L],
                 disc: &[L],
                 sys: &mut [LaneSys; N],
                 result: &mut [Lane; N]| {
        store_lane(l, y, sys[l].y);
        store_lane(l, disc, sys[l].disc);
        result[l] = Lane::Left { time: t, steps };
    };
    let mut cancelled = false;
    if t_end - t > tiny(t_end) {
        while tb - t > tiny(tb) {
            let n = (((tb - t) / dt) * (1.0 - 1e-12)).ceil().max(1.0);
            // Branch choice at the step's start, per lane (a flip is rare).
            thermal(&ctx, y, &sd, sc);
            for w in 0..nw {
                let b = w * wv::N;
                let q = sc.w[w].q;
                let cooling = disc[w * wd::N + wd::BRANCH].gt(L::splat(0.5));
                let zero = L::splat(0.0);
                let flips = if !L::any(cooling) {
                    q.lt(zero)
                } else if L::all(cooling) {
                    q.gt(zero)
                } else {
                    L::or(
                        L::and(cooling, q.gt(zero)),
                        L::and(L::not(cooling), q.lt(zero)),
                    )
                };
                if !L::any(flips) {
                    continue;
                }
                for l in (0..N).filter(|&l| active[l]) {
                    let cooling = disc[w * wd::N + wd::BRANCH].lane(l) > 0.5;
                    let ql = q.lane(l);
                    if (cooling && ql > 0.0) || (!cooling && ql < 0.0) {
                        let mut dw = [0.0; wd::N];
                        store_lane(l, &disc[w * wd::N..(w + 1) * wd::N], &mut dw);
                        update_wire_branch(
                            &sys[l].consts[w],
                            y[b + wv::T].lane(l),
                            y[b + wv::XI].lane(l),
                            y[b + wv::SIG].lane(l),
                            ql,
                            &mut dw,
                        );
                        load_lane(l, &dw, &mut disc[w * wd::N..(w + 1) * wd::N]);
                    }
                }
            }
            let [k1, k2, k3, k4] = k;
            rhs_core(&ctx, t, y, disc, &sd, k1, sc);
            let h_even = (tb - t) / n;
            let to_band = past_front(time_to_band_entry(&ctx, y, disc, k1, false, FRONT_GAP), t);
            let stable = stable_step(&ctx, y, sc);
            let h_lanes = L::splat(h_even);
            let alone = L::or(to_band.lt(h_lanes), stable.lt(h_lanes));
            if L::any(alone) {
                for l in 0..N {
                    if active[l] && L::mask_lane(alone, l) {
                        // This lane's step ends at a frontier, or is beyond its stability
                        // limit: it goes on alone from here.
                        active[l] = false;
                        leave(l, t, steps, y, disc, sys, &mut result);
                    }
                }
                if !active.iter().any(|&a| a) {
                    return result;
                }
            }
            let (h, t_new) = if n == 1.0 {
                (h_even, tb)
            } else {
                (h_even, t + h_even)
            };
            let stages = (&k1[..], &mut k2[..], &mut k3[..], &mut k4[..]);
            rk4_stages(&ctx, t, h, y, disc, &sd, stages, ytmp, ynew, sc);
            let finite = finite_lanes(ynew);
            if !L::all(finite) {
                for l in 0..N {
                    if active[l] && !L::mask_lane(finite, l) {
                        // Alone, the lane reports the failure from this step's start.
                        active[l] = false;
                        leave(l, t, steps, y, disc, sys, &mut result);
                    }
                }
            }
            std::mem::swap(y, ynew);
            // (Never a prescribed load here: a blocked chain takes load at 0.)
            let event = project_quiet(&ctx, y, disc, L::splat(0.0));
            let events = if L::any(event) { N } else { 0 };
            for l in (0..events).filter(|&l| active[l] && L::mask_lane(event, l)) {
                store_lane(l, y, ybuf);
                store_lane(l, disc, dbuf);
                let one = SystemCtx {
                    topo,
                    consts: sys[l].consts,
                    load: sh.load,
                    load_scale: sys[l].load_scale,
                    silicone_stiffness: sh.silicone_stiffness,
                    circuit: sh.circuit,
                    kind: sh.kind,
                };
                project(&one, t_new, ybuf, dbuf);
                load_lane(l, ybuf, y);
                load_lane(l, dbuf, disc);
            }
            t = t_new;
            steps += 1;
            if steps.is_multiple_of(cancel_every) && cancel.load(Ordering::Relaxed) {
                cancelled = true;
                break;
            }
        }
    }
    let time = if cancelled { t } else { t_end };
    scatter(y, sys.each_mut().map(|s| &mut *s.y), &active);
    scatter(disc, sys.each_mut().map(|s| &mut *s.disc), &active);
    for l in (0..N).filter(|&l| active[l]) {
        result[l] = Lane::Done(Outcome {
            status: Status::Ok,
            steps,
            rejected: 0,
            time,
        });
    }
    result
}
