//! Fixed-step RK4 over lanes of systems that each keep their own time and step: for the calls
//! whose systems cannot share one partition of the call (resolved PWM, whose switch edges follow
//! each system's duties; a prescribed load's breakpoints; a joint), where the lock-step kernel
//! ([`super::lanes`]) does not apply. Every lane takes the step the scalar integrator
//! ([`super::rk4`]) takes for its system (an even partition of its segment, at most its stability
//! limit, shortened to land past a frontier with the wires behind it held), the stages run over
//! the lane type with a step per lane ([`rk4_stages_each`]), and a lane whose system ends its
//! call, or fails, takes the next system of the block. A system ends with the bits it gets alone.

#![allow(clippy::needless_range_loop)] // lane loops index several per-lane arrays at once

use super::lanes::Shared;
use super::lanes_dp5::{
    ctx_of, hand_back, load_lane, mask_of, project_lanes, segment_load_rate, store_lane, LaneJob,
};
use super::rk4::{rk4_stages_each, MAX_SPLITS, MAX_SUBSTEPS};
use super::{
    factors, hold_behind_frontier, meet_frontier, next_break, past_front, stable_step, tiny,
    Outcome, Status, SysDrive, CANCEL_EVERY, CANCEL_WORK, FRONT_GAP,
};
use crate::num::{LaneVec, Real};
use crate::params::WireConstsOf;
use crate::system::{
    rhs_core, thermal, time_to_band_entry, update_wire_branch, ScratchOf, StepDriveOf, SystemCtxOf,
};
use crate::topology::{wd, wv, Topology};
use std::sync::atomic::{AtomicBool, Ordering};

/// Work arrays of the RK4 lanes, reused across blocks.
pub struct Rk4LaneWork<L> {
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
    fbuf: Vec<f64>,
    saved: Vec<L>,
}

impl<L: Real> Rk4LaneWork<L> {
    /// Sized for a topology (inlined into each dispatched kernel, as its lane type needs).
    #[inline(always)]
    pub fn new(topo: &Topology) -> Self {
        let (n, nd, nc) = (topo.n_state(), topo.n_disc(), topo.channels());
        let z = L::default();
        Rk4LaneWork {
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
    /// Steps in a row shortened to land past a frontier.
    splits: u32,
    steps: u64,
    /// This pass's step: its length, where it ends, whether it lands past a frontier.
    h: f64,
    t_new: f64,
    held: Vec<(usize, f64)>,
    drive: SysDrive,
}

/// Integrate every job with RK4 steps of at most `dt` through lanes of `N` systems, writing each
/// job's outcome into `out` (left `None` for jobs not started when the cancel flag rose).
/// Inlined into the kernel of each instruction set of [`crate::dispatch`].
#[allow(clippy::too_many_arguments)] // the call's surroundings, jobs, method and work
#[inline(always)]
pub fn integrate_lanes_rk4<const N: usize, L: LaneVec<N>>(
    sh: &Shared,
    jobs: &mut [LaneJob],
    dt: f64,
    resolved_period: Option<f64>,
    work: &mut Rk4LaneWork<L>,
    cancel: &AtomicBool,
    out: &mut [Option<Outcome>],
) {
    let topo = sh.topo;
    let nw = topo.wires();
    let nc = topo.channels();
    let Rk4LaneWork {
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
        fbuf,
        saved,
    } = work;
    let breaks = sh.load.breakpoints();
    let cancel_every = (CANCEL_WORK / (y.len() as u64).max(1)).clamp(1, CANCEL_EVERY);
    let mut slots: [Slot; N] = std::array::from_fn(|_| Slot {
        job: None,
        t: 0.0,
        tb: None,
        splits: 0,
        steps: 0,
        h: 0.0,
        t_new: 0.0,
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
                    let job = &jobs[next];
                    slot.job = Some(next);
                    slot.t = job.from;
                    slot.tb = None;
                    slot.steps = 0;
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
                            finish::<N, L>(l, slot, jobs, y, disc, Status::Ok, t_end, out);
                            continue;
                        }
                        // A segment: up to the next breakpoint, at its power factors.
                        let tb = next_break(slot.t, t_end, &slot.drive, breaks);
                        let mid = 0.5 * (slot.t + tb);
                        factors(mid, &slot.drive, fbuf);
                        load_lane(l, fbuf, factor);
                        load_rate.set(l, segment_load_rate(sh.load, mid));
                        slot.tb = Some(tb);
                        slot.splits = 0;
                        tb
                    }
                };
                if tb - slot.t <= tiny(tb) {
                    // The segment ran to its end.
                    slot.t = tb;
                    slot.tb = None;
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
            front_tolerance: 0.0,
        };
        // The branches at the step's start, the first stage and the stability limit.
        thermal(&ctx, y, &sd, sc);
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
            for l in (0..N).filter(|&l| active[l]) {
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
                    load_lane(l, &dw, &mut disc[w * wd::N..(w + 1) * wd::N]);
                }
            }
        }
        let [k1, k2, k3, k4] = k;
        let t_any = slots.iter().find(|s| s.job.is_some()).map_or(0.0, |s| s.t);
        rhs_core(&ctx, t_any, y, disc, &sd, k1, sc);
        let stable = stable_step(&ctx, y, sc);
        let to_band = time_to_band_entry(&ctx, y, disc, k1, false, FRONT_GAP);
        for l in (0..N).filter(|&l| active[l]) {
            let slot = &mut slots[l];
            let (t, tb) = (slot.t, slot.tb.unwrap_or(slot.t));
            // Never beyond the stability limit (sub-stepped evenly), unless that takes more than
            // MAX_SUBSTEPS sub-steps; an even partition of the segment, unless the step ends
            // just past a frontier (at most MAX_SPLITS in a row): as `rk4::segment`.
            let stable = stable.lane(l);
            if dt > MAX_SUBSTEPS * stable {
                finish::<N, L>(l, slot, jobs, y, disc, Status::StepTooSmall, t, out);
                continue;
            }
            let h_max = dt.min(stable);
            let n = (((tb - t) / h_max) * (1.0 - 1e-12)).ceil().max(1.0);
            let h_even = (tb - t) / n;
            let to_band = past_front(to_band.lane(l), t);
            let split = to_band < h_even && slot.splits < MAX_SPLITS;
            slot.splits = if split { slot.splits + 1 } else { 0 };
            (slot.h, slot.t_new) = if split {
                (to_band, t + to_band)
            } else if n == 1.0 {
                (h_even, tb)
            } else {
                (h_even, t + h_even)
            };
            slot.held.clear();
            if split {
                store_lane(l, y, ybuf);
                store_lane(l, disc, dbuf);
                let one = ctx_of(sh, &jobs[lane_job[l]]);
                hold_behind_frontier(&one, ybuf, dbuf, sd.front_tolerance, &mut slot.held);
                for &(w, _) in &slot.held {
                    disc[w * wd::N + wd::FRONT].set(l, dbuf[w * wd::N + wd::FRONT]);
                }
            }
        }
        let live: [bool; N] = std::array::from_fn(|l| slots[l].job.is_some());
        let h = L::from_fn(|l| if live[l] { slots[l].h } else { 0.0 });
        let stages = (&k1[..], &mut k2[..], &mut k3[..], &mut k4[..]);
        rk4_stages_each(&ctx, t_any, h, y, disc, &sd, stages, ytmp, ynew, sc);
        for l in (0..N).filter(|&l| live[l]) {
            for &(w, front) in &slots[l].held {
                disc[w * wd::N + wd::FRONT].set(l, front);
            }
        }
        // Loops, not iterator adapters: these run inside the dispatched kernel only if inlined.
        let mut finite = L::mask(true);
        for v in ynew.iter() {
            finite = L::and(finite, v.finite());
        }
        let mut ok = [false; N];
        for l in 0..N {
            ok[l] = live[l] && L::mask_lane(finite, l);
        }
        let take = mask_of::<N, L>(ok);
        for (yi, &yn) in y.iter_mut().zip(ynew.iter()) {
            *yi = L::select(take, yn, *yi);
        }
        let t_new = std::array::from_fn(|l| slots[l].t_new);
        let bufs = (&mut ybuf[..], &mut dbuf[..], &mut *saved);
        project_lanes(sh, jobs, &lane_job, &ctx, y, disc, ok, t_new, bufs);
        for l in (0..N).filter(|&l| live[l]) {
            let slot = &mut slots[l];
            if !ok[l] {
                // The last finite state stays, from this step's start.
                let t = slot.t;
                finish::<N, L>(l, slot, jobs, y, disc, Status::NonFinite, t, out);
                continue;
            }
            if !slot.held.is_empty() {
                // A held wire that landed within the gap that counts as reached is on its
                // frontier.
                store_lane(l, y, ybuf);
                store_lane(l, disc, dbuf);
                let one = ctx_of(sh, &jobs[lane_job[l]]);
                for &(w, _) in &slot.held {
                    meet_frontier(&one, w, ybuf, dbuf, FRONT_GAP);
                    let f = w * wd::N + wd::FRONT;
                    disc[f].set(l, dbuf[f]);
                }
            }
            slot.t = slot.t_new;
            slot.steps += 1;
            if slot.steps.is_multiple_of(cancel_every) && cancel.load(Ordering::Relaxed) {
                stopping = true;
            }
        }
        if stopping {
            // Ctrl-C: every lane stops where it is, and no system starts.
            for l in 0..N {
                let t = slots[l].t;
                finish::<N, L>(l, &mut slots[l], jobs, y, disc, Status::Ok, t, out);
            }
            return;
        }
    }
}

/// Store lane `l`'s system back into its job with its outcome; the lane is free.
#[allow(clippy::too_many_arguments)] // the lane, its system and where the outcome goes
#[inline(always)]
fn finish<const N: usize, L: LaneVec<N>>(
    l: usize,
    slot: &mut Slot,
    jobs: &mut [LaneJob],
    y: &[L],
    disc: &[L],
    status: Status,
    time: f64,
    out: &mut [Option<Outcome>],
) {
    if let Some(j) = slot.job.take() {
        let outcome = Outcome {
            status,
            steps: slot.steps,
            rejected: 0,
            time,
        };
        hand_back(l, &mut jobs[j], y, disc, outcome, &mut out[j]);
        slot.tb = None;
    }
}
