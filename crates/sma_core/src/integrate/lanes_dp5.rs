//! Adaptive Dormand-Prince 5(4) over lanes of systems, each lane at its own time with its own
//! step size and error control: one attempt of every lane per pass, the stages
//! ([`dp5::dp5_stages`]) and the right-hand side over the lane type `L` ([`LaneVec`]) with a step
//! per lane. A lane whose system ends its call (or fails, or stops at its step budget) retires and
//! takes the next system of the block, so the lanes stay busy while systems need different
//! numbers of steps. Every decision of the scalar solver (segments between breakpoints, the
//! controller's proposals, landing at frontiers and band entries with the wires behind held,
//! first-same-as-last reuse, projections after a step) is taken per lane with the scalar
//! solver's own code, so a system follows the step sequence of [`super::integrate_system`] and
//! ends with its bits.
//!
//! Used for adaptive calls without a prescribed temperature, sheath or total-form law.

#![allow(clippy::needless_range_loop)] // lane loops index several per-lane arrays at once

use super::dp5::{dp5_stages, StepController, K0};
use super::{
    error_scale, factors, hold_behind_frontier, next_break, past_front, tiny, Method, Outcome,
    Status, SysDrive, CANCEL_EVERY, CANCEL_WORK,
};
use crate::integrate::lanes::Shared;
use crate::load::interp_hold;
use crate::num::{LaneVec, Real};
use crate::params::{WireConsts, WireConstsOf};
use crate::system::{
    project, project_quiet, rhs_core, thermal, time_to_band_entry, update_wire_branch, ScratchOf,
    StepDriveOf, SystemCtx, SystemCtxOf, FRONT_TOLERANCE,
};
use crate::topology::{wd, wv, Topology};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};

/// One system's part of a call through lanes whose systems each keep their own time.
pub struct LaneJob<'a> {
    /// Its wires' constants.
    pub consts: &'a [WireConsts],
    /// Its load multiplier.
    pub load_scale: f64,
    /// Its state (updated in place).
    pub y: &'a mut [f64],
    /// Its discrete memory (updated in place).
    pub disc: &'a mut [f64],
    /// Step size the adaptive solver proposes next, carried across calls (0: none yet).
    pub last_h: &'a mut f64,
    /// Start of its call, s.
    pub from: f64,
    /// End of its call, s.
    pub to: f64,
    /// Channel levels.
    pub level: &'a [f64],
    /// Channel duties.
    pub duty: &'a [f64],
}

/// Work arrays of the adaptive lanes, reused across blocks.
pub struct DpLaneWork<L> {
    k: Vec<Vec<L>>,
    first: Vec<L>,
    ytmp: Vec<L>,
    ynew: Vec<L>,
    y: Vec<L>,
    disc: Vec<L>,
    consts: Vec<WireConstsOf<L>>,
    level: Vec<L>,
    factor: Vec<L>,
    load_rate: L,
    sc: ScratchOf<L>,
    scale: Vec<f64>,
    ybuf: Vec<f64>,
    dbuf: Vec<f64>,
    fbuf: Vec<f64>,
    saved: Vec<L>,
}

impl<L: Real> DpLaneWork<L> {
    /// Sized for a topology (inlined into each dispatched kernel, as its lane type needs).
    #[inline(always)]
    pub fn new(topo: &Topology) -> Self {
        let (n, nd, nc) = (topo.n_state(), topo.n_disc(), topo.channels());
        let z = L::default();
        DpLaneWork {
            k: (0..7).map(|_| vec![z; n]).collect(),
            first: vec![z; n],
            ytmp: vec![z; n],
            ynew: vec![z; n],
            y: vec![z; n],
            disc: vec![z; nd],
            consts: Vec::with_capacity(topo.wires()),
            level: vec![z; nc],
            factor: vec![z; nc],
            load_rate: z,
            sc: ScratchOf::new(topo),
            scale: error_scale(topo.wires(), n),
            ybuf: vec![0.0; n],
            dbuf: vec![0.0; nd],
            fbuf: vec![0.0; nc],
            saved: Vec::with_capacity(2 * topo.wires()),
        }
    }
}

/// What one lane is doing: its system (an index into the jobs) and where that system stands.
struct Slot {
    job: Option<usize>,
    t: f64,
    /// End of the current segment (the next breakpoint); `None` between segments.
    tb: Option<f64>,
    ctl: StepController,
    k0: K0,
    steps: u64,
    rejected: u64,
    /// This pass's attempt: its step and whether it was cut to land on `tb`.
    h: f64,
    clipped: bool,
    held: Vec<(usize, f64)>,
    drive: SysDrive,
}

#[inline(always)]
pub(super) fn store_lane<const N: usize, L: LaneVec<N>>(l: usize, src: &[L], dst: &mut [f64]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = s.lane(l);
    }
}

#[inline(always)]
pub(super) fn load_lane<const N: usize, L: LaneVec<N>>(l: usize, src: &[f64], dst: &mut [L]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        d.set(l, s);
    }
}

#[inline(always)]
pub(super) fn mask_of<const N: usize, L: LaneVec<N>>(b: [bool; N]) -> L::Mask {
    L::from_fn(
        #[inline(always)]
        |l| if b[l] { 1.0 } else { 0.0 },
    )
    .gt(L::splat(0.5))
}

/// The scalar context of the system in a lane.
pub(super) fn ctx_of<'a>(sh: &'a Shared, job: &'a LaneJob) -> SystemCtx<'a> {
    SystemCtx {
        topo: sh.topo,
        consts: job.consts,
        load: sh.load,
        load_scale: job.load_scale,
        silicone_stiffness: sh.silicone_stiffness,
        circuit: sh.circuit,
        kind: sh.kind,
    }
}

/// Integrate every job with `method` (adaptive) through lanes of `N` systems, writing each
/// job's outcome into `out` (left `None` for jobs not started when the cancel flag rose).
/// Inlined into the kernel of each instruction set of [`crate::dispatch`].
#[inline(always)]
pub fn integrate_lanes_dp5<const N: usize, L: LaneVec<N>>(
    sh: &Shared,
    jobs: &mut [LaneJob],
    method: Method,
    resolved_period: Option<f64>,
    work: &mut DpLaneWork<L>,
    cancel: &AtomicBool,
    out: &mut [Option<Outcome>],
) {
    let Method::Adaptive {
        rtol,
        atol,
        max_steps,
        h_min,
        h_max,
    } = method
    else {
        unreachable!("the adaptive lanes run adaptive calls")
    };
    let topo = sh.topo;
    let nw = topo.wires();
    let nc = topo.channels();
    let DpLaneWork {
        k,
        first,
        ytmp,
        ynew,
        y,
        disc,
        consts,
        level,
        factor,
        load_rate,
        sc,
        scale,
        ybuf,
        dbuf,
        fbuf,
        saved,
    } = work;
    let breaks = sh.load.breakpoints();
    let cancel_every = (CANCEL_WORK / (y.len() as u64).max(1)).clamp(1, CANCEL_EVERY);
    let controller = |h_prop| StepController {
        h_prop,
        rtol,
        atol,
        max_steps,
        h_min,
        h_max,
    };
    let mut slots: [Slot; N] = std::array::from_fn(|_| Slot {
        job: None,
        t: 0.0,
        tb: None,
        ctl: controller(0.0),
        k0: K0::Stale,
        steps: 0,
        rejected: 0,
        h: 0.0,
        clipped: false,
        held: Vec::new(),
        drive: SysDrive {
            level: vec![0.0; nc],
            duty: vec![0.0; nc],
            resolved_period,
            t0: 0.0,
        },
    });
    let mut next = 0;
    let mut load_scale = L::splat(0.0);
    let mut stopping = false;
    // Consts of lanes without a system: any system's (their results are not read).
    let mut lane_job = [0usize; N];
    loop {
        // Each lane's attempt of this pass: retire systems that are done, refill, open segments.
        let mut refilled = false;
        for l in 0..N {
            loop {
                let slot = &mut slots[l];
                let Some(j) = slot.job else {
                    // As on the scalar path, no system starts once the cancel flag is up.
                    stopping |= cancel.load(Ordering::Relaxed);
                    if stopping || next >= jobs.len() {
                        break;
                    }
                    // The next system takes the lane.
                    let job = &jobs[next];
                    let h_start = if *job.last_h > 0.0 {
                        *job.last_h
                    } else {
                        1e-4_f64.min(job.to - job.from)
                    };
                    *slot = Slot {
                        job: Some(next),
                        t: job.from,
                        tb: None,
                        ctl: controller(h_start),
                        k0: K0::Stale,
                        steps: 0,
                        rejected: 0,
                        h: 0.0,
                        clipped: false,
                        held: std::mem::take(&mut slot.held),
                        drive: std::mem::take(&mut slot.drive),
                    };
                    slot.drive.level.copy_from_slice(job.level);
                    slot.drive.duty.copy_from_slice(job.duty);
                    slot.drive.t0 = job.from;
                    load_lane(l, job.y, y);
                    load_lane(l, job.disc, disc);
                    load_lane(l, job.level, level);
                    load_scale.set(l, job.load_scale);
                    lane_job[l] = next;
                    refilled = true;
                    next += 1;
                    continue;
                };
                let t_end = jobs[j].to;
                let tb = match slot.tb {
                    Some(tb) => tb,
                    None => {
                        if t_end - slot.t <= tiny(t_end) {
                            retire(l, slot, &mut jobs[j], y, disc, Status::Ok, t_end, out);
                            continue;
                        }
                        // A segment: up to the next breakpoint, at its power factors.
                        let tb = next_break(slot.t, t_end, &slot.drive, breaks);
                        let mid = 0.5 * (slot.t + tb);
                        factors(mid, &slot.drive, fbuf);
                        load_lane(l, fbuf, factor);
                        load_rate.set(l, segment_load_rate(sh.load, mid));
                        slot.tb = Some(tb);
                        slot.k0 = K0::Stale;
                        tb
                    }
                };
                if tb - slot.t <= tiny(tb) {
                    // The segment ran to its end.
                    *jobs[j].last_h = slot.ctl.h_prop;
                    slot.tb = None;
                    continue;
                }
                if slot.steps + slot.rejected >= slot.ctl.max_steps {
                    let t = slot.t;
                    retire(l, slot, &mut jobs[j], y, disc, Status::StepBudget, t, out);
                    continue;
                }
                (slot.h, slot.clipped) = slot.ctl.propose(slot.t, tb);
                break;
            }
        }
        let active: [bool; N] = std::array::from_fn(|l| slots[l].job.is_some());
        if !active.iter().any(|&a| a) {
            return;
        }
        if refilled {
            consts.clear();
            consts.extend((0..nw).map(|w| {
                WireConstsOf::from_lanes(std::array::from_fn(|l| &jobs[lane_job[l]].consts[w]))
            }));
        }
        let ctx = SystemCtxOf {
            topo,
            consts,
            load: sh.load,
            load_scale,
            silicone_stiffness: sh.silicone_stiffness,
            circuit: sh.circuit,
            kind: sh.kind,
        };
        let sd = StepDriveOf {
            level,
            factor,
            load_rate: *load_rate,
            front_tolerance: FRONT_TOLERANCE,
        };

        // The first stage: reused from the last attempt (rejected), from the last stage
        // (first same as last, unless a wire changes branch), or evaluated.
        let fsal: [bool; N] = std::array::from_fn(|l| active[l] && slots[l].k0 == K0::Fsal);
        let stale: [bool; N] = std::array::from_fn(|l| active[l] && slots[l].k0 == K0::Stale);
        if (0..N).any(|l| fsal[l] || stale[l]) {
            thermal(&ctx, y, &sd, sc);
            let mut flipped = [false; N];
            for w in 0..nw {
                let b = w * wv::N;
                let q = sc.w[w].q;
                let cooling = disc[w * wd::N + wd::BRANCH].gt(L::splat(0.5));
                let zero = L::splat(0.0);
                let flips = L::or(
                    L::and(cooling, q.gt(zero)),
                    L::and(L::not(cooling), q.lt(zero)),
                );
                if !L::any(flips) {
                    continue;
                }
                for l in (0..N).filter(|&l| fsal[l] || stale[l]) {
                    let mut dw = [0.0; wd::N];
                    store_lane(l, &disc[w * wd::N..(w + 1) * wd::N], &mut dw);
                    if update_wire_branch(
                        &jobs[lane_job[l]].consts[w],
                        y[b + wv::T].lane(l),
                        y[b + wv::XI].lane(l),
                        y[b + wv::SIG].lane(l),
                        q.lane(l),
                        &mut dw,
                    ) {
                        flipped[l] = true;
                        load_lane(l, &dw, &mut disc[w * wd::N..(w + 1) * wd::N]);
                    }
                }
            }
            let eval: [bool; N] = std::array::from_fn(|l| stale[l] || (fsal[l] && flipped[l]));
            let reuse = mask_of::<N, L>(std::array::from_fn(|l| fsal[l] && !flipped[l]));
            let t0 = slots.iter().find(|s| s.job.is_some()).map_or(0.0, |s| s.t);
            if eval.iter().any(|&e| e) {
                rhs_core(&ctx, t0, y, disc, &sd, first, sc);
                let eval = mask_of::<N, L>(eval);
                let (k_first, rest) = k.split_at_mut(1);
                for ((k0, &f), &k6) in k_first[0].iter_mut().zip(first.iter()).zip(&rest[5]) {
                    *k0 = L::select(eval, f, L::select(reuse, k6, *k0));
                }
            } else {
                let (k_first, rest) = k.split_at_mut(1);
                for (k0, &k6) in k_first[0].iter_mut().zip(&rest[5]) {
                    *k0 = L::select(reuse, k6, *k0);
                }
            }
        }

        // Land just inside a band or just past a frontier, with the wires behind it held.
        let to_band = time_to_band_entry(&ctx, y, disc, &k[0], true, FRONT_TOLERANCE);
        for l in (0..N).filter(|&l| active[l]) {
            let slot = &mut slots[l];
            let to_band = past_front(to_band.lane(l), slot.t);
            slot.held.clear();
            if to_band < slot.h {
                (slot.h, slot.clipped) = (to_band, false);
                store_lane(l, y, ybuf);
                store_lane(l, disc, dbuf);
                let one = ctx_of(sh, &jobs[lane_job[l]]);
                hold_behind_frontier(&one, ybuf, dbuf, FRONT_TOLERANCE, &mut slot.held);
                for &(w, _) in &slot.held {
                    disc[w * wd::N + wd::FRONT].set(l, dbuf[w * wd::N + wd::FRONT]);
                }
            }
        }
        let h = L::from_fn(|l| if active[l] { slots[l].h } else { 0.0 });
        let t0 = slots.iter().find(|s| s.job.is_some()).map_or(0.0, |s| s.t);
        let err = dp5_stages(
            &ctx,
            t0,
            h,
            y,
            disc,
            &sd,
            k,
            ytmp,
            ynew,
            sc,
            scale,
            (rtol, atol),
        );
        for l in (0..N).filter(|&l| active[l]) {
            for &(w, front) in &slots[l].held {
                disc[w * wd::N + wd::FRONT].set(l, front);
            }
        }
        // Loops, not iterator adapters: these run inside the dispatched kernel only if inlined.
        let mut finite = L::mask(true);
        for v in ynew.iter() {
            finite = L::and(finite, v.finite());
        }
        let mut accepted = [false; N];
        for l in 0..N {
            let e = err.lane(l);
            accepted[l] = active[l] && e.is_finite() && L::mask_lane(finite, l) && e <= 1.0;
        }
        let take = mask_of::<N, L>(accepted);
        for (yi, &yn) in y.iter_mut().zip(ynew.iter()) {
            *yi = L::select(take, yn, *yi);
        }
        for l in (0..N).filter(|&l| accepted[l]) {
            let slot = &mut slots[l];
            let tb = slot.tb.unwrap_or(slot.t);
            slot.t = if slot.clipped { tb } else { slot.t + slot.h };
        }
        let t_new = std::array::from_fn(|l| slots[l].t);
        let bufs = (&mut ybuf[..], &mut dbuf[..], &mut *saved);
        let projected = project_lanes(sh, jobs, &lane_job, &ctx, y, disc, accepted, t_new, bufs);
        for l in (0..N).filter(|&l| active[l]) {
            let slot = &mut slots[l];
            let j = lane_job[l];
            let e = err.lane(l);
            if accepted[l] {
                // The last stage saw the held frontiers: it is no first stage for the next step.
                slot.k0 = if projected[l] || !slot.held.is_empty() {
                    K0::Stale
                } else {
                    K0::Fsal
                };
                slot.steps += 1;
                slot.ctl.accept(e, slot.h, slot.clipped);
            } else {
                // y and the branch memory are unchanged: so is the first stage.
                slot.k0 = K0::Fresh;
                slot.rejected += 1;
                let finite = e.is_finite() && L::mask_lane(finite, l);
                if let Some(status) = slot.ctl.reject(e, slot.h, finite) {
                    let t = slot.t;
                    retire(l, slot, &mut jobs[j], y, disc, status, t, out);
                    continue;
                }
            }
            if (slot.steps + slot.rejected).is_multiple_of(cancel_every)
                && cancel.load(Ordering::Relaxed)
            {
                stopping = true;
            }
        }
        if stopping {
            // Ctrl-C: every lane stops where it is, and no system starts.
            for l in 0..N {
                if let Some(j) = slots[l].job {
                    let t = slots[l].t;
                    retire(l, &mut slots[l], &mut jobs[j], y, disc, Status::Ok, t, out);
                }
            }
            return;
        }
    }
}

/// After a pass, the projection of the lanes in `take` (their step was accepted), each at its
/// time `t_new`: over the lanes where nothing discrete happens ([`project_quiet`]), with
/// [`project`] on each of the others. Lanes not in `take` are left as they were. Returns per lane
/// what [`project`] returns (whether anything the right-hand side reads changed): on a quiet
/// lane, whether a wire reached the end of its band (its frontier moves there).
#[allow(clippy::too_many_arguments)] // the lanes, their systems and the work arrays
#[inline(always)]
pub(super) fn project_lanes<const N: usize, L: LaneVec<N>>(
    sh: &Shared,
    jobs: &[LaneJob],
    lane_job: &[usize; N],
    ctx: &SystemCtxOf<L>,
    y: &mut [L],
    disc: &mut [L],
    take: [bool; N],
    t_new: [f64; N],
    (ybuf, dbuf, saved): (&mut [f64], &mut [f64], &mut Vec<L>),
) -> [bool; N] {
    let nw = sh.topo.wires();
    saved.clear();
    for w in 0..nw {
        saved.push(disc[w * wd::N + wd::FRONT]);
        saved.push(disc[w * wd::N + wd::PEAK]);
    }
    let event = project_quiet(ctx, y, disc);
    let keep = mask_of::<N, L>(take);
    let (zero, pi) = (L::splat(0.0), L::splat(PI));
    let mut reached = L::mask(false);
    for w in 0..nw {
        let dw = &mut disc[w * wd::N..(w + 1) * wd::N];
        let (before, after) = (saved[2 * w], dw[wd::FRONT]);
        dw[wd::FRONT] = L::select(keep, after, before);
        dw[wd::PEAK] = L::select(keep, dw[wd::PEAK], saved[2 * w + 1]);
        // `band_target` of `project`: a branch with an anchor whose frontier was inside the band
        // and whose angle reached its end (the fraction is at the end value on a quiet lane).
        let cooling = dw[wd::BRANCH].gt(L::splat(0.5));
        let end = L::select(cooling, zero, pi);
        let inside = L::select_mask(cooling, before.gt(zero), pi.gt(before));
        let at_end = L::and(after.ge(end), end.ge(after));
        let anchored = dw[wd::COEF].lt(zero);
        reached = L::or(reached, L::and(anchored, L::and(inside, at_end)));
    }
    let mut changed = [false; N];
    for l in (0..N).filter(|&l| take[l]) {
        if L::mask_lane(event, l) {
            store_lane(l, y, ybuf);
            store_lane(l, disc, dbuf);
            changed[l] = project(&ctx_of(sh, &jobs[lane_job[l]]), t_new[l], ybuf, dbuf);
            load_lane(l, ybuf, y);
            load_lane(l, dbuf, disc);
        } else {
            changed[l] = L::mask_lane(reached, l);
        }
    }
    changed
}

/// The rate of a prescribed contraction over a segment around `mid` (0 for other loads).
pub(super) fn segment_load_rate(load: &crate::load::Load, mid: f64) -> f64 {
    match load {
        crate::load::Load::Prescribed { t, x } => interp_hold(t, x, mid).1,
        _ => 0.0,
    }
}

/// Store lane `l`'s system back into its job and record its outcome; the lane is free.
#[allow(clippy::too_many_arguments)] // the lane, its system and where the outcome goes
#[inline(always)]
fn retire<const N: usize, L: LaneVec<N>>(
    l: usize,
    slot: &mut Slot,
    job: &mut LaneJob,
    y: &[L],
    disc: &[L],
    status: Status,
    time: f64,
    out: &mut [Option<Outcome>],
) {
    let Some(j) = slot.job.take() else { return };
    let outcome = Outcome {
        status,
        steps: slot.steps,
        rejected: slot.rejected,
        time,
    };
    hand_back(l, job, y, disc, outcome, &mut out[j]);
    slot.tb = None;
}

/// Store lane `l`'s system back into its job, with its outcome.
#[inline(always)]
pub(super) fn hand_back<const N: usize, L: LaneVec<N>>(
    l: usize,
    job: &mut LaneJob,
    y: &[L],
    disc: &[L],
    outcome: Outcome,
    out: &mut Option<Outcome>,
) {
    store_lane(l, y, job.y);
    store_lane(l, disc, job.disc);
    *out = Some(outcome);
}
