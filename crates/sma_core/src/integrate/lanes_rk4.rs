//! Fixed-step RK4 over lanes of systems that each keep their own time and step: for the calls
//! whose systems cannot share one partition of the call (resolved PWM, whose switch edges follow
//! each system's duties; a prescribed load's breakpoints; a joint), where the lock-step kernel
//! ([`super::lanes`]) does not apply. Every lane takes the step the scalar integrator
//! ([`super::rk4`]) takes for its system (an even partition of its segment, at most its stability
//! limit, shortened to land past a frontier with the wires behind it held), and the stages run
//! over the lane type with a step per lane ([`rk4_stages_each`]); the lanes' systems, their
//! segments and their retiring and refilling are the lane-slot driver's
//! ([`super::lane_slots`]). A system ends with the bits it gets alone.

#![allow(clippy::needless_range_loop)] // lane loops index several per-lane arrays at once

use super::lane_slots::{
    ctx_of, drive_slots, finite_lanes, store_lane, LaneJob, LaneMethod, Pass, Slot, SlotLanes,
};
use super::lanes::Shared;
use super::rk4::{rk4_stages_each, MAX_SPLITS, MAX_SUBSTEPS};
use super::{meet_frontier, past_front, stable_step, Outcome, Status, FRONT_GAP};
use crate::num::{LaneVec, Real};
use crate::system::{rhs_core, thermal, time_to_band_entry};
use crate::topology::{wd, Topology};
use std::sync::atomic::AtomicBool;

/// Work arrays of the RK4 lanes, reused across blocks.
pub struct Rk4LaneWork<L> {
    lanes: SlotLanes<L>,
    k: [Vec<L>; 4],
    ytmp: Vec<L>,
    ynew: Vec<L>,
}

impl<L: Real> Rk4LaneWork<L> {
    /// Sized for a topology (inlined into each dispatched kernel, as its lane type needs).
    #[inline(always)]
    pub fn new(topo: &Topology) -> Self {
        let n = topo.n_state();
        let z = L::default();
        Rk4LaneWork {
            lanes: SlotLanes::new(topo),
            k: std::array::from_fn(|_| vec![z; n]),
            ytmp: vec![z; n],
            ynew: vec![z; n],
        }
    }
}

/// Where one lane's system stands in its segment's partition.
struct Rk4Lane {
    /// Steps in a row shortened to land past a frontier.
    splits: u32,
    /// This pass's step: its length and where it ends.
    h: f64,
    t_new: f64,
}

/// The RK4 method of the lanes: its largest step and stage arrays.
struct Rk4Lanes<'w, L> {
    dt: f64,
    k: &'w mut [Vec<L>; 4],
    ytmp: &'w mut [L],
    ynew: &'w mut [L],
}

impl<const N: usize, L: LaneVec<N>> LaneMethod<N, L> for Rk4Lanes<'_, L> {
    type Own = Rk4Lane;
    const FRONT_TOLERANCE: f64 = 0.0;

    #[inline(always)]
    fn idle(&self) -> Rk4Lane {
        Rk4Lane {
            splits: 0,
            h: 0.0,
            t_new: 0.0,
        }
    }

    #[inline(always)]
    fn start(&self, _own: &mut Rk4Lane, _job: &LaneJob) {}

    #[inline(always)]
    fn open_segment(own: &mut Rk4Lane) {
        own.splits = 0;
    }

    #[inline(always)]
    fn close_segment(slot: &mut Slot<Rk4Lane>, _job: &mut LaneJob, tb: f64) {
        slot.t = tb;
    }

    #[inline(always)]
    fn ready(_slot: &mut Slot<Rk4Lane>, _tb: f64) -> Option<Status> {
        None
    }

    #[inline(always)]
    fn pass(&mut self, p: &mut Pass<'_, '_, N, L, Rk4Lane>) {
        let (active, dt) = (p.active, self.dt);
        // The branches at the step's start, the first stage and the stability limit.
        thermal(p.ctx, p.y, p.sd, p.sc);
        p.update_branches(active);
        let [k1, k2, k3, k4] = &mut *self.k;
        let t_any = p.t_any();
        rhs_core(p.ctx, t_any, p.y, p.disc, p.sd, k1, p.sc);
        let stable = stable_step(p.ctx, p.y, p.sc);
        let to_band = time_to_band_entry(p.ctx, p.y, p.disc, k1, false, FRONT_GAP);
        for l in (0..N).filter(|&l| active[l]) {
            let slot = &mut p.slots[l];
            let (t, tb) = (slot.t, slot.tb.unwrap_or(slot.t));
            // Never beyond the stability limit (sub-stepped evenly), unless that takes more than
            // MAX_SUBSTEPS sub-steps; an even partition of the segment, unless the step ends
            // just past a frontier (at most MAX_SPLITS in a row): as `rk4::segment`.
            let stable = stable.lane(l);
            if dt > MAX_SUBSTEPS * stable {
                p.retire(l, Status::StepTooSmall, t);
                continue;
            }
            let h_max = dt.min(stable);
            let n = (((tb - t) / h_max) * (1.0 - 1e-12)).ceil().max(1.0);
            let h_even = (tb - t) / n;
            let to_band = past_front(to_band.lane(l), t);
            let own = &mut slot.own;
            let split = to_band < h_even && own.splits < MAX_SPLITS;
            own.splits = if split { own.splits + 1 } else { 0 };
            (own.h, own.t_new) = if split {
                (to_band, t + to_band)
            } else if n == 1.0 {
                (h_even, tb)
            } else {
                (h_even, t + h_even)
            };
            slot.held.clear();
            if split {
                p.hold(l);
            }
        }
        let live: [bool; N] = std::array::from_fn(|l| p.slots[l].job.is_some());
        let h = L::from_fn(|l| if live[l] { p.slots[l].own.h } else { 0.0 });
        let (ytmp, ynew) = (&mut *self.ytmp, &mut *self.ynew);
        let stages = (&k1[..], &mut k2[..], &mut k3[..], &mut k4[..]);
        rk4_stages_each(p.ctx, t_any, h, p.y, p.disc, p.sd, stages, ytmp, ynew, p.sc);
        p.release(live);
        let finite = finite_lanes(ynew);
        let mut ok = [false; N];
        for l in 0..N {
            ok[l] = live[l] && L::mask_lane(finite, l);
        }
        let t_new = std::array::from_fn(|l| p.slots[l].own.t_new);
        p.take(ynew, ok, t_new);
        for l in (0..N).filter(|&l| live[l]) {
            if !ok[l] {
                // The last finite state stays, from this step's start.
                let t = p.slots[l].t;
                p.retire(l, Status::NonFinite, t);
                continue;
            }
            if !p.slots[l].held.is_empty() {
                // A held wire that landed within the gap that counts as reached is on its
                // frontier.
                store_lane(l, p.y, p.ybuf);
                store_lane(l, p.disc, p.dbuf);
                let one = ctx_of(p.sh, &p.jobs[p.lane_job[l]]);
                for &(w, _) in &p.slots[l].held {
                    meet_frontier(&one, w, p.ybuf, p.dbuf, FRONT_GAP);
                    let f = w * wd::N + wd::FRONT;
                    p.disc[f].set(l, p.dbuf[f]);
                }
            }
            let slot = &mut p.slots[l];
            slot.t = slot.own.t_new;
            slot.steps += 1;
        }
    }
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
    let Rk4LaneWork {
        lanes,
        k,
        ytmp,
        ynew,
    } = work;
    let mut rk4 = Rk4Lanes { dt, k, ytmp, ynew };
    drive_slots(sh, jobs, resolved_period, &mut rk4, lanes, cancel, out);
}
