//! A chain's balance by one Newton iteration on all its unknowns at once: every wire's
//! temperature and stress, every SDS's contraction and the chain's tension. The nested roots of
//! the parent module (per chain in the tension, per SDS in the contraction, per wire in the
//! temperature, per wire in the stress) need a few evaluations at every level, so a step costs
//! their product; here one evaluation of every wire per iteration, and a few iterations from
//! the warm start. The linear system is solved by elimination: per wire the 2 x 2 of its
//! enthalpy and stress equations gives its stress and temperature as affine in its SDS's
//! contraction, per SDS the force balance gives the contraction as affine in the tension, and
//! the chain's load law closes it.
//!
//! It is used only where it converges as Newton does, quadratically and inside one branch
//! regime, to within the nested roots' own tolerances; otherwise (a wire going slack or taut,
//! a branch starting or stopping in the last iteration, no tension, a blocked or prescribed
//! chain) it gives up and the nested roots, which keep brackets, take the chain from where it
//! was.

use super::{loss, new_plastic, Eval, System, F_TOL, T_TOL, X_TOL};
use crate::load::Load;
use crate::physics::brinson::{BrinsonState, Mechanism, StressEquation, STRESS_TOLERANCE};
use crate::system::{joint_pretension, K_FLOOR};

/// Iterations at most before the nested roots take over.
const MAX_NEWTON: u32 = 12;

/// One wire in the iteration: its trial point, its equations there and their elimination.
#[derive(Debug, Clone, Copy)]
pub(super) struct NewtonWire {
    t: f64,
    sigma: f64,
    slack: bool,
    eq: Option<StressEquation>,
    x: f64,
    eps: f64,
    /// The update as affine in the SDS's contraction: `d sigma = a + b dx`, `dT = c + e dx`.
    a: f64,
    b: f64,
    c: f64,
    e: f64,
}

impl Default for NewtonWire {
    fn default() -> Self {
        NewtonWire {
            t: f64::NAN,
            sigma: 0.0,
            slack: false,
            eq: None,
            x: f64::NAN,
            eps: f64::NAN,
            a: 0.0,
            b: 0.0,
            c: 0.0,
            e: 0.0,
        }
    }
}

/// One SDS in the iteration: its contraction, its force balance's residual `R` (with the wires'
/// updates at `dx = 0`) and its stiffness `K`, so that `dx = -(dF + R)/K`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct NewtonSds {
    x: f64,
    r: f64,
    k: f64,
}

impl System<'_> {
    /// Chain `ch` in balance with its load (on a joint: through its tendon, whose far end the
    /// joint's angle moved by `geo`), by Newton's method: its tension on success, with
    /// `evals`, `x_sds` and `compliance` as the nested roots leave them; `None` where it does
    /// not converge as it should (nothing written).
    pub(super) fn chain_newton(
        &mut self,
        ch: usize,
        phases: &[BrinsonState],
        geo: f64,
    ) -> Option<f64> {
        let ctx = self.ctx;
        let (m, wps) = (ctx.topo.sds_per_chain, ctx.topo.wires_per_sds());
        let scale = ctx.load_scale;
        let k_sil = ctx.silicone_stiffness;
        let fixed = match ctx.load {
            Load::Constant { force } => Some(force * scale),
            Load::Spring { .. } | Load::Tabulated { .. } | Load::Joint(_) => None,
            Load::Blocked | Load::Prescribed { .. } => return None,
        };
        let mut f = fixed.unwrap_or(self.force[ch]);
        if f.is_nan() || f <= F_TOL {
            return None;
        }
        let (s0, w0) = (ch * m, ch * m * wps);
        for k in 0..m {
            self.newton_sds[k] = NewtonSds {
                x: self.x_sds[s0 + k],
                ..Default::default()
            };
        }
        for w in w0..w0 + m * wps {
            let e = &self.evals[w];
            let sigma = if e.eps.is_finite() {
                e.sigma
            } else {
                self.start[w].sigma
            };
            self.newton_wires[w - w0] = NewtonWire {
                t: e.t,
                sigma: sigma.max(0.0),
                slack: sigma <= 0.0,
                ..Default::default()
            };
        }
        let mut u_prev = f64::INFINITY;
        for _ in 0..MAX_NEWTON {
            // Every wire's equations at its trial point, eliminated into its SDS's balance.
            let mut flipped = false;
            let mut moved_branch = false;
            let (mut compliance, mut q, mut x_chain) = (0.0, 0.0, 0.0);
            for k in 0..m {
                let x = self.newton_sds[k].x;
                let (mut pull, mut stiff) = (-k_sil * x, k_sil);
                for w in (s0 + k) * wps..(s0 + k + 1) * wps {
                    let was = self.newton_wires[w - w0].eq.map(|e| e.phases.mechanism);
                    let nw = self.wire_equations(w, x, phases);
                    flipped |= nw.0;
                    moved_branch |= was.is_some_and(|m| Some(m) != nw.1);
                    let tr = &self.newton_wires[w - w0];
                    let area = ctx.consts[w].area;
                    pull += area * (tr.sigma + tr.a);
                    stiff -= area * tr.b;
                }
                if stiff.is_nan() || stiff <= 0.0 || stiff.is_infinite() {
                    return None;
                }
                let sds = &mut self.newton_sds[k];
                sds.r = f - pull;
                sds.k = stiff;
                compliance += 1.0 / stiff;
                q += sds.r / stiff;
                x_chain += x;
            }
            // The chain's tension: fixed, or from its load law.
            let df = match fixed {
                Some(_) => 0.0,
                None => {
                    let (lf, lk) = match ctx.load {
                        Load::Joint(j) => (
                            joint_pretension(j, scale, ch) + j.tendon_stiffness * (x_chain - geo),
                            j.tendon_stiffness,
                        ),
                        law => law.law(x_chain, scale)?,
                    };
                    if lf <= 0.0 {
                        return None;
                    }
                    -(f - lf + lk * q) / (1.0 + lk * compliance)
                }
            };
            // The update and its size against each unknown's tolerance.
            let mut u = (df / F_TOL).abs();
            for k in 0..m {
                let sds = &self.newton_sds[k];
                let dx = -(df + sds.r) / sds.k;
                u = u.max((dx / X_TOL).abs());
                for w in (s0 + k) * wps..(s0 + k + 1) * wps {
                    let tr = &self.newton_wires[w - w0];
                    let (ds, dt) = (tr.a + tr.b * dx, tr.c + tr.e * dx);
                    u = u.max((ds / STRESS_TOLERANCE).abs()).max((dt / T_TOL).abs());
                }
            }
            if !u.is_finite() {
                return None;
            }
            if moved_branch {
                u_prev = f64::INFINITY;
            }
            // The point evaluated is within a hundredth of the tolerances of the root, or
            // within half of them with the update shrinking quadratically.
            let converged = u <= 1e-2 || (u_prev.is_finite() && u <= 0.5 && u <= 1e-2 * u_prev);
            if converged && !flipped {
                self.accept(ch, f, phases);
                return Some(f);
            }
            u_prev = u;
            f += df;
            if fixed.is_none() && f <= F_TOL {
                return None;
            }
            for k in 0..m {
                let dx = -(df + self.newton_sds[k].r) / self.newton_sds[k].k;
                self.newton_sds[k].x += dx;
                for w in (s0 + k) * wps..(s0 + k + 1) * wps {
                    let tr = &mut self.newton_wires[w - w0];
                    tr.t += tr.c + tr.e * dx;
                    tr.sigma += tr.a + tr.b * dx;
                    if !tr.slack && tr.sigma <= 0.0 {
                        // Compression asked for: the wire goes slack.
                        tr.sigma = 0.0;
                        tr.slack = true;
                        u_prev = f64::INFINITY;
                    }
                }
            }
        }
        None
    }

    /// Wire `w` at its trial point and SDS contraction `x`: its stress equation and enthalpy
    /// balance, and their elimination into [`NewtonWire`]'s affine update. Returns whether it
    /// turned taut from slack, and its branch.
    fn wire_equations(
        &mut self,
        w: usize,
        x: f64,
        phases: &[BrinsonState],
    ) -> (bool, Option<Mechanism>) {
        let ctx = self.ctx;
        let w0 = self.newton_offset(w);
        let c = &ctx.consts[w];
        let bw = &self.wires[w];
        let s0 = self.start[w];
        let tr = &mut self.newton_wires[w - w0];
        let eps = (c.length - x) / bw.austenite_length - 1.0 - s0.plastic;
        let eq = bw
            .law
            .stress_equation(&phases[w], eps, tr.t, tr.sigma, s0.unrecoverable);
        let mut flipped = false;
        if tr.slack && eq.residual < 0.0 {
            // Stretched beyond its free length: taut, from zero stress.
            tr.slack = false;
            flipped = true;
        }
        if !tr.slack && tr.sigma == 0.0 && eq.residual >= 0.0 {
            // At zero stress and not stretched to its free length (a slack wire's stress
            // stays 0, so this is its evaluation).
            tr.slack = true;
        }
        let ph = &eq.phases;
        let (cap, lat, half) = (c.heat_capacity, c.latent_energy, self.half);
        let (gv, g_t, g_s) = if s0.held.is_finite() {
            (tr.t - s0.held, 1.0, 0.0)
        } else {
            let (l, dl) = loss(c, tr.t);
            (
                cap * (tr.t - s0.t) - lat * (ph.xi() - s0.xi) - s0.q + half * l,
                cap - lat * (ph.dxi_s_dt + ph.dxi_t_dt) + half * dl,
                -lat * (ph.dxi_s_dsigma + ph.dxi_t_dsigma),
            )
        };
        if tr.slack {
            (tr.a, tr.b, tr.c, tr.e) = (0.0, 0.0, -gv / g_t, 0.0);
        } else {
            let (r, r_s, r_t) = (eq.residual, eq.dr_dsigma, eq.dr_dt);
            let r_x = eq.modulus / bw.austenite_length;
            let det = g_t * r_s - g_s * r_t;
            if det > 0.0 {
                tr.a = (r_t * gv - g_t * r) / det;
                tr.b = -g_t * r_x / det;
                tr.c = (g_s * r - r_s * gv) / det;
                tr.e = g_s * r_x / det;
            } else {
                // Not a stable wire (never at a solution): no update, and no convergence.
                (tr.a, tr.b, tr.c, tr.e) = (f64::NAN, f64::NAN, f64::NAN, f64::NAN);
            }
        }
        tr.eq = Some(eq);
        tr.x = x;
        tr.eps = eps;
        (flipped, Some(eq.phases.mechanism))
    }

    /// The first wire of the chain wire `w` belongs to.
    fn newton_offset(&self, w: usize) -> usize {
        let per_chain = self.ctx.topo.sds_per_chain * self.ctx.topo.wires_per_sds();
        (w / per_chain) * per_chain
    }

    /// Write the converged point of chain `ch` (tension `f`) as the nested roots would:
    /// every wire's evaluation with its tangents, the SDSs' contractions, the compliance.
    #[allow(clippy::needless_range_loop)] // wire w of 5 arrays
    fn accept(&mut self, ch: usize, f: f64, phases: &[BrinsonState]) {
        let ctx = self.ctx;
        let (m, wps) = (ctx.topo.sds_per_chain, ctx.topo.wires_per_sds());
        let (s0, w0) = (ch * m, ch * m * wps);
        let mut compliance = 0.0;
        for k in 0..m {
            let x = self.newton_sds[k].x;
            self.x_sds[s0 + k] = x;
            let mut stiffness = ctx.silicone_stiffness;
            for w in (s0 + k) * wps..(s0 + k + 1) * wps {
                let tr = self.newton_wires[w - w0];
                let Some(eq) = tr.eq else { continue };
                let (c, bw, st0) = (&ctx.consts[w], &self.wires[w], &self.start[w]);
                let ph = eq.phases;
                let (dsigma_deps, dsigma_dt) = if tr.slack {
                    (0.0, 0.0)
                } else {
                    (eq.modulus / eq.dr_dsigma, -eq.dr_dt / eq.dr_dsigma)
                };
                let length = if tr.slack {
                    let free = bw.law.strain(0.0, tr.t, ph.xi_s, ph.xi_t);
                    bw.austenite_length
                        * (1.0 + free + (st0.plastic + new_plastic(c, st0, &phases[w], &ph)))
                } else {
                    c.length - x
                };
                let dxi_dsigma = ph.dxi_s_dsigma + ph.dxi_t_dsigma;
                let dg = if st0.held.is_finite() {
                    f64::INFINITY
                } else {
                    let dxi_dt = ph.dxi_s_dt + ph.dxi_t_dt + dxi_dsigma * dsigma_dt;
                    c.heat_capacity - c.latent_energy * dxi_dt + self.half * loss(c, tr.t).1
                };
                let dt_deps = if dg > 0.0 && dg.is_finite() {
                    c.latent_energy * dxi_dsigma * dsigma_deps / dg
                } else {
                    0.0
                };
                let e = Eval {
                    t: tr.t,
                    sigma: tr.sigma,
                    phases: ph,
                    slack: tr.slack,
                    stiffness: c.area / bw.austenite_length * (dsigma_deps + dsigma_dt * dt_deps),
                    length,
                    x: tr.x,
                    eps: tr.eps,
                    dt_dx: -dt_deps / bw.austenite_length,
                    dsigma_deps,
                    dsigma_dt,
                };
                stiffness += e.stiffness;
                self.evals[w] = e;
            }
            compliance += 1.0 / stiffness.max(K_FLOOR);
        }
        self.compliance[ch] = compliance;
        self.force[ch] = f;
    }
}
