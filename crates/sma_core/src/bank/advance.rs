//! One call on one block: systems go through the lane kernel a lane group at a time in
//! lock-step when they can (fixed-step RK4, averaged PWM, no joint or prescribed load or
//! temperature, same time), through lanes on each system's own time when they cannot (the
//! adaptive solver, resolved PWM, a joint or prescribed load, a prescribed temperature: each
//! system on its held constants); sheathed ones through `sheathed`'s coupling around the lane
//! kernel; `brinson` ones through `brinson::lanes`, on each lane's own time where the systems
//! cannot share a partition; alone otherwise. The group size and instruction set are
//! [`crate::dispatch`]'s choice.

use super::brinson::lanes::BrinsonLaneWork;
use super::sheathed::SheathLaneWork;
use super::Block;
use crate::bank::Broadcast;
use crate::bank::Drive;
use crate::dispatch::{self, LaneTask};
use crate::integrate::lane_slots::LaneJob;
use crate::integrate::lanes::{self, Lane, LaneSys, LaneWork};
use crate::integrate::lanes_dp5::{self, DpLaneWork};
use crate::integrate::lanes_rk4::{self, Rk4LaneWork};
use crate::integrate::{
    integrate_system, Job, Method, Outcome, Run, Status, SysDrive, Work, BREAKING_STRESS,
    MELTING_POINT,
};
use crate::num::LaneVec;
use crate::params::WireConsts;
use crate::system::SystemCtx;
use crate::topology::wv;
use crate::topology::Topology;
use std::marker::PhantomData;
use std::sync::atomic::Ordering;

/// What one call asks of every block.
pub(super) struct Call<'a> {
    /// The systems' surroundings.
    pub shared: lanes::Shared<'a>,
    /// Seconds to advance.
    pub duration: f64,
    /// The drive of the whole bank.
    pub drive: &'a Drive<'a>,
    /// Integration method and cancel flag.
    pub run: Run<'a>,
    /// The wires' temperature at the end of the call when it is prescribed, (n_systems, wires).
    pub temperature: Option<Broadcast<'a>>,
    /// The sheath's free surface (unused without a sheath).
    pub outer: OuterSurface,
}

/// How a sheath's free surface loses heat: its `outer_h`, or the bank's cooling law.
#[derive(Debug, Clone, Copy)]
pub(super) struct OuterSurface {
    /// The sheath's own coefficient, W/(m^2 K).
    pub outer_h: f64,
    /// The bank's cooling (its convection replaces `outer_h`).
    pub cooling: crate::physics::convection::AirCooling,
}

/// Work of a call with a prescribed temperature, per wire of each system it holds (in the
/// order they were added): the ramp's rate, the held constants (the rate form's,
/// `WireConsts::held`) and the values at the start that the chamber's heat is booked against
/// ([`book_chamber_heat`]).
#[derive(Default)]
pub(super) struct Held {
    pub rate: Vec<f64>,
    pub consts: Vec<WireConsts>,
    pub start: Vec<[f64; 4]>,
}

impl Held {
    /// Add system `i` of `block` (bank index `first + i`), on a ramp from each wire's
    /// temperature now to its target at the end of `span`.
    pub(super) fn add(
        &mut self,
        block: &Block,
        i: usize,
        first: usize,
        target: Broadcast,
        span: (f64, f64),
    ) {
        let w = block.consts.len() / block.n;
        let y = block.state.y.column(i);
        for (k, c) in block.consts[i * w..(i + 1) * w].iter().enumerate() {
            let b = k * wv::N;
            let t = y[b + wv::T];
            let rate = (target.get(first + i, k) - t) / (span.1 - span.0);
            self.rate.push(rate);
            self.consts.push(c.held(rate));
            self.start
                .push([t, y[b + wv::E_EL], y[b + wv::E_LOSS], y[b + wv::E_LAT]]);
        }
    }

    pub(super) fn clear(&mut self) {
        self.rate.clear();
        self.consts.clear();
        self.start.clear();
    }
}

/// Advance every system of `block` (whose first system is system `first` of the bank).
///
/// Each lane kernel goes through [`dispatch::run`] on its own, so that each becomes its own
/// function per instruction set. Held in one function, the kernels made one function per
/// instruction set that LLVM's loop passes (whose cost grows faster than the function's size)
/// took 34 CPU-minutes to optimise.
pub(super) fn advance_block(call: &Call, first: usize, block: &mut Block) {
    let method = call.run.method;
    let bare = block.cells.is_empty() && block.brinson.is_empty();
    let plain = call.temperature.is_none() && bare;
    let lanes_on = dispatch::lanes_enabled();
    // Systems that keep their own time in the lanes: every adaptive call, the RK4 calls that
    // cannot share one partition of the call (resolved PWM, breakpoints, a joint), and the
    // calls with a prescribed temperature (each system on its own held constants).
    let lock_step = lanes::eligible(call.shared.load, call.drive.resolved_period.is_some());
    let own_time = matches!(method, Method::Adaptive { .. }) || !lock_step;
    if bare && lanes_on && (own_time || call.temperature.is_some()) {
        advance_block_each(call, first, block);
        flag_out_of_range(block, call.shared.topo.wires());
        return;
    }
    if lanes_on && super::brinson::lanes::eligible(call, block) {
        match method {
            Method::Rk4 { dt } if super::brinson::lanes::lock_step(call) => {
                dispatch::run(GroupsTask::<BrinsonKernel>::new(call, first, block, dt));
            }
            _ => {
                if dispatch::run(BrinsonOwnTime { call, first, block }) {
                    flag_out_of_range(block, call.shared.topo.wires());
                } else {
                    advance_groups(call, first, block, &mut NoLanes);
                }
            }
        }
        return;
    }
    match method {
        // Here the call shares one partition: lane groups in lock-step.
        Method::Rk4 { dt } if plain && lanes_on => {
            dispatch::run(GroupsTask::<LockStepKernel>::new(call, first, block, dt));
        }
        // A sheathed block's lane groups run the coupling in `sheathed` around the lane kernel.
        _ => match super::sheathed::lane_step(call, block) {
            Some(dt) => dispatch::run(GroupsTask::<SheathKernel>::new(call, first, block, dt)),
            None => advance_groups(call, first, block, &mut NoLanes),
        },
    }
}

/// The lane kernel a block's lane groups run ([`LockStep`], [`Sheathed`] or [`BrinsonGroups`]),
/// with its work for `N` lanes of type `L`.
trait GroupKernel {
    fn groups<const N: usize, L: LaneVec<N>>(topo: &Topology, dt: f64) -> impl LaneGroups<N>;
}

/// A block's lane groups through kernel `K` at the chosen instruction set: one task type per
/// kernel, so that each kernel becomes its own function per instruction set.
struct GroupsTask<'a, 'b, K> {
    call: &'a Call<'b>,
    first: usize,
    block: &'a mut Block,
    dt: f64,
    kernel: PhantomData<K>,
}

impl<'a, 'b, K: GroupKernel> GroupsTask<'a, 'b, K> {
    fn new(call: &'a Call<'b>, first: usize, block: &'a mut Block, dt: f64) -> Self {
        GroupsTask {
            call,
            first,
            block,
            dt,
            kernel: PhantomData,
        }
    }
}

impl<K: GroupKernel> LaneTask for GroupsTask<'_, '_, K> {
    type Output = ();
    #[inline(always)]
    fn run_lanes<const N: usize, L: LaneVec<N>>(self) {
        let mut groups = K::groups::<N, L>(&self.call.shared.topo, self.dt);
        advance_groups::<N, _>(self.call, self.first, self.block, &mut groups);
    }
}

/// Lane groups in lock-step through `integrate::lanes`.
struct LockStepKernel;

impl GroupKernel for LockStepKernel {
    #[inline(always)]
    fn groups<const N: usize, L: LaneVec<N>>(topo: &Topology, dt: f64) -> impl LaneGroups<N> {
        let nc = topo.channels();
        LockStep::<N, L> {
            dt,
            work: LaneWork::new(topo),
            level: vec![0.0; N * nc],
            duty: vec![0.0; N * nc],
        }
    }
}

/// Sheathed lane groups through `sheathed`.
struct SheathKernel;

impl GroupKernel for SheathKernel {
    #[inline(always)]
    fn groups<const N: usize, L: LaneVec<N>>(topo: &Topology, dt: f64) -> impl LaneGroups<N> {
        Sheathed::<L> {
            dt,
            work: SheathLaneWork::new(topo),
        }
    }
}

/// Brinson lane groups through `brinson::lanes`.
struct BrinsonKernel;

impl GroupKernel for BrinsonKernel {
    #[inline(always)]
    fn groups<const N: usize, L: LaneVec<N>>(topo: &Topology, dt: f64) -> impl LaneGroups<N> {
        BrinsonGroups::<L> {
            dt,
            work: BrinsonLaneWork::<L>::new(topo),
        }
    }
}

/// Work of the systems that go alone, reused across them.
struct AloneWork {
    work: Work,
    held: Held,
    drive: SysDrive,
}

/// A lane kernel that advances the `N` systems of a lane group together.
trait LaneGroups<const N: usize> {
    /// Whether there is one (without, every system goes alone).
    const LANES: bool = true;
    /// The fewest systems at a block's end that one lane group takes, padded with copies of
    /// the last (`Block::padded`; at `N` or more: none, they go alone).
    const TAIL_FROM: usize = usize::MAX;
    /// Advance the lane group at systems `s..s + N` of `block` (running, at the same time);
    /// false when the call was cancelled before it.
    fn run_group(
        &mut self,
        call: &Call,
        first: usize,
        block: &mut Block,
        s: usize,
        alone: &mut AloneWork,
    ) -> bool;
}

/// No lane kernel: every system alone.
struct NoLanes;

impl LaneGroups<1> for NoLanes {
    const LANES: bool = false;
    fn run_group(
        &mut self,
        _: &Call,
        _: usize,
        _: &mut Block,
        _: usize,
        _: &mut AloneWork,
    ) -> bool {
        true // never called: `LANES` is false
    }
}

/// Lane groups in lock-step through `integrate::lanes`.
struct LockStep<const N: usize, L> {
    dt: f64,
    work: LaneWork<L>,
    /// Levels and duties of the group's systems, (N, channels).
    level: Vec<f64>,
    duty: Vec<f64>,
}

impl<const N: usize, L: LaneVec<N>> LaneGroups<N> for LockStep<N, L> {
    /// A lane group costs about the same whatever it holds, and two systems in one already
    /// cost less than the two alone, at every level (one does not): benches/RESULTS.md,
    /// "whole lane groups per block".
    const TAIL_FROM: usize = 2;

    #[inline(always)]
    fn run_group(
        &mut self,
        call: &Call,
        first: usize,
        block: &mut Block,
        s: usize,
        alone: &mut AloneWork,
    ) -> bool {
        if call.run.cancel.load(Ordering::Relaxed) {
            return false;
        }
        let (drive, duration) = (call.drive, call.duration);
        let topo = call.shared.topo;
        let (w, nc, ns, nd) = (topo.wires(), topo.channels(), topo.n_state(), topo.n_disc());
        let (lv, du) = (&mut self.level, &mut self.duty);
        let t0 = block.state.time[s];
        for l in 0..N {
            for c in 0..nc {
                lv[l * nc + c] = drive.level.get(first + s + l, c);
                du[l * nc + c] = drive.duty.get(first + s + l, c);
            }
        }
        let ys = &mut block.state.y.as_mut_slice()[s * ns..(s + N) * ns];
        let ds = &mut block.state.disc.as_mut_slice()[s * nd..(s + N) * nd];
        let mut ys = ys.chunks_exact_mut(ns);
        let mut ds = ds.chunks_exact_mut(nd);
        let mut sys: [LaneSys; N] = std::array::from_fn(|l| LaneSys {
            consts: &block.consts[(s + l) * w..(s + l + 1) * w],
            load_scale: block.load_scale[s + l],
            y: ys.next().unwrap(),
            disc: ds.next().unwrap(),
            level: &lv[l * nc..(l + 1) * nc],
            duty: &du[l * nc..(l + 1) * nc],
        });
        let res = lanes::integrate_lanes(
            &call.shared,
            &mut sys,
            t0,
            t0 + duration,
            self.dt,
            &mut self.work,
            call.run.cancel,
        );
        for (l, r) in res.into_iter().enumerate() {
            let i = s + l;
            match r {
                Lane::Done(out) => record(block, i, out),
                Lane::Left { time, steps } => {
                    // Alone from where it left the lock-step.
                    let sd = &mut alone.drive;
                    sd.level.copy_from_slice(&lv[l * nc..(l + 1) * nc]);
                    sd.duty.copy_from_slice(&du[l * nc..(l + 1) * nc]);
                    sd.t0 = t0;
                    let span = (time, t0 + duration);
                    let at = Alone {
                        first,
                        steps_before: steps,
                    };
                    let AloneWork { work, held, drive } = alone;
                    integrate_alone(call, block, i, span, drive, at, work, held);
                }
            }
        }
        true
    }
}

/// Sheathed lane groups through `sheathed`.
struct Sheathed<L> {
    dt: f64,
    work: SheathLaneWork<L>,
}

impl<const N: usize, L: LaneVec<N>> LaneGroups<N> for Sheathed<L> {
    /// Its lanes run 2.4-3.9x the scalar path per system (2 to 16 shells, AVX-512:
    /// benches/RESULTS_modes.md): at 8 shells a group costs what 2.2 systems alone cost
    /// (benches/RESULTS.md, "whole lane groups per block"), at 2 shells 3.4.
    const TAIL_FROM: usize = 3;

    #[inline(always)]
    fn run_group(
        &mut self,
        call: &Call,
        first: usize,
        block: &mut Block,
        s: usize,
        _: &mut AloneWork,
    ) -> bool {
        super::sheathed::integrate_lane_group::<N, L>(
            call,
            first,
            block,
            s,
            self.dt,
            &mut self.work,
        );
        true
    }
}

/// Brinson lane groups through `brinson::lanes` (no tails: their lanes run 1.2-1.4x the
/// scalar path per system, so a part-filled group costs more than its systems alone).
struct BrinsonGroups<L> {
    dt: f64,
    work: BrinsonLaneWork<L>,
}

impl<const N: usize, L: LaneVec<N>> LaneGroups<N> for BrinsonGroups<L> {
    #[inline(always)]
    fn run_group(
        &mut self,
        call: &Call,
        first: usize,
        block: &mut Block,
        s: usize,
        _: &mut AloneWork,
    ) -> bool {
        if call.run.cancel.load(Ordering::Relaxed) {
            return false;
        }
        super::brinson::lanes::integrate_lane_group::<N, L>(
            call,
            first,
            block,
            s,
            self.dt,
            &mut self.work,
        );
        true
    }
}

/// [`advance_block`] a lane group at a time where `groups` has a kernel and the systems form
/// one, every other system alone.
#[inline(always)]
fn advance_groups<const N: usize, G: LaneGroups<N>>(
    call: &Call,
    first: usize,
    block: &mut Block,
    groups: &mut G,
) {
    let topo = call.shared.topo;
    let (drive, duration, cancel) = (call.drive, call.duration, call.run.cancel);
    let nc = topo.channels();
    let mut alone = AloneWork {
        work: Work::new(&topo),
        held: Held::default(),
        drive: SysDrive {
            level: vec![0.0; nc],
            duty: vec![0.0; nc],
            resolved_period: drive.resolved_period,
            t0: 0.0,
        },
    };
    let mut s = 0;
    while s < block.n {
        // A whole lane group, or the block's last systems in one padded with copies.
        let count = (block.n - s).min(N);
        let grouped = count == N || (G::TAIL_FROM..N).contains(&count);
        if G::LANES && grouped && same_time_group(block, s, count) {
            // A tail runs as a whole group of its own (`Block::padded`): these systems and
            // copies of the last of them, with the drive's rows to match. One call of the
            // kernel for both, so that it is compiled once.
            let tail = count < N;
            let rows = |b: &Broadcast| {
                if tail {
                    tail_rows::<N>(b, first + s, count, nc)
                } else {
                    Vec::new()
                }
            };
            let (level, duty) = (rows(&call.drive.level), rows(&call.drive.duty));
            let drive = Drive {
                level: Broadcast {
                    data: &level,
                    rows: N,
                    cols: nc,
                },
                duty: Broadcast {
                    data: &duty,
                    rows: N,
                    cols: nc,
                },
                ..*call.drive
            };
            // The lock-step kernels never take a prescribed temperature (its ramps are per
            // system).
            debug_assert!(call.temperature.is_none());
            let tail_call = Call {
                drive: &drive,
                temperature: None,
                ..*call
            };
            let mut padded = tail.then(|| block.padded(s, count, N));
            let (c, f, b, at): (&Call, usize, &mut Block, usize) = match padded.as_mut() {
                Some(p) => (&tail_call, 0, p, 0),
                None => (call, first, &mut *block, s),
            };
            let done = groups.run_group(c, f, b, at, &mut alone);
            if let Some(p) = &padded {
                block.take_back(p, s, count);
            }
            if !done {
                return;
            }
            s += count;
            continue;
        }
        if block.state.status[s] != Status::Ok as u8 {
            block.state.steps[s] = 0;
            block.state.rejected[s] = 0;
            s += 1;
            continue;
        }
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        let g = first + s;
        let sd = &mut alone.drive;
        for c in 0..nc {
            sd.level[c] = drive.level.get(g, c);
            sd.duty[c] = drive.duty.get(g, c);
        }
        let t0 = block.state.time[s];
        sd.t0 = t0;
        let at = Alone {
            first,
            steps_before: 0,
        };
        let AloneWork { work, held, drive } = &mut alone;
        integrate_alone(call, block, s, (t0, t0 + duration), drive, at, work, held);
        s += 1;
    }
    flag_out_of_range(block, topo.wires());
}

/// [`advance_block`] through lanes whose systems each keep their own time and step
/// (`integrate::lanes_dp5` adaptive, `integrate::lanes_rk4` fixed-step); lanes whose systems
/// finish take the next of the block.
fn advance_block_each(call: &Call, first: usize, block: &mut Block) {
    let topo = call.shared.topo;
    let (w, nc, ns, nd) = (topo.wires(), topo.channels(), topo.n_state(), topo.n_disc());
    let drive = call.drive;
    let mut lv = vec![0.0; block.n * nc];
    let mut du = vec![0.0; block.n * nc];
    for s in 0..block.n {
        for c in 0..nc {
            lv[s * nc + c] = drive.level.get(first + s, c);
            du[s * nc + c] = drive.duty.get(first + s, c);
        }
    }
    // A prescribed temperature: every running system on its held constants.
    let mut held = Held::default();
    let running = |s: usize| block.state.status[s] == Status::Ok as u8;
    if let Some(target) = call.temperature {
        for s in (0..block.n).filter(|&s| running(s)) {
            let from = block.state.time[s];
            held.add(block, s, first, target, (from, from + call.duration));
        }
    }
    let st = &mut block.state;
    let mut index = Vec::with_capacity(block.n);
    let mut jobs = Vec::with_capacity(block.n);
    let ys = st.y.as_mut_slice().chunks_exact_mut(ns);
    let ds = st.disc.as_mut_slice().chunks_exact_mut(nd);
    let per_system = ys.zip(ds).zip(st.last_h.iter_mut()).enumerate();
    for (s, ((y, disc), last_h)) in per_system {
        if st.status[s] != Status::Ok as u8 {
            // A failed system stays where it failed.
            st.steps[s] = 0;
            st.rejected[s] = 0;
            continue;
        }
        let k = index.len();
        index.push(s);
        let consts = match call.temperature {
            Some(_) => &held.consts[k * w..(k + 1) * w],
            None => &block.consts[s * w..(s + 1) * w],
        };
        jobs.push(LaneJob {
            consts,
            load_scale: block.load_scale[s],
            y,
            disc,
            last_h,
            from: st.time[s],
            to: st.time[s] + call.duration,
            level: &lv[s * nc..(s + 1) * nc],
            duty: &du[s * nc..(s + 1) * nc],
        });
    }
    let mut out = vec![None; jobs.len()];
    let own = OwnTimeTask {
        call,
        jobs: &mut jobs,
        out: &mut out,
    };
    match call.run.method {
        Method::Rk4 { dt } => dispatch::run(Rk4OwnTime { own, dt }),
        Method::Adaptive { .. } => dispatch::run(Dp5OwnTime { own }),
    }
    drop(jobs);
    for (k, (&s, o)) in index.iter().zip(out).enumerate() {
        if let Some(o) = o {
            if let Some(target) = call.temperature {
                book_chamber_heat(
                    block,
                    s,
                    first,
                    target,
                    o.status,
                    &held.start[k * w..(k + 1) * w],
                );
            }
            record(block, s, o);
        }
    }
}

/// The systems of a block in lanes on their own time, and where their outcomes go.
struct OwnTimeTask<'a, 'b, 'j> {
    call: &'a Call<'b>,
    jobs: &'a mut [LaneJob<'j>],
    out: &'a mut [Option<Outcome>],
}

/// [`OwnTimeTask`] with fixed-step RK4 (`integrate::lanes_rk4`).
struct Rk4OwnTime<'a, 'b, 'j> {
    own: OwnTimeTask<'a, 'b, 'j>,
    dt: f64,
}

impl LaneTask for Rk4OwnTime<'_, '_, '_> {
    type Output = ();
    #[inline(always)]
    fn run_lanes<const N: usize, L: LaneVec<N>>(self) {
        let OwnTimeTask { call, jobs, out } = self.own;
        let mut work = Rk4LaneWork::<L>::new(&call.shared.topo);
        let (period, cancel) = (call.drive.resolved_period, call.run.cancel);
        lanes_rk4::integrate_lanes_rk4(&call.shared, jobs, self.dt, period, &mut work, cancel, out);
    }
}

/// [`OwnTimeTask`] with adaptive DP5 (`integrate::lanes_dp5`).
struct Dp5OwnTime<'a, 'b, 'j> {
    own: OwnTimeTask<'a, 'b, 'j>,
}

impl LaneTask for Dp5OwnTime<'_, '_, '_> {
    type Output = ();
    #[inline(always)]
    fn run_lanes<const N: usize, L: LaneVec<N>>(self) {
        let OwnTimeTask { call, jobs, out } = self.own;
        let mut work = DpLaneWork::<L>::new(&call.shared.topo);
        let (method, period, cancel) =
            (call.run.method, call.drive.resolved_period, call.run.cancel);
        lanes_dp5::integrate_lanes_dp5(&call.shared, jobs, method, period, &mut work, cancel, out);
    }
}

/// A block's brinson call through lanes on their own time (`brinson::lanes`).
struct BrinsonOwnTime<'a, 'b> {
    call: &'a Call<'b>,
    first: usize,
    block: &'a mut Block,
}

impl LaneTask for BrinsonOwnTime<'_, '_> {
    /// Whether the lanes took the block.
    type Output = bool;
    #[inline(always)]
    fn run_lanes<const N: usize, L: LaneVec<N>>(self) -> bool {
        let st = &self.block.state;
        if st.status.iter().filter(|&&s| s == Status::Ok as u8).count() < N {
            // Fewer systems than lanes: a lane group's step costs several systems' steps alone.
            return false;
        }
        let mut work = BrinsonLaneWork::<L>::new(&self.call.shared.topo);
        super::brinson::lanes::integrate_own_time::<N, L>(
            self.call, self.first, self.block, &mut work,
        );
        true
    }
}

/// A wire driven past its melting point has left the model: a status, not a number.
fn flag_out_of_range(block: &mut Block, w: usize) {
    let st = &mut block.state;
    for s in 0..block.n {
        if st.status[s] == Status::Ok as u8 {
            let y = st.y.column(s);
            if (0..w).any(|i| y[i * wv::N + wv::T] > MELTING_POINT) {
                st.status[s] = Status::OutOfRange as u8;
                st.fail_time[s] = st.time[s];
            } else if (0..w).any(|i| y[i * wv::N + wv::SIG].abs() > BREAKING_STRESS) {
                st.status[s] = Status::Overstressed as u8;
                st.fail_time[s] = st.time[s];
            }
        }
    }
}

/// A drive's rows for a lane group at a block's end: systems `g..g + count` (bank indices),
/// then the last of them again up to `N` rows, `nc` channels each.
fn tail_rows<const N: usize>(b: &Broadcast, g: usize, count: usize, nc: usize) -> Vec<f64> {
    (0..N)
        .flat_map(|l| (0..nc).map(move |c| b.get(g + l.min(count - 1), c)))
        .collect()
}

/// Whether systems `s..s + lanes` of `block` exist, are running and stand at the same time (a
/// lane group).
fn same_time_group(block: &Block, s: usize, lanes: usize) -> bool {
    let st = &block.state;
    s + lanes <= block.n
        && (s..s + lanes).all(|i| st.status[i] == Status::Ok as u8 && st.time[i] == st.time[s])
}

/// Where a system integrated alone stands in the call: the bank index of its block's first
/// system and the steps it already took this call (in the lane kernel).
struct Alone {
    first: usize,
    steps_before: u64,
}

/// Integrate system `i` of `block` alone over `span = (from, to)` and record the outcome.
#[allow(clippy::too_many_arguments)] // the system, its span and drive, and the reused work
fn integrate_alone(
    call: &Call,
    block: &mut Block,
    i: usize,
    span: (f64, f64),
    sd: &SysDrive,
    at: Alone,
    work: &mut Work,
    held: &mut Held,
) {
    let shared = &call.shared;
    let w = shared.topo.wires();
    if !block.cells.is_empty() {
        let consts = block.consts[i * w..(i + 1) * w].to_vec();
        let ctx = SystemCtx {
            topo: shared.topo,
            consts: &consts,
            load: shared.load,
            load_scale: block.load_scale[i],
            silicone_stiffness: shared.silicone_stiffness,
            circuit: shared.circuit,
            kind: shared.kind,
        };
        let (run, h) = (&call.run, &call.outer);
        super::sheathed::integrate_sheathed(
            &ctx,
            run,
            h,
            block,
            i,
            span,
            sd,
            at.steps_before,
            work,
        );
        return;
    }
    if !block.brinson.is_empty() {
        super::brinson::integrate_alone(call, block, i, span, sd, (at.first, at.steps_before));
        return;
    }
    let own = &block.consts[i * w..(i + 1) * w];
    let consts = match call.temperature {
        Some(target) => {
            held.clear();
            held.add(block, i, at.first, target, span);
            &held.consts[..]
        }
        None => own,
    };
    let ctx = SystemCtx {
        topo: shared.topo,
        consts,
        load: shared.load,
        load_scale: block.load_scale[i],
        silicone_stiffness: shared.silicone_stiffness,
        circuit: shared.circuit,
        kind: shared.kind,
    };
    let st = &mut block.state;
    let mut y = st.y.column_mut(i);
    let mut d = st.disc.column_mut(i);
    let job = Job {
        y: y.as_mut_slice(),
        disc: d.as_mut_slice(),
        last_h: &mut st.last_h[i],
        from: span.0,
        to: span.1,
    };
    let mut out = integrate_system(&ctx, job, sd, &call.run, work);
    out.steps += at.steps_before;
    if let Some(target) = call.temperature {
        book_chamber_heat(block, i, at.first, target, out.status, &held.start);
    }
    record(block, i, out);
}

/// After a call with a prescribed temperature: a system that reached the end stands exactly at
/// its target temperatures (the ramp's end, up to rounding before), and the heat the chamber
/// supplied is booked as negative loss, so that `E_el - E_loss - E_lat = rho c V (T - T_start)`
/// holds over the call (and over any sequence of calls) whatever the integrator's error.
pub(super) fn book_chamber_heat(
    block: &mut Block,
    i: usize,
    first: usize,
    target: Broadcast,
    status: Status,
    start: &[[f64; 4]],
) {
    let st = &mut block.state;
    let w = start.len();
    let mut y = st.y.column_mut(i);
    let mut d = st.disc.column_mut(i);
    for (k, (c, &[t0, e_el0, e_loss0, e_lat0])) in block.consts[i * w..(i + 1) * w]
        .iter()
        .zip(start)
        .enumerate()
    {
        let b = k * wv::N;
        if status == Status::Ok {
            y[b + wv::T] = target.get(first + i, k);
            let peak = &mut d[k * crate::topology::wd::N + crate::topology::wd::PEAK];
            *peak = peak.max(y[b + wv::T]);
        }
        let electrical = y[b + wv::E_EL] - e_el0;
        let latent = y[b + wv::E_LAT] - e_lat0;
        let stored = c.heat_capacity * (y[b + wv::T] - t0);
        y[b + wv::E_LOSS] = e_loss0 + electrical - latent - stored;
    }
}

/// Store system `i`'s outcome of this call.
pub(super) fn record(block: &mut Block, i: usize, out: Outcome) {
    let st = &mut block.state;
    st.time[i] = out.time;
    st.status[i] = out.status as u8;
    st.steps[i] = out.steps;
    st.rejected[i] = out.rejected;
    if out.status != Status::Ok {
        st.fail_time[i] = out.time;
    }
}
