//! Brinson systems in lane groups: `N` systems step together, and each chain's joint Newton
//! iteration (`step::newton::iterate`, the law's evaluation and the elimination, the bulk of a
//! step) runs on the chain of every system at once, one system per lane. The rest of a step
//! (the Joule power at both ends, writing the state and committing the phases) and every chain
//! whose iteration does not converge (the nested roots) stay per system; a system gets in a
//! lane the bits it gets alone, because the iteration is the same code at `f64`.
//!
//! On a joint every system keeps its own search for the joint's rate (a resumable root,
//! `step::RootSearch`), and each round balances both chains of every system still searching
//! on the lanes.
//!
//! Used for fixed steps in lock-step: averaged PWM, a constant, spring, table or joint load, no
//! prescribed temperature, bare or (for the wires' step of each coupling interval,
//! `bank::sheathed`) sheathed. The bare calls under the same loads that cannot share one
//! partition (the adaptive solver; fixed steps with resolved PWM, whose edges follow each
//! system's duties; a prescribed temperature, whose ramps are each system's) run in lanes
//! whose systems each keep their own time, step and control
//! (`integrate_own_time`; a lane whose system is done takes the next), when a block holds a
//! lane group's worth of running systems. Everything else goes one system at a time
//! (`super::integrate_alone`).

use super::control::{held_at_end, Ask, Control, MethodControl};
use super::step::{newton, System};
use super::{Block, BrinsonWire};
use crate::bank::advance::{book_chamber_heat, record, Call, Held};
use crate::bank::BlockState;
use crate::integrate::lanes::Shared;
use crate::integrate::{
    factors, next_break, step_ends, tiny, Job, Method, Outcome, Status, SysDrive, CANCEL_EVERY,
};
use crate::load::Load;
use crate::num::LaneVec;
use crate::params::WireConsts;
use crate::physics::brinson::BrinsonState;
use crate::system::SystemCtx;
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether a bare brinson call can go through the lanes (see the module; a sheathed one goes
/// through `sheathed`'s lane groups, which run these for the wires' step).
pub(in crate::bank) fn eligible(call: &Call, block: &Block) -> bool {
    !block.brinson.is_empty() && block.cells.is_empty() && eligible_load(call.shared.load)
}

/// Whether the call's systems can share one partition of it (lock-step groups): fixed steps
/// under averaged PWM, no prescribed temperature; otherwise each lane keeps its own time
/// ([`integrate_own_time`]; a prescribed temperature ramps each system's wires on their own).
pub(in crate::bank) fn lock_step(call: &Call) -> bool {
    matches!(call.run.method, Method::Rk4 { .. })
        && call.drive.resolved_period.is_none()
        && call.temperature.is_none()
}

/// Whether the lane groups take a load: a constant, a spring, a table or a joint (a blocked
/// or prescribed chain has no joint Newton to share).
pub(in crate::bank) fn eligible_load(load: &Load) -> bool {
    matches!(
        load,
        Load::Constant { .. } | Load::Spring { .. } | Load::Tabulated { .. } | Load::Joint(_)
    )
}

/// Work of the lane groups, reused across them.
pub(in crate::bank) struct BrinsonLaneWork<L> {
    iter: newton::ChainIter<L>,
    /// Every wire's constants (the group's), and one chain's wires at the step.
    wires: Vec<newton::WireIn<L>>,
    steps: Vec<newton::StepIn<L>>,
    x0: Vec<L>,
}

impl<L: crate::num::Real> BrinsonLaneWork<L> {
    // Inlined into the dispatched kernels: it builds lane values.
    #[inline(always)]
    pub(in crate::bank) fn new(topo: &crate::topology::Topology) -> Self {
        let (m, wps) = (topo.sds_per_chain, topo.wires_per_sds());
        BrinsonLaneWork {
            iter: newton::ChainIter::new(m, wps),
            wires: Vec::with_capacity(topo.wires()),
            steps: vec![Default::default(); m * wps],
            x0: Vec::with_capacity(m),
        }
    }
}

/// The `N` systems of a lane group: their constants (the bank's, or a sheath's coupling
/// interval's), laws and state.
pub(in crate::bank) struct GroupSystems<'a, const N: usize> {
    pub consts: [&'a [WireConsts]; N],
    pub load_scale: [f64; N],
    pub laws: [&'a [BrinsonWire]; N],
    pub y: [&'a mut [f64]; N],
    pub disc: [&'a mut [f64]; N],
    pub phases: [&'a mut [BrinsonState]; N],
}

/// Advance the lane group at systems `s..s + N` of `block` (running, at the same time) over the
/// call with steps of at most `dt`, as [`super::integrate`] advances each alone, and record them.
#[inline(always)]
pub(in crate::bank) fn integrate_lane_group<const N: usize, L: LaneVec<N>>(
    call: &Call,
    first: usize,
    block: &mut Block,
    s: usize,
    dt: f64,
    lw: &mut BrinsonLaneWork<L>,
) {
    let topo = call.shared.topo;
    let (w, nc, ns, nd) = (topo.wires(), topo.channels(), topo.n_state(), topo.n_disc());
    let t0 = block.state.time[s];
    let drives: [SysDrive; N] =
        std::array::from_fn(|l| call.drive.of_system(first + s + l, nc, t0));
    let Block {
        consts,
        load_scale,
        brinson,
        state,
        ..
    } = &mut *block;
    let mut ys = state.y.as_mut_slice()[s * ns..(s + N) * ns].chunks_exact_mut(ns);
    let mut ds = state.disc.as_mut_slice()[s * nd..(s + N) * nd].chunks_exact_mut(nd);
    let mut phs = state.phases[s * w..(s + N) * w].chunks_exact_mut(w);
    let group = GroupSystems {
        consts: std::array::from_fn(|l| &consts[(s + l) * w..(s + l + 1) * w]),
        load_scale: std::array::from_fn(|l| load_scale[s + l]),
        laws: std::array::from_fn(|l| &brinson[(s + l) * w..(s + l + 1) * w]),
        y: std::array::from_fn(|_| ys.next().unwrap()),
        disc: std::array::from_fn(|_| ds.next().unwrap()),
        phases: std::array::from_fn(|_| phs.next().unwrap()),
    };
    let span = (t0, t0 + call.duration);
    let out = integrate_group(&call.shared, group, &drives, span, dt, call.run.cancel, lw);
    for (l, o) in out.into_iter().enumerate() {
        record(block, s + l, o);
    }
}

/// Advance `group` over `span` with steps of at most `dt` under `drives`, as
/// [`super::integrate`] advances each system alone: each system's outcome (a failed one stops
/// where it failed, the others go on).
#[inline(always)]
pub(in crate::bank) fn integrate_group<const N: usize, L: LaneVec<N>>(
    shared: &Shared,
    group: GroupSystems<N>,
    drives: &[SysDrive; N],
    span: (f64, f64),
    dt: f64,
    cancel: &AtomicBool,
    lw: &mut BrinsonLaneWork<L>,
) -> [Outcome; N] {
    let topo = shared.topo;
    let nc = topo.channels();
    let GroupSystems {
        consts,
        load_scale,
        laws,
        y: mut ys,
        disc: mut ds,
        phases: mut phs,
    } = group;
    let ctxs: [SystemCtx; N] = std::array::from_fn(|l| SystemCtx {
        topo,
        consts: consts[l],
        load: shared.load,
        load_scale: load_scale[l],
        silicone_stiffness: shared.silicone_stiffness,
        circuit: shared.circuit,
        kind: shared.kind,
    });
    let mut systems: [System; N] = std::array::from_fn(|l| System::new(&ctxs[l], laws[l]));
    lw.wires.clear();
    for w in 0..topo.wires() {
        let ins: [_; N] = std::array::from_fn(|l| systems[l].newton_wire(w));
        lw.wires.push(newton::WireIn::gather(|l| ins[l]));
    }
    let mut factor = vec![vec![0.0; nc]; N];
    let (t0, to) = span;
    let mut out = [Outcome {
        status: Status::Ok,
        steps: 0,
        rejected: 0,
        time: t0,
    }; N];
    let mut live = [true; N];
    // Phases the balance reads on a lane whose system stopped (its results are not used).
    let rest = phs[0].to_vec();
    let (mut t, mut end, mut steps) = (t0, to, 0u64);
    'call: while to - t > tiny(to) {
        let tb = next_break(t, to, &drives[0], shared.load.breakpoints());
        for l in 0..N {
            factors(0.5 * (t + tb), &drives[l], &mut factor[l]);
        }
        for t1 in step_ends(t, tb, dt) {
            let mut states = ys.iter_mut().zip(ds.iter_mut()).zip(phs.iter_mut());
            let mut lanes: [Option<LaneStep>; N] = std::array::from_fn(|l| {
                let ((y, disc), phases) = states.next().unwrap();
                live[l].then(|| LaneStep {
                    y,
                    disc,
                    phases,
                    drive: &drives[l],
                    factor: &factor[l],
                    span: (t, t1),
                    held: None,
                })
            });
            let stepped = step_lanes(&mut systems, &mut lanes, &rest, lw);
            for l in 0..N {
                if !live[l] {
                    continue;
                }
                if stepped[l] {
                    out[l].steps += 1;
                } else {
                    // Not finite: the system stops where it was, as alone.
                    live[l] = false;
                    out[l].status = Status::NonFinite;
                    out[l].time = t;
                }
            }
            t = t1;
            if !live.iter().any(|&v| v) {
                break 'call;
            }
            steps += 1;
            if steps.is_multiple_of(CANCEL_EVERY) && cancel.load(Ordering::Relaxed) {
                end = t;
                break 'call;
            }
        }
    }
    for l in (0..N).filter(|&l| live[l]) {
        out[l].time = end;
    }
    out
}

/// One system's implicit step in a lane: its state (stepped in place), drive, the power
/// factors of its segment, the step's span and its held wires' temperatures at the step's end
/// (under a prescribed temperature).
struct LaneStep<'a> {
    pub y: &'a mut [f64],
    pub disc: &'a mut [f64],
    pub phases: &'a mut [BrinsonState],
    pub drive: &'a SysDrive,
    pub factor: &'a [f64],
    pub span: (f64, f64),
    pub held: Option<&'a [f64]>,
}

/// One implicit step of the system in each lane that has one, each from its own state over
/// its own span, as [`System::step`] takes it alone, with the chains' balance on the lanes
/// ([`balance`]). Per lane, whether its step was finite (a system whose step was not keeps its
/// state). `rest`: phases for the balance to read on the lanes without a step.
#[inline(always)]
fn step_lanes<const N: usize, L: LaneVec<N>>(
    systems: &mut [System; N],
    lanes: &mut [Option<LaneStep>; N],
    rest: &[BrinsonState],
    lw: &mut BrinsonLaneWork<L>,
) -> [bool; N] {
    let on: [bool; N] = std::array::from_fn(|l| lanes[l].is_some());
    let ends: [f64; N] = std::array::from_fn(|l| lanes[l].as_ref().map_or(0.0, |s| s.span.1));
    for (system, lane) in systems.iter_mut().zip(lanes.iter()) {
        if let Some(s) = lane {
            system.begin(s.y, s.drive, s.factor, s.held, s.span);
        }
    }
    let mut finite = on;
    {
        let phs: [&[BrinsonState]; N] =
            std::array::from_fn(|l| lanes[l].as_ref().map_or(rest, |s| &*s.phases));
        let mut pass_on = on;
        for pass in 0..2 {
            for l in (0..N).filter(|&l| pass_on[l]) {
                systems[l].heat_of_pass();
            }
            let balanced = balance(systems, &phs, pass_on, pass, ends, lw);
            for l in (0..N).filter(|&l| pass_on[l] && !balanced[l]) {
                finite[l] = false;
            }
            pass_on = std::array::from_fn(|l| pass_on[l] && balanced[l]);
            if pass == 0 {
                for (l, lane) in lanes.iter().enumerate() {
                    if let Some(s) = lane.as_ref().filter(|_| pass_on[l]) {
                        if systems[l].end_power_unchanged(s.drive, s.factor) {
                            // The end's power is the start's (no current): the first pass was
                            // the step.
                            pass_on[l] = false;
                        }
                    }
                }
            }
            if !pass_on.iter().any(|&p| p) {
                break;
            }
        }
    }
    let mut stepped = [false; N];
    for (l, lane) in lanes.iter_mut().enumerate() {
        if let Some(s) = lane.as_mut().filter(|_| finite[l]) {
            stepped[l] = systems[l].finish(s.y, s.disc, s.phases);
        }
    }
    stepped
}

/// Chain `ch` of the systems `on` in balance at their steps' ends `t` (its tendon's far end moved
/// by `geo` on a joint): the joint Newton on the lanes, the nested roots for each system where
/// it does not converge. Which systems balanced (the others' balance is not finite).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn balance_chain<const N: usize, L: LaneVec<N>>(
    systems: &mut [System; N],
    phs: &[&[BrinsonState]; N],
    on: [bool; N],
    ch: usize,
    t: [f64; N],
    geo: [f64; N],
    lw: &mut BrinsonLaneWork<L>,
) -> [bool; N] {
    let ctx = systems[0].ctx();
    let topo = ctx.topo;
    let (m, wps) = (topo.sds_per_chain, topo.wires_per_sds());
    let per_chain = m * wps;
    let chains: [_; N] = std::array::from_fn(|l| systems[l].newton_chain(ch, geo[l]));
    // Without tension (the wires at rest) the iteration does not start: no gathers then.
    let tense: [bool; N] = std::array::from_fn(|l| on[l] && chains[l].tense());
    let load = newton::ChainLoad::of(ctx.load).filter(|_| tense.iter().any(|&t| t));
    let converged: [Option<f64>; N] = match load {
        Some(load) => {
            let w0 = ch * per_chain;
            for (i, step) in lw.steps.iter_mut().enumerate() {
                let ins: [_; N] = std::array::from_fn(|l| systems[l].newton_step(w0 + i, phs[l]));
                *step = newton::StepIn::gather(|l| ins[l]);
            }
            lw.x0.clear();
            lw.x0
                .extend((0..m).map(|k| L::from_fn(|l| systems[l].contraction(ch * m + k))));
            let chain = newton::ChainIn::gather(&chains);
            let active = L::from_fn(|l| if tense[l] { 1.0 } else { 0.0 }).gt(L::splat(0.5));
            let (conv, f) = newton::iterate(
                &lw.wires[w0..w0 + per_chain],
                &lw.steps,
                &lw.x0,
                &chain,
                load,
                ctx.silicone_stiffness,
                wps,
                active,
                &mut lw.iter,
            );
            std::array::from_fn(|l| L::mask_lane(conv, l).then(|| f.lane(l)))
        }
        None => [None; N],
    };
    std::array::from_fn(|l| {
        on[l]
            && match converged[l] {
                Some(f) => {
                    systems[l].store_converged(ch, f, &lw.iter, l);
                    true
                }
                None => systems[l].chain_nested(ch, t[l], phs[l], geo[l]),
            }
    })
}

/// Every chain (or the joint) of the systems `on` in balance at their steps' ends `t` (pass
/// `pass`), as [`System::balance`] finds it for each. On a joint every system searches its own
/// unknown ([`System::joint`]), with both chains of every system still searching balanced
/// together at each round; chain-wise, one round. Which systems balanced (the others' balance
/// is not finite). The chains go through one call of [`balance_chain`], so that the joint
/// Newton is compiled once per instruction set.
#[inline(always)]
fn balance<const N: usize, L: LaneVec<N>>(
    systems: &mut [System; N],
    phs: &[&[BrinsonState]; N],
    on: [bool; N],
    pass: usize,
    t: [f64; N],
    lw: &mut BrinsonLaneWork<L>,
) -> [bool; N] {
    let joint = match systems[0].ctx().load {
        Load::Joint(j) => Some(j),
        _ => None,
    };
    let chains = systems[0].ctx().topo.chains;
    let mut searches: [_; N] = std::array::from_fn(|l| systems[l].joint_search(pass));
    let mut searching = on;
    let mut balanced = [false; N];
    while searching.iter().any(|&s| s) {
        let points: [_; N] = std::array::from_fn(|l| match joint {
            Some(j) => systems[l].joint_point(j, searches[l].x()),
            None => (0.0, 0.0, [0.0; 2]),
        });
        let mut chains_ok = searching;
        for ch in 0..chains {
            let geo = std::array::from_fn(|l| points[l].2[ch]);
            chains_ok = balance_chain(systems, phs, chains_ok, ch, t, geo, lw);
        }
        let Some(j) = joint else {
            return chains_ok;
        };
        for l in 0..N {
            if !searching[l] {
                continue;
            }
            let (theta, omega, _) = points[l];
            let (v, d) = if chains_ok[l] {
                systems[l].joint_residual(j, theta, omega)
            } else {
                (f64::NAN, f64::NAN)
            };
            if let Some(root) = searches[l].feed(v, d) {
                searching[l] = false;
                balanced[l] = chains_ok[l] && root.is_finite();
            }
        }
    }
    balanced
}

/// A call of a block's brinson systems through lanes of `N` systems that each keep their own
/// time and step (the adaptive solver, or fixed steps between each system's own PWM edges):
/// each lane's system has the control it has alone ([`MethodControl`]), the implicit steps the
/// lanes ask for are taken together ([`step_lanes`]), and a lane whose system is done takes the
/// next. Each system gets the bits it gets alone.
#[inline(always)]
pub(in crate::bank) fn integrate_own_time<const N: usize, L: LaneVec<N>>(
    call: &Call,
    first: usize,
    block: &mut Block,
    lw: &mut BrinsonLaneWork<L>,
) {
    let topo = call.shared.topo;
    let w = topo.wires();
    let running = |s: usize| block.state.status[s] == Status::Ok as u8;
    // A prescribed temperature: every running system's ramps, in the order they run.
    let mut ramps = Held::default();
    if let Some(target) = call.temperature {
        for s in (0..block.n).filter(|&s| running(s)) {
            let from = block.state.time[s];
            ramps.add(block, s, first, target, (from, from + call.duration));
        }
    }
    let mut held_end: [Vec<f64>; N] = std::array::from_fn(|_| vec![0.0; w]);
    let outcomes = {
        let Block {
            n,
            consts,
            load_scale,
            brinson,
            state,
            ..
        } = &mut *block;
        let (ns, nd, nc) = (topo.n_state(), topo.n_disc(), topo.channels());
        let BlockState {
            y,
            disc,
            time,
            last_h,
            status,
            steps,
            rejected,
            phases,
            ..
        } = state;
        let ctxs: Vec<SystemCtx> = (0..*n)
            .map(|s| SystemCtx {
                topo,
                consts: &consts[s * w..(s + 1) * w],
                load: call.shared.load,
                load_scale: load_scale[s],
                silicone_stiffness: call.shared.silicone_stiffness,
                circuit: call.shared.circuit,
                kind: call.shared.kind,
            })
            .collect();
        let laws = |s: usize| &brinson[s * w..(s + 1) * w];
        // The running systems, in order: each one's state, step and drive.
        let mut pending = Vec::new();
        let mut drives = Vec::new();
        let per_system = y
            .as_mut_slice()
            .chunks_exact_mut(ns)
            .zip(disc.as_mut_slice().chunks_exact_mut(nd))
            .zip(phases.chunks_exact_mut(w))
            .zip(last_h.iter_mut())
            .enumerate();
        for (s, (((y, disc), phases), last_h)) in per_system {
            if status[s] != Status::Ok as u8 {
                // A failed system stays where it failed.
                steps[s] = 0;
                rejected[s] = 0;
                continue;
            }
            let (from, to) = (time[s], time[s] + call.duration);
            let job = Job {
                y,
                disc,
                last_h,
                from,
                to,
            };
            pending.push((s, job, phases));
            drives.push(call.drive.of_system(first + s, nc, from));
        }
        let Some((s0, _, phases0)) = pending.first() else {
            return;
        };
        // Phases the balance reads on a lane without a step (its results are not used).
        let rest = phases0.to_vec();
        let s0 = *s0;
        let mut outcomes: Vec<(usize, usize, Outcome)> = Vec::with_capacity(pending.len());
        let mut queue = pending.into_iter().enumerate();
        let mut systems: [System; N] = std::array::from_fn(|_| System::new(&ctxs[s0], laws(s0)));
        let mut lanes: [Option<OwnTime>; N] = std::array::from_fn(|_| None);
        let mut stepped: [Option<bool>; N] = [None; N];
        let cancel = call.run.cancel;
        loop {
            let mut refilled = false;
            for l in 0..N {
                loop {
                    if let Some(lane) = &mut lanes[l] {
                        let drive = &drives[lane.job];
                        let ask =
                            lane.control
                                .resume(stepped[l].take(), laws(lane.s), drive, cancel);
                        if ask.is_some() {
                            lane.ask = ask;
                            break;
                        }
                        outcomes.push((lane.s, lane.job, lane.control.outcome()));
                        lanes[l] = None;
                    }
                    // As alone, no system starts once the cancel flag is up.
                    if cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    let Some((k, (s, job, phases))) = queue.next() else {
                        break;
                    };
                    systems[l] = System::new(&ctxs[s], laws(s));
                    lanes[l] = Some(OwnTime {
                        s,
                        job: k,
                        control: MethodControl::new(&ctxs[s], job, phases, call.run.method),
                        ask: None,
                    });
                    refilled = true;
                }
            }
            if lanes.iter().all(Option::is_none) {
                break;
            }
            if refilled {
                lw.wires.clear();
                for wire in 0..w {
                    let ins: [_; N] = std::array::from_fn(|l| systems[l].newton_wire(wire));
                    lw.wires.push(newton::WireIn::gather(|l| ins[l]));
                }
            }
            let mut lane_steps: [Option<LaneStep>; N] = {
                let mut it = lanes.iter_mut().zip(held_end.iter_mut());
                std::array::from_fn(|_| {
                    let (lane, end) = it.next().unwrap();
                    let lane = lane.as_mut()?;
                    let ask = lane.ask.take()?;
                    let trial = lane.control.trial(ask.trial);
                    let k = lane.job;
                    let held = call.temperature.map(|_| {
                        held_at_end(&ramps.rate[k * w..(k + 1) * w], trial.y, ask.held_for, end);
                        &end[..]
                    });
                    Some(LaneStep {
                        y: trial.y,
                        disc: trial.disc,
                        phases: trial.phases,
                        drive: &drives[k],
                        factor: trial.factor,
                        span: ask.span,
                        held,
                    })
                })
            };
            let on: [bool; N] = std::array::from_fn(|l| lane_steps[l].is_some());
            let ok = step_lanes(&mut systems, &mut lane_steps, &rest, lw);
            for l in (0..N).filter(|&l| on[l]) {
                stepped[l] = Some(ok[l]);
            }
        }
        outcomes
    };
    for (s, k, out) in outcomes {
        if let Some(target) = call.temperature {
            let start = &ramps.start[k * w..(k + 1) * w];
            book_chamber_heat(block, s, first, target, out.status, start);
        }
        record(block, s, out);
    }
}

/// A lane's system on its own time: which system (of the block, and of the call's running
/// ones), its control (fixed steps or the step doubling), and the step it asks for.
struct OwnTime<'s> {
    s: usize,
    job: usize,
    control: MethodControl<'s>,
    ask: Option<Ask>,
}
