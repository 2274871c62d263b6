//! The lane-slot driver of the lanes whose systems each keep their own time and step (adaptive
//! DP5 in [`super::lanes_dp5`], RK4 in [`super::lanes_rk4`]). Each of the `N` lanes holds one
//! system of the block (a [`Slot`]): the driver opens its segments between breakpoints (the
//! power factors and load rate of each), retires a system that ends its call, fails or is
//! stopped by the cancel flag (storing it back with its outcome), and refills the lane with the
//! next system. What a lane does per step is the method's ([`LaneMethod::pass`], one attempt of
//! every lane per pass), with the per-lane helpers of [`Pass`]. Driver, method and helpers are
//! generic over the lane type and `#[inline(always)]`, so that all of it compiles inside each
//! dispatched kernel of [`crate::dispatch`].

#![allow(clippy::needless_range_loop)] // lane loops index several per-lane arrays at once

use super::lanes::Shared;
use super::{
    factors, hold_behind_frontier, next_break, tiny, Outcome, Status, SysDrive, CANCEL_EVERY,
    CANCEL_WORK,
};
use crate::load::interp_hold;
use crate::num::{LaneVec, Real};
use crate::params::{WireConsts, WireConstsOf};
use crate::system::{
    project, project_quiet, update_wire_branch, ScratchOf, StepDriveOf, SystemCtx, SystemCtxOf,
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

/// The lanes' state, constants and drive, and the scalar buffers of one lane: what every method
/// shares, reused across blocks.
pub struct SlotLanes<L> {
    y: Vec<L>,
    disc: Vec<L>,
    consts: Vec<WireConstsOf<L>>,
    level: Vec<L>,
    factor: Vec<L>,
    sc: ScratchOf<L>,
    ybuf: Vec<f64>,
    dbuf: Vec<f64>,
    fbuf: Vec<f64>,
    saved: Vec<L>,
}

impl<L: Real> SlotLanes<L> {
    /// Sized for a topology (inlined into each dispatched kernel, as its lane type needs).
    #[inline(always)]
    pub fn new(topo: &Topology) -> Self {
        let (n, nd, nc) = (topo.n_state(), topo.n_disc(), topo.channels());
        let z = L::default();
        SlotLanes {
            y: vec![z; n],
            disc: vec![z; nd],
            consts: Vec::with_capacity(topo.wires()),
            level: vec![z; nc],
            factor: vec![z; nc],
            sc: ScratchOf::new(topo),
            ybuf: vec![0.0; n],
            dbuf: vec![0.0; nd],
            fbuf: vec![0.0; nc],
            saved: Vec::with_capacity(2 * topo.wires()),
        }
    }
}

/// What one lane is doing: its system (an index into the jobs) and where that system stands.
pub(super) struct Slot<S> {
    pub job: Option<usize>,
    pub t: f64,
    /// End of the current segment (the next breakpoint); `None` between segments.
    pub tb: Option<f64>,
    pub steps: u64,
    pub rejected: u64,
    /// Wires held behind their frontier for this pass's step, with the frontier each had.
    pub held: Vec<(usize, f64)>,
    pub drive: SysDrive,
    /// The method's own per-lane state.
    pub own: S,
}

/// What a method does with the lanes: its per-lane state, its hooks at the driver's decisions
/// and its pass (one step or attempt of every lane that holds a system).
pub(super) trait LaneMethod<const N: usize, L: LaneVec<N>> {
    /// Per-lane state of the method.
    type Own;
    /// How close (rad) behind its frontier a wire already transforms ([`StepDriveOf`]).
    const FRONT_TOLERANCE: f64;
    /// The state of a lane without a system.
    fn idle(&self) -> Self::Own;
    /// A system takes the lane.
    fn start(&self, own: &mut Self::Own, job: &LaneJob);
    /// A segment opens.
    fn open_segment(own: &mut Self::Own);
    /// The segment ending at `tb` ran to its end.
    fn close_segment(slot: &mut Slot<Self::Own>, job: &mut LaneJob, tb: f64);
    /// Before the pass, in a segment ending at `tb`: the lane's step, or why it stops there.
    fn ready(slot: &mut Slot<Self::Own>, tb: f64) -> Option<Status>;
    /// One step or attempt of every lane in `p.active`.
    fn pass(&mut self, p: &mut Pass<'_, '_, N, L, Self::Own>);
}

/// One pass over the lanes: the lanes' state with their context and drive, the slots and the
/// systems they hold.
pub(super) struct Pass<'p, 'j, const N: usize, L: LaneVec<N>, S> {
    pub sh: &'p Shared<'p>,
    pub ctx: &'p SystemCtxOf<'p, L>,
    pub sd: &'p StepDriveOf<'p, L>,
    pub y: &'p mut [L],
    pub disc: &'p mut [L],
    pub sc: &'p mut ScratchOf<L>,
    pub slots: &'p mut [Slot<S>; N],
    /// Which lanes hold a system at the start of the pass.
    pub active: [bool; N],
    /// One lane's state and discrete memory, for the scalar code.
    pub ybuf: &'p mut [f64],
    pub dbuf: &'p mut [f64],
    saved: &'p mut Vec<L>,
    pub jobs: &'p mut [LaneJob<'j>],
    /// The job of each lane's system (of any system for a lane without one).
    pub lane_job: &'p [usize; N],
    out: &'p mut [Option<Outcome>],
}

impl<const N: usize, L: LaneVec<N>, S> Pass<'_, '_, N, L, S> {
    /// The time of the first lane that holds a system (the right-hand side's `t` argument).
    #[inline(always)]
    pub fn t_any(&self) -> f64 {
        self.slots
            .iter()
            .find(|s| s.job.is_some())
            .map_or(0.0, |s| s.t)
    }

    /// The branch of every wire of the lanes in `which` at the step's start (`sc` holds the
    /// thermal part there): a flip runs the scalar code on the one lane. Which lanes flipped.
    #[inline(always)]
    pub fn update_branches(&mut self, which: [bool; N]) -> [bool; N] {
        let mut flipped = [false; N];
        for w in 0..self.sh.topo.wires() {
            let b = w * wv::N;
            let q = self.sc.w[w].q;
            let cooling = self.disc[w * wd::N + wd::BRANCH].gt(L::splat(0.5));
            let zero = L::splat(0.0);
            let flips = L::or(
                L::and(cooling, q.gt(zero)),
                L::and(L::not(cooling), q.lt(zero)),
            );
            if !L::any(flips) {
                continue;
            }
            for l in (0..N).filter(|&l| which[l]) {
                let mut dw = [0.0; wd::N];
                store_lane(l, &self.disc[w * wd::N..(w + 1) * wd::N], &mut dw);
                if update_wire_branch(
                    &self.jobs[self.lane_job[l]].consts[w],
                    self.y[b + wv::T].lane(l),
                    self.y[b + wv::XI].lane(l),
                    self.y[b + wv::SIG].lane(l),
                    q.lane(l),
                    &mut dw,
                ) {
                    flipped[l] = true;
                    load_lane(l, &dw, &mut self.disc[w * wd::N..(w + 1) * wd::N]);
                }
            }
        }
        flipped
    }

    /// Lane `l`'s step lands past a frontier: hold its wires behind theirs for the step.
    #[inline(always)]
    pub fn hold(&mut self, l: usize) {
        store_lane(l, self.y, self.ybuf);
        store_lane(l, self.disc, self.dbuf);
        let one = ctx_of(self.sh, &self.jobs[self.lane_job[l]]);
        let held = &mut self.slots[l].held;
        hold_behind_frontier(&one, self.ybuf, self.dbuf, self.sd.front_tolerance, held);
        for &(w, _) in held.iter() {
            self.disc[w * wd::N + wd::FRONT].set(l, self.dbuf[w * wd::N + wd::FRONT]);
        }
    }

    /// After the stages, the held wires of the lanes in `which` get their frontiers back.
    #[inline(always)]
    pub fn release(&mut self, which: [bool; N]) {
        for l in (0..N).filter(|&l| which[l]) {
            for &(w, front) in &self.slots[l].held {
                self.disc[w * wd::N + wd::FRONT].set(l, front);
            }
        }
    }

    /// The lanes in `take` take `ynew`, are projected at their times `t_new`
    /// ([`project_lanes`]); per lane, whether anything the right-hand side reads changed.
    #[inline(always)]
    pub fn take(&mut self, ynew: &[L], take: [bool; N], t_new: [f64; N]) -> [bool; N] {
        let keep = mask_of::<N, L>(take);
        for (yi, &yn) in self.y.iter_mut().zip(ynew.iter()) {
            *yi = L::select(keep, yn, *yi);
        }
        let bufs = (&mut self.ybuf[..], &mut self.dbuf[..], &mut *self.saved);
        project_lanes(
            self.sh,
            self.jobs,
            self.lane_job,
            self.ctx,
            self.y,
            self.disc,
            take,
            t_new,
            bufs,
        )
    }

    /// Retire lane `l`'s system with `status` at `time`; the lane is free.
    #[inline(always)]
    pub fn retire(&mut self, l: usize, status: Status, time: f64) {
        let (y, disc) = (&*self.y, &*self.disc);
        retire(
            l,
            &mut self.slots[l],
            self.jobs,
            y,
            disc,
            status,
            time,
            self.out,
        );
    }
}

/// Which lanes of `v` are all finite. Loops, not iterator adapters: this runs inside the
/// dispatched kernel only if inlined.
#[inline(always)]
pub(super) fn finite_lanes<const N: usize, L: LaneVec<N>>(v: &[L]) -> L::Mask {
    let mut finite = L::mask(true);
    for x in v.iter() {
        finite = L::and(finite, x.finite());
    }
    finite
}

/// Integrate every job with `method` through lanes of `N` systems, writing each job's outcome
/// into `out` (left `None` for jobs not started when the cancel flag rose).
#[inline(always)]
pub(super) fn drive_slots<const N: usize, L: LaneVec<N>, M: LaneMethod<N, L>>(
    sh: &Shared,
    jobs: &mut [LaneJob],
    resolved_period: Option<f64>,
    method: &mut M,
    lanes: &mut SlotLanes<L>,
    cancel: &AtomicBool,
    out: &mut [Option<Outcome>],
) {
    let topo = sh.topo;
    let nw = topo.wires();
    let nc = topo.channels();
    let SlotLanes {
        y,
        disc,
        consts,
        level,
        factor,
        sc,
        ybuf,
        dbuf,
        fbuf,
        saved,
    } = lanes;
    let breaks = sh.load.breakpoints();
    let cancel_every = (CANCEL_WORK / (y.len() as u64).max(1)).clamp(1, CANCEL_EVERY);
    let mut slots: [Slot<M::Own>; N] = std::array::from_fn(|_| Slot {
        job: None,
        t: 0.0,
        tb: None,
        steps: 0,
        rejected: 0,
        held: Vec::new(),
        drive: SysDrive {
            level: vec![0.0; nc],
            duty: vec![0.0; nc],
            resolved_period,
            t0: 0.0,
        },
        own: method.idle(),
    });
    let mut next = 0;
    let mut load_scale = L::splat(0.0);
    let mut load_rate = L::splat(0.0);
    let mut stopping = false;
    // Consts of lanes without a system: any system's (their results are not read).
    let mut lane_job = [0usize; N];
    loop {
        // Each lane's step of this pass: retire systems that are done, refill, open segments.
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
                    slot.job = Some(next);
                    slot.t = job.from;
                    slot.tb = None;
                    slot.steps = 0;
                    slot.rejected = 0;
                    method.start(&mut slot.own, job);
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
                            retire(l, slot, jobs, y, disc, Status::Ok, t_end, out);
                            continue;
                        }
                        // A segment: up to the next breakpoint, at its power factors.
                        let tb = next_break(slot.t, t_end, &slot.drive, breaks);
                        let mid = 0.5 * (slot.t + tb);
                        factors(mid, &slot.drive, fbuf);
                        load_lane(l, fbuf, factor);
                        load_rate.set(l, segment_load_rate(sh.load, mid));
                        slot.tb = Some(tb);
                        M::open_segment(&mut slot.own);
                        tb
                    }
                };
                if tb - slot.t <= tiny(tb) {
                    // The segment ran to its end.
                    M::close_segment(slot, &mut jobs[j], tb);
                    slot.tb = None;
                    continue;
                }
                if let Some(status) = M::ready(slot, tb) {
                    let t = slot.t;
                    retire(l, slot, jobs, y, disc, status, t, out);
                    continue;
                }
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
            load_rate,
            front_tolerance: M::FRONT_TOLERANCE,
        };
        method.pass(&mut Pass {
            sh,
            ctx: &ctx,
            sd: &sd,
            y: &mut y[..],
            disc: &mut disc[..],
            sc: &mut *sc,
            slots: &mut slots,
            active,
            ybuf: &mut ybuf[..],
            dbuf: &mut dbuf[..],
            saved: &mut *saved,
            jobs: &mut *jobs,
            lane_job: &lane_job,
            out: &mut *out,
        });
        for l in (0..N).filter(|&l| active[l]) {
            let slot = &slots[l];
            if slot.job.is_some()
                && (slot.steps + slot.rejected).is_multiple_of(cancel_every)
                && cancel.load(Ordering::Relaxed)
            {
                stopping = true;
            }
        }
        if stopping {
            // Ctrl-C: every lane stops where it is, and no system starts.
            for l in 0..N {
                let t = slots[l].t;
                retire(l, &mut slots[l], jobs, y, disc, Status::Ok, t, out);
            }
            return;
        }
    }
}

/// Lane `l` of every vector of `src`, into `dst` (one system's values out of its lane).
#[inline(always)]
pub(super) fn store_lane<const N: usize, L: LaneVec<N>>(l: usize, src: &[L], dst: &mut [f64]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = s.lane(l);
    }
}

/// `src` into lane `l` of every vector of `dst` (one system's values into its lane).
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

/// After a pass, the projection of the lanes in `take` (their step was accepted), each at its
/// time `t_new`: over the lanes where nothing discrete happens ([`project_quiet`]), with
/// [`project`] on each of the others. Lanes not in `take` are left as they were. Returns per lane
/// what [`project`] returns (whether anything the right-hand side reads changed): on a quiet
/// lane, whether a wire reached the end of its band (its frontier moves there).
#[allow(clippy::too_many_arguments)] // the lanes, their systems and the work arrays
#[inline(always)]
fn project_lanes<const N: usize, L: LaneVec<N>>(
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
    let held_at = match sh.load {
        crate::load::Load::Prescribed { t, x } => L::from_fn(|l| interp_hold(t, x, t_new[l]).0),
        _ => L::splat(0.0),
    };
    let event = project_quiet(ctx, y, disc, held_at);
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
fn segment_load_rate(load: &crate::load::Load, mid: f64) -> f64 {
    match load {
        crate::load::Load::Prescribed { t, x } => interp_hold(t, x, mid).1,
        _ => 0.0,
    }
}

/// Store lane `l`'s system (if it holds one) back into its job with its outcome; the lane is
/// free.
#[allow(clippy::too_many_arguments)] // the lane, its system and where the outcome goes
#[inline(always)]
fn retire<const N: usize, L: LaneVec<N>, S>(
    l: usize,
    slot: &mut Slot<S>,
    jobs: &mut [LaneJob],
    y: &[L],
    disc: &[L],
    status: Status,
    time: f64,
    out: &mut [Option<Outcome>],
) {
    let Some(j) = slot.job.take() else { return };
    let job = &mut jobs[j];
    store_lane(l, y, job.y);
    store_lane(l, disc, job.disc);
    out[j] = Some(Outcome {
        status,
        steps: slot.steps,
        rejected: slot.rejected,
        time,
    });
    slot.tb = None;
}
