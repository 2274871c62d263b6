//! Adaptive Dormand-Prince 5(4) over lanes of systems, each lane at its own time with its own
//! step size and error control: one attempt of every lane per pass, the stages
//! ([`dp5::dp5_stages`]) and the right-hand side over the lane type `L` ([`LaneVec`]) with a step
//! per lane. The lanes' systems, their segments and their retiring and refilling are the
//! lane-slot driver's ([`super::lane_slots`]). Every decision of the scalar solver (segments
//! between breakpoints, the controller's proposals, landing at frontiers and band entries with
//! the wires behind held, redoing a step that passed one ([`super::events`]), first-same-as-last
//! reuse, projections after a step) is taken per lane
//! with the scalar solver's own code, so a system follows the step sequence of
//! [`super::integrate_system`] and ends with its bits.
//!
//! Used for adaptive calls without a prescribed temperature, sheath or total-form law.

#![allow(clippy::needless_range_loop)] // lane loops index several per-lane arrays at once

use super::dp5::{dp5_stages, StepController, K0};
use super::events::{band_entry_in_step, missed_entry};
use super::lane_slots::{
    drive_slots, finite_lanes, mask_of, LaneJob, LaneMethod, Pass, Slot, SlotLanes,
};
use super::{error_scale, past_front, Method, Outcome, Status};
use crate::integrate::lanes::Shared;
use crate::num::{LaneVec, Real};
use crate::system::{rhs_core, thermal, time_to_band_entry, FRONT_TOLERANCE};
use crate::topology::Topology;
use std::sync::atomic::AtomicBool;

/// Work arrays of the adaptive lanes, reused across blocks.
pub struct DpLaneWork<L> {
    lanes: SlotLanes<L>,
    k: Vec<Vec<L>>,
    first: Vec<L>,
    ytmp: Vec<L>,
    ynew: Vec<L>,
    scale: Vec<f64>,
}

impl<L: Real> DpLaneWork<L> {
    /// Sized for a topology (inlined into each dispatched kernel, as its lane type needs).
    #[inline(always)]
    pub fn new(topo: &Topology) -> Self {
        let n = topo.n_state();
        let z = L::default();
        DpLaneWork {
            lanes: SlotLanes::new(topo),
            k: (0..7).map(|_| vec![z; n]).collect(),
            first: vec![z; n],
            ytmp: vec![z; n],
            ynew: vec![z; n],
            scale: error_scale(topo.wires(), n),
        }
    }
}

/// Where one lane's system stands in its step control.
struct DpLane {
    ctl: StepController,
    k0: K0,
    /// This pass's attempt: its step and whether it was cut to land on the segment's end.
    h: f64,
    clipped: bool,
    /// The landing step of an attempt that passed a band entry, for the next attempt.
    entry: f64,
}

/// The adaptive method of the lanes: its settings and stage arrays.
struct DpLanes<'w, L> {
    rtol: f64,
    atol: f64,
    max_steps: u64,
    h_min: f64,
    h_max: f64,
    k: &'w mut [Vec<L>],
    first: &'w mut [L],
    ytmp: &'w mut [L],
    ynew: &'w mut [L],
    scale: &'w [f64],
}

impl<L> DpLanes<'_, L> {
    #[inline(always)]
    fn controller(&self, h_prop: f64) -> StepController {
        StepController {
            h_prop,
            rtol: self.rtol,
            atol: self.atol,
            max_steps: self.max_steps,
            h_min: self.h_min,
            h_max: self.h_max,
        }
    }
}

impl<const N: usize, L: LaneVec<N>> LaneMethod<N, L> for DpLanes<'_, L> {
    type Own = DpLane;
    const FRONT_TOLERANCE: f64 = FRONT_TOLERANCE;

    #[inline(always)]
    fn idle(&self) -> DpLane {
        DpLane {
            ctl: self.controller(0.0),
            k0: K0::Stale,
            h: 0.0,
            clipped: false,
            entry: f64::INFINITY,
        }
    }

    #[inline(always)]
    fn start(&self, own: &mut DpLane, job: &LaneJob) {
        let h_start = if *job.last_h > 0.0 {
            *job.last_h
        } else {
            1e-4_f64.min(job.to - job.from)
        };
        *own = DpLane {
            ctl: self.controller(h_start),
            k0: K0::Stale,
            h: 0.0,
            clipped: false,
            entry: f64::INFINITY,
        };
    }

    #[inline(always)]
    fn open_segment(own: &mut DpLane) {
        own.k0 = K0::Stale;
        own.entry = f64::INFINITY;
    }

    #[inline(always)]
    fn close_segment(slot: &mut Slot<DpLane>, job: &mut LaneJob, _tb: f64) {
        *job.last_h = slot.own.ctl.h_prop;
    }

    #[inline(always)]
    fn ready(slot: &mut Slot<DpLane>, tb: f64) -> Option<Status> {
        if slot.steps + slot.rejected >= slot.own.ctl.max_steps {
            return Some(Status::StepBudget);
        }
        (slot.own.h, slot.own.clipped) = slot.own.ctl.propose(slot.t, tb);
        None
    }

    #[inline(always)]
    fn pass(&mut self, p: &mut Pass<'_, '_, N, L, DpLane>) {
        let active = p.active;
        let k = &mut *self.k;
        // The first stage: reused from the last attempt (rejected), from the last stage
        // (first same as last, unless a wire changes branch), or evaluated.
        let fsal: [bool; N] = std::array::from_fn(|l| active[l] && p.slots[l].own.k0 == K0::Fsal);
        let stale: [bool; N] = std::array::from_fn(|l| active[l] && p.slots[l].own.k0 == K0::Stale);
        if (0..N).any(|l| fsal[l] || stale[l]) {
            thermal(p.ctx, p.y, p.sd, p.sc);
            let flipped = p.update_branches(std::array::from_fn(|l| fsal[l] || stale[l]));
            let eval: [bool; N] = std::array::from_fn(|l| stale[l] || (fsal[l] && flipped[l]));
            let reuse = mask_of::<N, L>(std::array::from_fn(|l| fsal[l] && !flipped[l]));
            let t0 = p.t_any();
            if eval.iter().any(|&e| e) {
                rhs_core(p.ctx, t0, p.y, p.disc, p.sd, self.first, p.sc);
                let eval = mask_of::<N, L>(eval);
                let (k_first, rest) = k.split_at_mut(1);
                for ((k0, &f), &k6) in k_first[0].iter_mut().zip(self.first.iter()).zip(&rest[5]) {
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
        let to_band = time_to_band_entry(p.ctx, p.y, p.disc, &k[0], true, FRONT_TOLERANCE);
        for l in (0..N).filter(|&l| active[l]) {
            let slot = &mut p.slots[l];
            let to_band = past_front(to_band.lane(l), slot.t).min(slot.own.entry);
            slot.own.entry = f64::INFINITY;
            slot.held.clear();
            if to_band < slot.own.h {
                (slot.own.h, slot.own.clipped) = (to_band, false);
                p.hold(l);
            }
        }
        let h = L::from_fn(|l| if active[l] { p.slots[l].own.h } else { 0.0 });
        let t0 = p.t_any();
        let (rtol, atol) = (self.rtol, self.atol);
        let (ytmp, ynew) = (&mut *self.ytmp, &mut *self.ynew);
        let err = dp5_stages(
            p.ctx,
            t0,
            h,
            p.y,
            p.disc,
            p.sd,
            k,
            ytmp,
            ynew,
            p.sc,
            self.scale,
            (rtol, atol),
        );
        p.release(active);
        let finite = finite_lanes(ynew);
        let entry = band_entry_in_step(p.ctx, p.y, ynew, p.disc, FRONT_TOLERANCE);
        let mut accepted = [false; N];
        let mut missed = [false; N];
        for l in 0..N {
            let e = err.lane(l);
            accepted[l] = active[l] && e.is_finite() && L::mask_lane(finite, l) && e <= 1.0;
            if accepted[l] {
                let slot = &mut p.slots[l];
                if let Some(land) = missed_entry(entry.lane(l), slot.t, slot.own.h) {
                    // Passed a band entry it did not land on: redone landing there.
                    (accepted[l], missed[l], slot.own.entry) = (false, true, land);
                }
            }
        }
        for l in (0..N).filter(|&l| accepted[l]) {
            let slot = &mut p.slots[l];
            let tb = slot.tb.unwrap_or(slot.t);
            slot.t = if slot.own.clipped {
                tb
            } else {
                slot.t + slot.own.h
            };
        }
        let t_new = std::array::from_fn(|l| p.slots[l].t);
        let projected = p.take(ynew, accepted, t_new);
        for l in (0..N).filter(|&l| active[l]) {
            let slot = &mut p.slots[l];
            let e = err.lane(l);
            if accepted[l] {
                // The last stage saw the held frontiers: it is no first stage for the next step.
                slot.own.k0 = if projected[l] || !slot.held.is_empty() {
                    K0::Stale
                } else {
                    K0::Fsal
                };
                slot.steps += 1;
                slot.own.ctl.accept(e, slot.own.h, slot.own.clipped);
            } else if missed[l] {
                slot.own.k0 = K0::Fresh;
                slot.rejected += 1;
            } else {
                // y and the branch memory are unchanged: so is the first stage.
                slot.own.k0 = K0::Fresh;
                slot.rejected += 1;
                let finite = e.is_finite() && L::mask_lane(finite, l);
                if let Some(status) = slot.own.ctl.reject(e, slot.own.h, finite) {
                    let t = slot.t;
                    p.retire(l, status, t);
                }
            }
        }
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
    let DpLaneWork {
        lanes,
        k,
        first,
        ytmp,
        ynew,
        scale,
    } = work;
    let mut dp = DpLanes {
        rtol,
        atol,
        max_steps,
        h_min,
        h_max,
        k,
        first,
        ytmp,
        ynew,
        scale,
    };
    drive_slots(sh, jobs, resolved_period, &mut dp, lanes, cancel, out);
}
