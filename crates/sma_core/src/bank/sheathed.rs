//! Wires cast in silicone (docs/physics.md, "Silicone sheath" and "Integration"): every wire's
//! shells are advanced by their own implicit TR-BDF2 step, and the wire's convection to air is
//! replaced by its conduction into the first shell.
//!
//! The coupling, per interval `h` of the call (RK4: its `dt`; adaptive: at most
//! [`ADAPTIVE_COUPLING_STEP`]):
//!
//! 1. The shells' step with the wire held at a constant temperature `T_b` is affine in `T_b`
//!    (`SheathCell::step_with_wire_held`): one step from the present shells with `T_b = T_w(t)`
//!    and one unit response give the heat the wire gives the silicone over the interval,
//!    `Q(T_b) = Q_0 + (T_b - T_w) dQ`.
//! 2. The wire's own step (RK4 or adaptive, latent heat and mechanics as for a bare wire) runs
//!    with that affine law as its loss, `h S (T - T_eff)` with `h S = dQ/h` and
//!    `T_eff = T_w - Q_0/dQ`, so the transformation sees the heat conduction takes out of it.
//! 3. The heat it actually lost, `Q`, fixes `T_b` (`Q(T_b) = Q`), and the shells take the
//!    superposed state: they receive exactly the heat the wire lost, so the energy closes to
//!    rounding. The wire's loss counter then holds the heat given to the surroundings.
//!
//! The stiff modes (thin inner shells) are implicit; the wire's explicit part is bounded by
//! `dQ/h`, below the first shell's conductance and falling with `h`, so the wire's step keeps
//! its bare stability limit. The coupling is first order in `h` (tests/sheath_bank.rs measures
//! it); the wire's own step keeps its order.
//!
//! Steps 1 and 3 are written once over [`Real`]: for one system (`f64`, any method, either
//! law) and for a lane group of `N` systems (fixed-step RK4, averaged PWM; Liang-Rogers without a
//! joint or prescribed load, or brinson without a blocked or prescribed one), whose cells sit
//! side by side on the lanes and whose wires take step 2 in a lane kernel
//! ([`integrate_lane_group`]): Liang-Rogers's RK4 lanes, or the brinson lane groups
//! (`brinson::lanes`). The held step and its unit
//! response share one factorisation of the shells' matrices. Every system gets the same bits
//! in a lane group, alone, at any instruction set and on any thread.

use super::advance::{record, Call, OuterSurface};
use super::brinson::lanes::{self as brinson_lanes, BrinsonLaneWork, GroupSystems};
use super::Block;
use crate::bank::spec::BankSpec;
use crate::error::Result;
use crate::integrate::lanes::{self, Lane, LaneSys, LaneWork};
use crate::integrate::{integrate_system, Job, Method, Outcome, Run, Status, SysDrive, Work};
use crate::num::{LaneVec, Real};
use crate::params::{WireConsts, P};
use crate::physics::sheath::{Sheath, SheathCell, SheathCellOf, TrBdf2};
use crate::system::SystemCtx;
use crate::topology::{wv, Topology};
use std::f64::consts::PI;
use std::sync::atomic::Ordering;

/// Longest coupling interval of the adaptive solver with a sheath, s (the coupling is first
/// order; at 1e-4 s it moves the paper's pulse by well under 0.1 K).
pub const ADAPTIVE_COUPLING_STEP: f64 = 1e-4;

/// The shell count of the bank: the sheath's own, or the automatic count for the first wire
/// (every wire of a bank gets the same count, so the shells read out as one array).
pub(super) fn shell_count(spec: &BankSpec, sheath: &Sheath) -> Result<usize> {
    let p = spec.wire_params(0);
    let rw = 0.5 * p.get(P::Diameter);
    if sheath.cell_radius == rw {
        return Ok(0);
    }
    match sheath.shells {
        Some(n) => Ok(n),
        None => Ok(sheath
            .auto_shells(
                rw,
                p.get(P::Density) * p.get(P::SpecificHeat),
                p.get(P::Length),
            )?
            .0),
    }
}

/// The cell of every wire of `consts` with `shells` shells.
pub(super) fn cells(
    sheath: &Sheath,
    shells: usize,
    consts: &[WireConsts],
) -> Result<Vec<SheathCell>> {
    consts
        .iter()
        .map(|c| {
            let rw = c.surface / (2.0 * PI * c.length);
            let rho_c = c.heat_capacity / (PI * rw * rw * c.length);
            sheath.cell_with(shells, rw, rho_c, c.length)
        })
        .collect()
}

/// The coupling interval of a method.
pub(super) fn coupling_step(method: Method) -> f64 {
    match method {
        Method::Rk4 { dt } => dt,
        Method::Adaptive { h_max, .. } => h_max.min(ADAPTIVE_COUPLING_STEP),
    }
}

/// The coupling intervals of a call over `span`: `n` even parts of at most the coupling step.
#[derive(Clone, Copy)]
struct Intervals {
    from: f64,
    to: f64,
    n: u64,
}

impl Intervals {
    fn new(span: (f64, f64), method: Method) -> Self {
        let (from, to) = span;
        let n = (((to - from) / coupling_step(method)) * (1.0 - 1e-12))
            .ceil()
            .max(1.0) as u64;
        Intervals { from, to, n }
    }

    /// Interval `k`, `(t_a, t_b)`.
    fn get(&self, k: u64) -> (f64, f64) {
        let (from, to, n) = (self.from, self.to, self.n);
        let t_a = from + (to - from) * (k as f64 / n as f64);
        let t_b = if k + 1 == n {
            to
        } else {
            from + (to - from) * ((k + 1) as f64 / n as f64)
        };
        (t_a, t_b)
    }
}

/// The free surface's coefficient over an interval, W/(m^2 K): the bank's cooling law (or the
/// sheath's `outer_h`) at the outermost node's temperature `t_out` at the interval's start, held
/// over it (the coupling is first order in the interval already).
fn outer_coefficient(outer: &OuterSurface, c: &WireConsts, t_out: f64) -> f64 {
    outer
        .cooling
        .sheet_coefficient(outer.outer_h, c.length, t_out, c.ambient)
}

/// What the shells' step gives for one wire over one interval, affine in the held temperature.
#[derive(Clone, Copy)]
struct Response<R> {
    /// Heat from the wire into the cell and to the surroundings with the wire held at its
    /// present temperature, J.
    q0: R,
    a0: R,
    /// The same per kelvin of held temperature (the unit response), J/K.
    dq: R,
    da: R,
}

/// The coupling of the wires of one system (`R = f64`) or of one lane group (a lane type) over
/// one interval: steps 1 and 3 of the module docs, written once for both.
struct Coupling<R> {
    tr: TrBdf2<R>,
    /// Every wire's cell stepped with the wire held, and its unit response (wire-major, the
    /// wire's node first).
    held: Vec<R>,
    unit: Vec<R>,
    resp: Vec<Response<R>>,
    /// Every wire's loss counter at the interval's start.
    e_loss0: Vec<R>,
}

impl<R: Real> Coupling<R> {
    #[inline(always)]
    fn new(wires: usize, nodes: usize) -> Self {
        let z = R::splat(0.0);
        let none = Response {
            q0: z,
            a0: z,
            dq: z,
            da: z,
        };
        Coupling {
            tr: TrBdf2::new(),
            held: vec![z; wires * nodes],
            unit: vec![z; wires * nodes],
            resp: vec![none; wires],
            e_loss0: vec![z; wires],
        }
    }

    /// Step 1 for wire `j` (temperature `t_w`, loss counter `e_loss`, shells `shells`) over an
    /// interval of `h` seconds: the shells' response, and the wire's loss law over the interval,
    /// `(h0, T_eff)` of `h S (T - T_eff)`, to give its integrator.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn respond(
        &mut self,
        j: usize,
        cell: &SheathCellOf<R>,
        t_w: R,
        e_loss: R,
        shells: &[R],
        (ambient, surface): (R, R),
        outer_h: R,
        h: f64,
    ) -> (R, R) {
        let s = R::splat;
        let m = cell.nodes();
        let hb = &mut self.held[j * m..(j + 1) * m];
        hb[0] = t_w;
        hb[1..].copy_from_slice(shells);
        let ub = &mut self.unit[j * m..(j + 1) * m];
        ub.fill(s(0.0));
        ub[0] = s(1.0);
        // One factorisation for both: the same matrices, so each gets the bits of its own step.
        self.tr.factorise(cell, outer_h, h, true);
        let r0 = self.tr.step(cell, hb, s(0.0), ambient);
        let r1 = self.tr.step(cell, ub, s(0.0), s(0.0));
        let (q0, dq) = if m > 1 {
            (r0.wire_to_sheath, r1.wire_to_sheath)
        } else {
            (r0.to_ambient, r1.to_ambient)
        };
        self.resp[j] = Response {
            q0,
            a0: r0.to_ambient,
            dq,
            da: r1.to_ambient,
        };
        self.e_loss0[j] = e_loss;
        let conducts = dq.gt(s(0.0));
        (
            R::select(conducts, dq / (s(h) * surface), s(0.0)),
            R::select(conducts, t_w - q0 / dq, t_w),
        )
    }

    /// Step 3 for wire `j`, whose loss counter stands at `e_loss` after the wire's step: the
    /// shells take the superposed state that received exactly the heat the wire lost (in the
    /// lanes where `keep` holds), and the counter becomes the heat given to the surroundings.
    #[inline(always)]
    fn superpose(&self, j: usize, e_loss: R, shells: &mut [R], keep: R::Mask) -> R {
        let s = R::splat;
        let m = shells.len() + 1;
        let (r, e_loss0) = (&self.resp[j], self.e_loss0[j]);
        let lost = e_loss - e_loss0;
        let x = R::select(r.dq.gt(s(0.0)), (lost - r.q0) / r.dq, s(0.0));
        let hb = &self.held[j * m + 1..(j + 1) * m];
        let ub = &self.unit[j * m + 1..(j + 1) * m];
        for ((v, &b), &u) in shells.iter_mut().zip(hb).zip(ub) {
            *v = R::select(keep, b + x * u, *v);
        }
        R::select(keep, e_loss0 + r.a0 + x * r.da, e_loss)
    }
}

/// Integrate sheathed system `i` of `block` over `span` (see the module docs) and record it.
#[allow(clippy::too_many_arguments)]
pub(super) fn integrate_sheathed(
    ctx_base: &SystemCtx,
    run: &Run,
    outer: &OuterSurface,
    block: &mut Block,
    i: usize,
    span: (f64, f64),
    sd: &SysDrive,
    steps_before: u64,
    work: &mut Work,
) {
    let parts = Intervals::new(span, run.method);
    integrate_intervals(
        ctx_base,
        run,
        outer,
        block,
        i,
        (parts, 0),
        sd,
        steps_before,
        work,
    );
}

/// [`integrate_sheathed`] from interval `k0` of `parts` on.
#[allow(clippy::too_many_arguments)]
fn integrate_intervals(
    ctx_base: &SystemCtx,
    run: &Run,
    outer: &OuterSurface,
    block: &mut Block,
    i: usize,
    (parts, k0): (Intervals, u64),
    sd: &SysDrive,
    steps_before: u64,
    work: &mut Work,
) {
    let w = ctx_base.topo.wires();
    let cells = &block.cells[i * w..(i + 1) * w];
    let m = cells[0].nodes();
    let ns = m - 1;
    let mut consts = block.consts[i * w..(i + 1) * w].to_vec();
    let base_consts = &block.consts[i * w..(i + 1) * w];
    let st = &mut block.state;
    let shells = &mut st.shells[i * w * ns..(i + 1) * w * ns];
    let mut y = st.y.column_mut(i);
    let y = y.as_mut_slice();
    let mut d = st.disc.column_mut(i);
    let disc = d.as_mut_slice();
    let mut coupling = Coupling::<f64>::new(w, m);
    let mut out = Outcome {
        status: Status::Ok,
        steps: steps_before,
        rejected: 0,
        time: parts.get(k0).0,
    };
    for k in k0..parts.n {
        let (t_a, t_b) = parts.get(k);
        let h = t_b - t_a;
        if run.cancel.load(Ordering::Relaxed) {
            out.time = t_a;
            break;
        }
        for (j, (cell, c)) in cells.iter().zip(base_consts).enumerate() {
            let b = j * wv::N;
            let sh = &shells[j * ns..(j + 1) * ns];
            let t_out = if ns > 0 { sh[ns - 1] } else { y[b + wv::T] };
            let (h0, ambient) = coupling.respond(
                j,
                cell,
                y[b + wv::T],
                y[b + wv::E_LOSS],
                sh,
                (c.ambient, c.surface),
                outer_coefficient(outer, c, t_out),
                h,
            );
            (consts[j].h0, consts[j].h2, consts[j].ambient) = (h0, 0.0, ambient);
        }
        let ctx = SystemCtx {
            consts: &consts,
            ..*ctx_base
        };
        let job = Job {
            y: &mut *y,
            disc: &mut *disc,
            last_h: &mut st.last_h[i],
            from: t_a,
            to: t_b,
        };
        let o = if block.brinson.is_empty() {
            integrate_system(&ctx, job, sd, run, work)
        } else {
            let laws = &block.brinson[i * w..(i + 1) * w];
            let phases = &mut st.phases[i * w..(i + 1) * w];
            super::brinson::integrate(&ctx, laws, phases, job, sd, run, None)
        };
        out.steps += o.steps;
        out.rejected += o.rejected;
        out.time = o.time;
        if o.status != Status::Ok {
            // The failed interval's heat stays with the wire's counter (the state is the last
            // finite one; the system is frozen from here).
            out.status = o.status;
            break;
        }
        for j in 0..w {
            let e = &mut y[j * wv::N + wv::E_LOSS];
            *e = coupling.superpose(j, *e, &mut shells[j * ns..(j + 1) * ns], true);
        }
    }
    record(block, i, out);
}

/// Whether a call on a sheathed block runs its lane groups through the lane kernels (the lanes
/// not switched off, fixed-step RK4, averaged PWM, no prescribed temperature; the Liang-Rogers
/// law without a joint or prescribed load, or the brinson law on a load its lane groups take):
/// its step if so.
pub(super) fn lane_step(call: &Call, block: &Block) -> Option<f64> {
    let wires_in_lanes = if block.brinson.is_empty() {
        lanes::eligible(call.shared.load, call.drive.resolved_period.is_some())
    } else {
        brinson_lanes::eligible_load(call.shared.load) && call.drive.resolved_period.is_none()
    };
    match call.run.method {
        Method::Rk4 { dt }
            if crate::dispatch::lanes_enabled()
                && !block.cells.is_empty()
                && call.temperature.is_none()
                && wires_in_lanes =>
        {
            Some(dt)
        }
        _ => None,
    }
}

/// Work of the sheathed lane groups of a block, reused across groups.
pub(super) struct SheathLaneWork<L> {
    lanes: LaneWork<L>,
    brinson: BrinsonLaneWork<L>,
    work: Work,
    cells: Vec<SheathCellOf<L>>,
    shells: Vec<L>,
    consts: Vec<WireConsts>,
    coupling: Option<Coupling<L>>,
    level: Vec<f64>,
    duty: Vec<f64>,
}

impl<L: Real> SheathLaneWork<L> {
    #[inline(always)]
    pub(super) fn new(topo: &Topology) -> Self {
        SheathLaneWork {
            lanes: LaneWork::new(topo),
            brinson: BrinsonLaneWork::new(topo),
            work: Work::new(topo),
            cells: Vec::new(),
            shells: Vec::new(),
            consts: Vec::new(),
            coupling: None,
            level: Vec::new(),
            duty: Vec::new(),
        }
    }
}

/// Integrate the `N` sheathed systems `s..s + N` of `block` (whose first system is system
/// `first` of the bank), all at the same time and running, over the call with RK4 steps of
/// `dt`, and record them. Every coupling interval is steps 1 to 3 of the module docs with the
/// shells' steps on the lanes (the cells of the `N` systems side by side, [`TrBdf2`] over `L`)
/// and the wires' RK4 step in the lane kernel; each system gets the bits it gets alone. A
/// system whose step the lane kernel leaves (a frontier, its stability limit, a non-finite
/// state) finishes that interval's step alone and rejoins; a failed one leaves the group, whose
/// others finish the call alone.
#[inline(always)]
pub(super) fn integrate_lane_group<const N: usize, L: LaneVec<N>>(
    call: &Call,
    first: usize,
    block: &mut Block,
    s: usize,
    dt: f64,
    lw: &mut SheathLaneWork<L>,
) {
    let topo = call.shared.topo;
    let (w, nc, n_y, n_d) = (topo.wires(), topo.channels(), topo.n_state(), topo.n_disc());
    let cancel = call.run.cancel;
    let m = block.cells[s * w].nodes();
    let ns = m - 1;
    let SheathLaneWork {
        lanes: kernel,
        brinson,
        work,
        cells,
        shells,
        consts,
        coupling,
        level,
        duty,
    } = lw;
    cells.clear();
    shells.clear();
    let stored = &block.state.shells;
    for j in 0..w {
        cells.push(SheathCell::lanes(std::array::from_fn(|l| {
            &block.cells[(s + l) * w + j]
        })));
        for q in j * ns..(j + 1) * ns {
            shells.push(L::from_fn(|l| stored[(s + l) * w * ns + q]));
        }
    }
    consts.clear();
    consts.extend_from_slice(&block.consts[s * w..(s + N) * w]);
    if coupling.as_ref().is_none_or(|c| c.held.len() != w * m) {
        *coupling = Some(Coupling::new(w, m));
    }
    let Some(coupling) = coupling.as_mut() else {
        return;
    };
    level.clear();
    duty.clear();
    for l in 0..N {
        for c in 0..nc {
            level.push(call.drive.level.get(first + s + l, c));
            duty.push(call.drive.duty.get(first + s + l, c));
        }
    }
    let t0 = block.state.time[s];
    let parts = Intervals::new((t0, t0 + call.duration), call.run.method);
    let (mut ambient, mut surface) = (Vec::with_capacity(w), Vec::with_capacity(w));
    for j in 0..w {
        ambient.push(L::from_fn(|l| consts[l * w + j].ambient));
        surface.push(L::from_fn(|l| consts[l * w + j].surface));
    }
    let mut steps = [0u64; N];
    let mut running = [true; N];
    let mut time = t0;
    let mut k = 0;
    while k < parts.n {
        let (t_a, t_b) = parts.get(k);
        let h = t_b - t_a;
        if cancel.load(Ordering::Relaxed) {
            time = t_a;
            break;
        }
        // Step 1 on the lanes.
        let y_all = block.state.y.as_slice();
        for j in 0..w {
            let at = |v: usize| L::from_fn(|l| y_all[(s + l) * n_y + j * wv::N + v]);
            let t_w = at(wv::T);
            let sh = &shells[j * ns..(j + 1) * ns];
            let t_out = if ns > 0 { sh[ns - 1] } else { t_w };
            // Each lane's coefficient as that system computes it alone.
            let outer_h = L::from_fn(|l| {
                outer_coefficient(&call.outer, &block.consts[(s + l) * w + j], t_out.lane(l))
            });
            let (h0, t_eff) = coupling.respond(
                j,
                &cells[j],
                t_w,
                at(wv::E_LOSS),
                sh,
                (ambient[j], surface[j]),
                outer_h,
                h,
            );
            for l in 0..N {
                let c = &mut consts[l * w + j];
                (c.h0, c.h2, c.ambient) = (h0.lane(l), 0.0, t_eff.lane(l));
            }
        }
        if !block.brinson.is_empty() {
            // Step 2: the wires' implicit step in the brinson lane groups.
            let st = &mut block.state;
            let mut ys = st.y.as_mut_slice()[s * n_y..(s + N) * n_y].chunks_exact_mut(n_y);
            let mut ds = st.disc.as_mut_slice()[s * n_d..(s + N) * n_d].chunks_exact_mut(n_d);
            let mut phs = st.phases[s * w..(s + N) * w].chunks_exact_mut(w);
            let group = GroupSystems {
                consts: std::array::from_fn(|l| &consts[l * w..(l + 1) * w]),
                load_scale: std::array::from_fn(|l| block.load_scale[s + l]),
                laws: std::array::from_fn(|l| &block.brinson[(s + l) * w..(s + l + 1) * w]),
                y: std::array::from_fn(|_| ys.next().unwrap()),
                disc: std::array::from_fn(|_| ds.next().unwrap()),
                phases: std::array::from_fn(|_| phs.next().unwrap()),
            };
            let drives: [SysDrive; N] = std::array::from_fn(|l| {
                lane_drive(
                    &level[l * nc..(l + 1) * nc],
                    &duty[l * nc..(l + 1) * nc],
                    t0,
                )
            });
            let res = brinson_lanes::integrate_group(
                &call.shared,
                group,
                &drives,
                (t_a, t_b),
                dt,
                cancel,
                brinson,
            );
            for (l, o) in res.into_iter().enumerate() {
                steps[l] += o.steps;
                if o.status != Status::Ok {
                    // Frozen here, its failed step's heat with the wire's counter.
                    running[l] = false;
                    let out = Outcome {
                        steps: steps[l],
                        ..o
                    };
                    record(block, s + l, out);
                }
            }
        } else {
            // Step 2: the wires' RK4 step in the lane kernel.
            let ys = &mut block.state.y.as_mut_slice()[s * n_y..(s + N) * n_y];
            let ds = &mut block.state.disc.as_mut_slice()[s * n_d..(s + N) * n_d];
            let (mut ys, mut ds) = (ys.chunks_exact_mut(n_y), ds.chunks_exact_mut(n_d));
            let mut sys: [LaneSys; N] = std::array::from_fn(|l| LaneSys {
                consts: &consts[l * w..(l + 1) * w],
                load_scale: block.load_scale[s + l],
                y: ys.next().unwrap(),
                disc: ds.next().unwrap(),
                level: &level[l * nc..(l + 1) * nc],
                duty: &duty[l * nc..(l + 1) * nc],
            });
            let res = lanes::integrate_lanes(&call.shared, &mut sys, t_a, t_b, dt, kernel, cancel);
            for (l, r) in res.into_iter().enumerate() {
                match r {
                    Lane::Done(o) => steps[l] += o.steps,
                    Lane::Left { time, steps: taken } => {
                        // Alone from where it left, with the interval's loss law.
                        let i = s + l;
                        let ctx =
                            system_ctx(call, &consts[l * w..(l + 1) * w], block.load_scale[i]);
                        let sd = lane_drive(
                            &level[l * nc..(l + 1) * nc],
                            &duty[l * nc..(l + 1) * nc],
                            t0,
                        );
                        let st = &mut block.state;
                        let (mut y, mut d) = (st.y.column_mut(i), st.disc.column_mut(i));
                        let job = Job {
                            y: y.as_mut_slice(),
                            disc: d.as_mut_slice(),
                            last_h: &mut st.last_h[i],
                            from: time,
                            to: t_b,
                        };
                        let o = integrate_system(&ctx, job, &sd, &call.run, work);
                        steps[l] += taken + o.steps;
                        if o.status != Status::Ok {
                            // Frozen here, its failed step's heat with the wire's counter.
                            running[l] = false;
                            let out = Outcome {
                                steps: steps[l],
                                ..o
                            };
                            record(block, i, out);
                        }
                    }
                }
            }
        }
        // Step 3 on the lanes, for the systems still running.
        let keep = L::from_fn(|l| if running[l] { 1.0 } else { 0.0 }).gt(L::splat(0.5));
        let y_all = block.state.y.as_mut_slice();
        for j in 0..w {
            let e = |l: usize| (s + l) * n_y + j * wv::N + wv::E_LOSS;
            let now = L::from_fn(|l| y_all[e(l)]);
            let after = coupling.superpose(j, now, &mut shells[j * ns..(j + 1) * ns], keep);
            for l in 0..N {
                y_all[e(l)] = after.lane(l);
            }
        }
        time = t_b;
        k += 1;
        if running.iter().any(|&r| !r) {
            break;
        }
    }
    let stored = &mut block.state.shells;
    for (q, v) in shells.iter().enumerate() {
        for l in 0..N {
            stored[(s + l) * w * ns + q] = v.lane(l);
        }
    }
    let all_running = running.iter().all(|&r| r);
    for l in (0..N).filter(|&l| running[l]) {
        let i = s + l;
        if all_running {
            let out = Outcome {
                status: Status::Ok,
                steps: steps[l],
                rejected: 0,
                time,
            };
            record(block, i, out);
        } else {
            // A neighbour failed: the others finish the call alone from the next interval.
            let own = block.consts[i * w..(i + 1) * w].to_vec();
            let ctx = system_ctx(call, &own, block.load_scale[i]);
            let sd = lane_drive(
                &level[l * nc..(l + 1) * nc],
                &duty[l * nc..(l + 1) * nc],
                t0,
            );
            let at = (parts, k);
            integrate_intervals(
                &ctx,
                &call.run,
                &call.outer,
                block,
                i,
                at,
                &sd,
                steps[l],
                work,
            );
        }
    }
}

/// The context of one system of the call with the wires' constants `consts`.
fn system_ctx<'a>(call: &'a Call, consts: &'a [WireConsts], load_scale: f64) -> SystemCtx<'a> {
    let sh = &call.shared;
    SystemCtx {
        topo: sh.topo,
        consts,
        load: sh.load,
        load_scale,
        silicone_stiffness: sh.silicone_stiffness,
        circuit: sh.circuit,
        kind: sh.kind,
    }
}

/// The cycle-averaged drive of one system of a lane group.
fn lane_drive(level: &[f64], duty: &[f64], t0: f64) -> SysDrive {
    SysDrive {
        level: level.to_vec(),
        duty: duty.to_vec(),
        resolved_period: None,
        t0,
    }
}

impl super::Bank {
    /// The sheath cast around every wire, if any.
    pub fn sheath(&self) -> Option<Sheath> {
        self.sheath.map(|(s, _)| s)
    }
    /// Shells of every wire's sheath (0 without a sheath or for a zero-thickness one).
    pub fn sheath_shells(&self) -> usize {
        self.sheath.map_or(0, |(_, n)| n)
    }
    /// Shell temperatures, C: system-major, then wire, then shell from the wire outwards
    /// (empty without a sheath).
    pub fn sheath_temperature(&self) -> Result<Vec<f64>> {
        let len = self.blocks.iter().map(|b| b.state.shells.len()).sum();
        let mut out = super::readout::room(len, "shell values")?;
        for b in &self.blocks {
            out.extend_from_slice(&b.state.shells);
        }
        Ok(out)
    }
    /// Heat stored in every wire's shells since the start, J, system-major (zero without a
    /// sheath). With [`super::Bank::stored_heat`] it closes the balance
    /// `E_el - E_loss - E_lat = wire stored heat + sheath stored heat`.
    pub fn sheath_stored_heat(&self) -> Result<Vec<f64>> {
        let w = self.topo.wires();
        let mut out = super::readout::room(self.n * w, "wire values")?;
        for b in &self.blocks {
            for k in 0..b.n * w {
                let Some(cell) = b.cells.get(k) else {
                    out.push(0.0);
                    continue;
                };
                let ns = cell.shells();
                let t0 = b.t_init[k];
                let temps = &b.state.shells[k * ns..(k + 1) * ns];
                let q: f64 = cell.capacities()[1..]
                    .iter()
                    .zip(temps)
                    .map(|(c, &t)| c * (t - t0))
                    .sum();
                out.push(q);
            }
        }
        Ok(out)
    }
}
