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
//! `bank::sheathed`) sheathed; everything else goes one system at a time
//! (`super::integrate_alone`).

use super::step::{newton, System};
use super::{Block, BrinsonWire};
use crate::bank::advance::{record, Call};
use crate::integrate::lanes::Shared;
use crate::integrate::{
    factors, next_break, step_ends, tiny, Method, Outcome, Status, SysDrive, CANCEL_EVERY,
};
use crate::load::Load;
use crate::num::LaneVec;
use crate::params::WireConsts;
use crate::physics::brinson::BrinsonState;
use crate::system::SystemCtx;
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether a bare brinson call can go through the lane groups (see the module; a sheathed one
/// goes through `sheathed`'s lane groups, which run these for the wires' step).
pub(in crate::bank) fn eligible(call: &Call, block: &Block) -> bool {
    !block.brinson.is_empty()
        && block.cells.is_empty()
        && call.temperature.is_none()
        && call.drive.resolved_period.is_none()
        && matches!(call.run.method, Method::Rk4 { .. })
        && eligible_load(call.shared.load)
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
    let drives: [SysDrive; N] = std::array::from_fn(|l| SysDrive {
        level: (0..nc)
            .map(|c| call.drive.level.get(first + s + l, c))
            .collect(),
        duty: (0..nc)
            .map(|c| call.drive.duty.get(first + s + l, c))
            .collect(),
        resolved_period: None,
        t0,
    });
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
        y: ys,
        disc: ds,
        phases: phs,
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
    let (mut t, mut end, mut steps) = (t0, to, 0u64);
    'call: while to - t > tiny(to) {
        let tb = next_break(t, to, &drives[0], shared.load.breakpoints());
        for l in 0..N {
            factors(0.5 * (t + tb), &drives[l], &mut factor[l]);
        }
        for t1 in step_ends(t, tb, dt) {
            let mut pass_on = live;
            for l in (0..N).filter(|&l| live[l]) {
                systems[l].begin(ys[l], &drives[l], &factor[l], None, (t, t1));
            }
            for pass in 0..2 {
                for l in (0..N).filter(|&l| pass_on[l]) {
                    systems[l].heat_of_pass();
                }
                let balanced = balance(&mut systems, &phs, pass_on, pass, t1, lw);
                for l in (0..N).filter(|&l| pass_on[l] && !balanced[l]) {
                    // Not finite: the system stops where it was, as alone.
                    live[l] = false;
                    out[l].status = Status::NonFinite;
                    out[l].time = t;
                }
                pass_on = std::array::from_fn(|l| pass_on[l] && balanced[l]);
                if pass == 0 {
                    for l in 0..N {
                        if pass_on[l] && systems[l].end_power_unchanged(&drives[l], &factor[l]) {
                            pass_on[l] = false;
                        }
                    }
                }
                if !pass_on.iter().any(|&p| p) {
                    break;
                }
            }
            for l in 0..N {
                if !live[l] {
                    continue;
                }
                if systems[l].finish(ys[l], ds[l], phs[l]) {
                    out[l].steps += 1;
                } else {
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

/// Chain `ch` of the systems `on` in balance at the step's end `t` (its tendon's far end moved
/// by `geo` on a joint): the joint Newton on the lanes, the nested roots for each system where
/// it does not converge. Which systems balanced (the others' balance is not finite).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn balance_chain<const N: usize, L: LaneVec<N>>(
    systems: &mut [System; N],
    phs: &[&mut [BrinsonState]],
    on: [bool; N],
    ch: usize,
    t: f64,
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
                None => systems[l].chain_nested(ch, t, phs[l], geo[l]),
            }
    })
}

/// Every chain (or the joint) of the systems `on` in balance at the step's end `t` (pass
/// `pass`), as [`System::balance`] finds it for each. On a joint every system searches its own
/// unknown ([`System::joint`]), with both chains of every system still searching balanced
/// together at each round; chain-wise, one round. Which systems balanced (the others' balance
/// is not finite). The chains go through one call of [`balance_chain`], so that the joint
/// Newton is compiled once per instruction set.
#[inline(always)]
fn balance<const N: usize, L: LaneVec<N>>(
    systems: &mut [System; N],
    phs: &[&mut [BrinsonState]],
    on: [bool; N],
    pass: usize,
    t: f64,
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
