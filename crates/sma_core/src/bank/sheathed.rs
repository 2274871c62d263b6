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

use super::advance::{record, OuterSurface};
use super::Block;
use crate::bank::spec::BankSpec;
use crate::error::Result;
use crate::integrate::{integrate_system, Job, Method, Outcome, Run, Status, SysDrive, Work};
use crate::params::{WireConsts, P};
use crate::physics::sheath::{Sheath, SheathCell};
use crate::system::SystemCtx;
use crate::topology::wv;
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

/// What the shells' step gives for one wire over one interval, affine in the held temperature.
struct Response {
    /// Heat from the wire into the cell and to the surroundings with the wire held at its
    /// present temperature, J.
    q0: f64,
    a0: f64,
    /// The same per kelvin of held temperature (the unit response), J/K.
    dq: f64,
    da: f64,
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
    let (from, to) = span;
    let n = (((to - from) / coupling_step(run.method)) * (1.0 - 1e-12))
        .ceil()
        .max(1.0) as u64;
    let mut held = vec![0.0; w * m];
    let mut unit = vec![0.0; w * m];
    let mut resp: Vec<Response> = Vec::with_capacity(w);
    let mut e_loss0 = vec![0.0; w];
    let mut out = Outcome {
        status: Status::Ok,
        steps: steps_before,
        rejected: 0,
        time: from,
    };
    for k in 0..n {
        let t_a = from + (to - from) * (k as f64 / n as f64);
        let t_b = if k + 1 == n {
            to
        } else {
            from + (to - from) * ((k + 1) as f64 / n as f64)
        };
        let h = t_b - t_a;
        if run.cancel.load(Ordering::Relaxed) {
            out.time = t_a;
            break;
        }
        resp.clear();
        for j in 0..w {
            let (cell, c) = (&cells[j], &base_consts[j]);
            let t_w = y[j * wv::N + wv::T];
            // The free surface's coefficient at the outermost shell's temperature, held over
            // the interval (the coupling is first order in it already).
            let t_out = if ns > 0 {
                shells[(j + 1) * ns - 1]
            } else {
                t_w
            };
            let outer_h =
                outer
                    .cooling
                    .sheet_coefficient(outer.outer_h, c.length, t_out, c.ambient);
            let hb = &mut held[j * m..(j + 1) * m];
            hb[0] = t_w;
            hb[1..].copy_from_slice(&shells[j * ns..(j + 1) * ns]);
            let ub = &mut unit[j * m..(j + 1) * m];
            ub.fill(0.0);
            ub[0] = 1.0;
            // Both calls are valid by construction (sizes from the cell, h > 0 finite).
            let r0 = cell
                .step_with_wire_held(hb, c.ambient, outer_h, h)
                .unwrap_or_default();
            let r1 = cell
                .step_with_wire_held(ub, 0.0, outer_h, h)
                .unwrap_or_default();
            let (q0, dq) = if ns > 0 {
                (r0.wire_to_sheath, r1.wire_to_sheath)
            } else {
                (r0.to_ambient, r1.to_ambient)
            };
            let cj = &mut consts[j];
            cj.h2 = 0.0;
            if dq > 0.0 {
                cj.h0 = dq / (h * c.surface);
                cj.ambient = t_w - q0 / dq;
            } else {
                cj.h0 = 0.0;
                cj.ambient = t_w;
            }
            resp.push(Response {
                q0,
                a0: r0.to_ambient,
                dq,
                da: r1.to_ambient,
            });
            e_loss0[j] = y[j * wv::N + wv::E_LOSS];
        }
        let ctx = SystemCtx {
            topo: ctx_base.topo,
            consts: &consts,
            load: ctx_base.load,
            load_scale: ctx_base.load_scale,
            silicone_stiffness: ctx_base.silicone_stiffness,
            circuit: ctx_base.circuit,
            kind: ctx_base.kind,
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
        for (j, r) in resp.iter().enumerate() {
            let lost = y[j * wv::N + wv::E_LOSS] - e_loss0[j];
            let x = if r.dq > 0.0 {
                (lost - r.q0) / r.dq
            } else {
                0.0
            };
            let hb = &held[j * m + 1..(j + 1) * m];
            let ub = &unit[j * m + 1..(j + 1) * m];
            for ((s, &b), &u) in shells[j * ns..(j + 1) * ns].iter_mut().zip(hb).zip(ub) {
                *s = b + x * u;
            }
            y[j * wv::N + wv::E_LOSS] = e_loss0[j] + r.a0 + x * r.da;
        }
    }
    record(block, i, out);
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
