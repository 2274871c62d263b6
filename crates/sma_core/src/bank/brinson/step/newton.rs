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
//!
//! The iteration ([`iterate`]) is written once over [`Real`]: `f64` for one system
//! ([`System::chain_newton`]), or a lane type for the chain of each of `N` systems at once
//! (`super::super::lanes`). A lane converges, or gives up, on its own iteration and then stays
//! where it is while the others go on, so a system gets in a lane the bits it gets alone.

use super::{Eval, System, F_TOL, T_TOL, X_TOL};
use crate::load::Load;
use crate::num::{lane_default, Real};
use crate::physics::brinson::{
    BrinsonState, LawOf, PhasesOf, StateOf, StressEquationOf, STRESS_TOLERANCE,
};
use crate::system::{joint_pretension, SystemCtx, K_FLOOR};

/// Iterations at most before the nested roots take over.
const MAX_NEWTON: u32 = 12;

/// What the iteration reads of one wire that a call does not change: its law and constants.
#[derive(Debug, Clone, Copy)]
pub(in crate::bank::brinson) struct WireIn<R> {
    pub law: LawOf<R>,
    pub length: R,
    pub austenite_length: R,
    pub area: R,
    pub heat_capacity: R,
    pub latent_energy: R,
    pub h0: R,
    pub h2: R,
    pub surface: R,
    pub ambient: R,
    pub eps_r: R,
}

impl<R: Real> WireIn<R> {
    /// Lane `l` of `ins(l)`.
    #[inline(always)]
    pub(in crate::bank::brinson) fn gather(ins: impl Fn(usize) -> WireIn<f64>) -> Self {
        macro_rules! field {
            ($f:ident) => {
                R::from_fn(
                    #[inline(always)]
                    |l| ins(l).$f,
                )
            };
        }
        WireIn {
            law: LawOf::gather(
                #[inline(always)]
                |l| ins(l).law,
            ),
            length: field!(length),
            austenite_length: field!(austenite_length),
            area: field!(area),
            heat_capacity: field!(heat_capacity),
            latent_energy: field!(latent_energy),
            h0: field!(h0),
            h2: field!(h2),
            surface: field!(surface),
            ambient: field!(ambient),
            eps_r: field!(eps_r),
        }
    }
}

/// What the iteration reads of one wire at a step: its phase state, the step's start and the
/// iteration's start.
#[derive(Debug, Clone, Copy)]
pub(in crate::bank::brinson) struct StepIn<R> {
    pub state: StateOf<R>,
    /// The step's start: temperature, martensite fraction, heat without the end's loss,
    /// prescribed end temperature (NaN: from the heat balance), unrecoverable strain and share.
    pub t0: R,
    pub xi0: R,
    pub q: R,
    pub held: R,
    pub plastic: R,
    pub unrecoverable: R,
    /// The iteration's start: temperature and stress.
    pub t: R,
    pub sigma: R,
}

impl<R: Real> StepIn<R> {
    /// Lane `l` of `ins(l)`.
    #[inline(always)]
    pub(in crate::bank::brinson) fn gather(ins: impl Fn(usize) -> StepIn<f64>) -> Self {
        macro_rules! field {
            ($f:ident) => {
                R::from_fn(
                    #[inline(always)]
                    |l| ins(l).$f,
                )
            };
        }
        StepIn {
            state: StateOf::gather(
                #[inline(always)]
                |l| ins(l).state,
            ),
            t0: field!(t0),
            xi0: field!(xi0),
            q: field!(q),
            held: field!(held),
            plastic: field!(plastic),
            unrecoverable: field!(unrecoverable),
            t: field!(t),
            sigma: field!(sigma),
        }
    }
}

/// What the iteration reads of one chain beyond its wires.
#[derive(Debug, Clone, Copy)]
pub(in crate::bank::brinson) struct ChainIn<R> {
    /// The tension to start from (a constant load's: the tension).
    pub force: R,
    /// The load's scale per system.
    pub load_scale: R,
    /// On a joint, how far the joint's angle moved the tendon's far end, m.
    pub geo: R,
    /// Half the step, s (the weight of the end point's loss).
    pub half: R,
    /// The chain's index (for a joint's pretension).
    pub chain: usize,
}

impl<R: Real> ChainIn<R> {
    /// Lane `l` of `ins[l]` (every lane the same chain).
    #[inline(always)]
    pub(in crate::bank::brinson) fn gather(ins: &[ChainIn<f64>]) -> Self {
        ChainIn {
            force: R::from_fn(
                #[inline(always)]
                |l| ins[l].force,
            ),
            load_scale: R::from_fn(
                #[inline(always)]
                |l| ins[l].load_scale,
            ),
            geo: R::from_fn(
                #[inline(always)]
                |l| ins[l].geo,
            ),
            half: R::from_fn(
                #[inline(always)]
                |l| ins[l].half,
            ),
            chain: ins[0].chain,
        }
    }
}

impl ChainIn<f64> {
    /// Whether the chain has the tension [`iterate`] starts from (without, it does not try).
    #[inline]
    pub(in crate::bank::brinson) fn tense(&self) -> bool {
        self.force > F_TOL
    }
}

/// One wire in the iteration.
#[derive(Debug, Clone, Copy)]
pub(in crate::bank::brinson) struct WireIter<R> {
    t: R,
    sigma: R,
    /// 1 where slack, 0 where taut.
    slack: R,
    eq: StressEquationOf<R>,
    x: R,
    eps: R,
    /// The update as affine in the SDS's contraction: `d sigma = a + b dx`, `dT = c + e dx`.
    a: R,
    b: R,
    c: R,
    e: R,
}

/// One SDS in the iteration: its contraction, its force balance's residual `R` (with the wires'
/// updates at `dx = 0`) and its stiffness `K`, so that `dx = -(dF + R)/K`.
#[derive(Debug, Clone, Copy)]
pub(in crate::bank::brinson) struct SdsIter<R> {
    pub x: R,
    r: R,
    k: R,
}

/// A converged wire as the nested roots leave it ([`Eval`]), one wire per lane.
#[derive(Debug, Clone, Copy)]
pub(in crate::bank::brinson) struct EvalOf<R> {
    t: R,
    sigma: R,
    phases: PhasesOf<R>,
    /// 1 where slack.
    slack: R,
    stiffness: R,
    length: R,
    x: R,
    eps: R,
    dt_dx: R,
    dsigma_deps: R,
    dsigma_dt: R,
}

impl<R: Real> EvalOf<R> {
    /// Lane `l`.
    #[inline(always)]
    fn lane(&self, l: usize) -> Eval {
        Eval {
            t: self.t.lane(l),
            sigma: self.sigma.lane(l),
            phases: self.phases.lane(l),
            slack: self.slack.lane(l) > 0.5,
            stiffness: self.stiffness.lane(l),
            length: self.length.lane(l),
            x: self.x.lane(l),
            eps: self.eps.lane(l),
            dt_dx: self.dt_dx.lane(l),
            dsigma_deps: self.dsigma_deps.lane(l),
            dsigma_dt: self.dsigma_dt.lane(l),
        }
    }
}

/// Work of the iteration on one chain: its wires and SDSs, and the converged point.
pub(in crate::bank::brinson) struct ChainIter<R> {
    wires: Vec<WireIter<R>>,
    sds: Vec<SdsIter<R>>,
    /// The converged point: every wire's evaluation and the chain's compliance `-dX/dF`, m/N.
    pub evals: Vec<EvalOf<R>>,
    pub compliance: R,
}

impl<R: Real> ChainIter<R> {
    // Inlined into the dispatched kernels: it builds lane values.
    #[inline(always)]
    pub(in crate::bank::brinson) fn new(sds: usize, wires_per_sds: usize) -> Self {
        ChainIter {
            wires: vec![WireIter::default(); sds * wires_per_sds],
            sds: vec![SdsIter::default(); sds],
            evals: vec![EvalOf::default(); sds * wires_per_sds],
            compliance: R::splat(0.0),
        }
    }

    /// SDS `k`'s contraction at the converged point, m.
    #[inline(always)]
    pub(in crate::bank::brinson) fn contraction(&self, k: usize) -> R {
        self.sds[k].x
    }
}

/// The chain's load as the iteration needs it.
#[derive(Debug, Clone, Copy)]
pub(in crate::bank::brinson) enum ChainLoad<'a> {
    /// A constant tension (the lanes' own, [`ChainIn::force`]).
    Fixed,
    /// A load law of the chain's contraction ([`Load::law_of`], or a joint's tendon).
    Law(&'a Load),
}

impl<'a> ChainLoad<'a> {
    /// The load's kind for the iteration, or `None` where it does not apply (a blocked or
    /// prescribed chain: the nested roots).
    pub(in crate::bank::brinson) fn of(load: &'a Load) -> Option<Self> {
        match load {
            Load::Constant { .. } => Some(ChainLoad::Fixed),
            Load::Spring { .. } | Load::Tabulated { .. } | Load::Joint(_) => {
                Some(ChainLoad::Law(load))
            }
            Load::Blocked | Load::Prescribed { .. } => None,
        }
    }
}

#[inline(always)]
fn abs<R: Real>(x: R) -> R {
    x.max(-x)
}

/// The balance of one chain of each lane by Newton's method, from its `m * wps` wires
/// (SDS-major: `wires` and `steps`) and `x0` (its SDSs' contractions), on the lanes of
/// `active`: the lanes that converged and their tension, with the converged point in
/// `work.evals` and `work.compliance` (as [`accept`] writes it). The lanes that did not
/// converge, and those not active, are left out of the returned mask.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(in crate::bank::brinson) fn iterate<R: Real>(
    wires: &[WireIn<R>],
    steps: &[StepIn<R>],
    x0: &[R],
    chain: &ChainIn<R>,
    load: ChainLoad,
    silicone_stiffness: f64,
    wires_per_sds: usize,
    active: R::Mask,
    work: &mut ChainIter<R>,
) -> (R::Mask, R) {
    let (zero, one, inf) = (R::splat(0.0), R::splat(1.0), R::splat(f64::INFINITY));
    let k_sil = R::splat(silicone_stiffness);
    let f_tol = R::splat(F_TOL);
    let fixed = matches!(load, ChainLoad::Fixed);
    let mut f = chain.force;
    // No tension (or none known): the nested roots.
    let mut active = R::and(active, f.gt(f_tol));
    let mut converged = R::mask(false);
    for (s, &x) in work.sds.iter_mut().zip(x0) {
        *s = SdsIter {
            x,
            r: zero,
            k: zero,
        };
    }
    for (tr, st) in work.wires.iter_mut().zip(steps) {
        let sigma = st.sigma;
        *tr = WireIter {
            t: st.t,
            sigma: sigma.max(zero),
            slack: R::select(zero.ge(sigma), one, zero),
            ..Default::default()
        };
    }
    let mut u_prev = inf;
    for iteration in 0..MAX_NEWTON {
        if !R::any(active) {
            break;
        }
        // Every wire's equations at its trial point, eliminated into its SDS's balance.
        let mut flipped = R::mask(false);
        let mut moved_branch = R::mask(false);
        let (mut compliance, mut q, mut x_chain) = (zero, zero, zero);
        for (k, sds) in work.sds.iter_mut().enumerate() {
            let x = sds.x;
            let (mut pull, mut stiff) = (-k_sil * x, k_sil);
            let span = k * wires_per_sds..(k + 1) * wires_per_sds;
            let ins = wires[span.clone()].iter().zip(&steps[span.clone()]);
            for (tr, (w, st)) in work.wires[span].iter_mut().zip(ins) {
                let was = tr.eq.phases.mechanism;
                let to_taut = wire_equations(tr, w, st, x, chain.half);
                flipped = R::or(flipped, to_taut);
                let now = tr.eq.phases.mechanism;
                if iteration > 0 {
                    moved_branch = R::or(moved_branch, R::or(was.gt(now), was.lt(now)));
                }
                pull += w.area * (tr.sigma + tr.a);
                stiff = stiff - w.area * tr.b;
            }
            // Not a stiffness a balance can rest on (never at a solution).
            active = R::and(active, R::and(stiff.gt(zero), stiff.lt(inf)));
            sds.r = f - pull;
            sds.k = stiff;
            compliance += one / stiff;
            q += sds.r / stiff;
            x_chain += x;
        }
        // The chain's tension: fixed, or from its load law.
        let df = match load {
            ChainLoad::Fixed => zero,
            ChainLoad::Law(law) => {
                let (lf, lk) = match law {
                    Load::Joint(j) => (
                        R::from_fn(
                            #[inline(always)]
                            |l| joint_pretension(j, chain.load_scale.lane(l), chain.chain),
                        ) + R::splat(j.tendon_stiffness) * (x_chain - chain.geo),
                        R::splat(j.tendon_stiffness),
                    ),
                    law => law
                        .law_of(x_chain, chain.load_scale)
                        .unwrap_or((R::splat(f64::NAN), zero)),
                };
                // A slack load: the nested roots.
                active = R::and(active, lf.gt(zero));
                -(f - lf + lk * q) / (one + lk * compliance)
            }
        };
        // The update and its size against each unknown's tolerance.
        let mut u = abs(df / f_tol);
        for (k, sds) in work.sds.iter().enumerate() {
            let dx = -(df + sds.r) / sds.k;
            u = u.max(abs(dx / R::splat(X_TOL)));
            for tr in &work.wires[k * wires_per_sds..(k + 1) * wires_per_sds] {
                let (ds, dt) = (tr.a + tr.b * dx, tr.c + tr.e * dx);
                u = u
                    .max(abs(ds / R::splat(STRESS_TOLERANCE)))
                    .max(abs(dt / R::splat(T_TOL)));
            }
        }
        active = R::and(active, u.lt(inf));
        u_prev = R::select(moved_branch, inf, u_prev);
        // The point evaluated is within a hundredth of the tolerances of the root, or
        // within half of them with the update shrinking quadratically.
        let quadratic = R::and(
            u_prev.lt(inf),
            R::and(R::splat(0.5).ge(u), (R::splat(1e-2) * u_prev).ge(u)),
        );
        let close = R::or(R::splat(1e-2).ge(u), quadratic);
        let done = R::and(active, R::and(close, R::not(flipped)));
        converged = R::or(converged, done);
        active = R::and(active, R::not(done));
        if !R::any(active) {
            break;
        }
        u_prev = R::select(active, u, u_prev);
        f = R::select(active, f + df, f);
        if !fixed {
            active = R::and(active, f.gt(f_tol));
        }
        for (k, sds) in work.sds.iter_mut().enumerate() {
            let dx = -(df + sds.r) / sds.k;
            sds.x = R::select(active, sds.x + dx, sds.x);
            for tr in &mut work.wires[k * wires_per_sds..(k + 1) * wires_per_sds] {
                tr.t = R::select(active, tr.t + (tr.c + tr.e * dx), tr.t);
                let sigma = R::select(active, tr.sigma + (tr.a + tr.b * dx), tr.sigma);
                // Compression asked for: the wire goes slack.
                let to_slack = R::and(active, R::and(one.gt(tr.slack), zero.ge(sigma)));
                tr.sigma = R::select(to_slack, zero, sigma);
                tr.slack = R::select(to_slack, one, tr.slack);
                u_prev = R::select(to_slack, inf, u_prev);
            }
        }
    }
    // A lane stays where it converged while the others go on (its wires' equations evaluated
    // again at the same point give the same bits), so the point is written once, here.
    if R::any(converged) {
        accept(
            wires,
            steps,
            chain.half,
            silicone_stiffness,
            wires_per_sds,
            work,
        );
    }
    (converged, f)
}

/// Write the converged point of the iteration into `work.evals` and `work.compliance` as the
/// nested roots leave it: every wire's evaluation with its tangents, the chain's compliance.
#[inline(always)]
fn accept<R: Real>(
    wires: &[WireIn<R>],
    steps: &[StepIn<R>],
    half: R,
    silicone_stiffness: f64,
    wires_per_sds: usize,
    work: &mut ChainIter<R>,
) {
    let (zero, one, inf) = (R::splat(0.0), R::splat(1.0), R::splat(f64::INFINITY));
    let mut compliance = zero;
    for (k, sds) in work.sds.iter().enumerate() {
        let x = sds.x;
        let mut stiffness = R::splat(silicone_stiffness);
        for i in k * wires_per_sds..(k + 1) * wires_per_sds {
            let (tr, w, st) = (&work.wires[i], &wires[i], &steps[i]);
            let (eq, ph) = (&tr.eq, &tr.eq.phases);
            let slack = tr.slack.gt(R::splat(0.5));
            let dsigma_deps = R::select(slack, zero, eq.modulus / eq.dr_dsigma);
            let dsigma_dt = R::select(slack, zero, -eq.dr_dt / eq.dr_dsigma);
            let length = R::choose(
                slack,
                #[inline(always)]
                || {
                    let free = w.law.free_strain(tr.t, ph.xi_s, ph.xi_t);
                    let recovered = (st.state.xi_s - ph.xi_s).max(zero);
                    let plastic = w.eps_r * st.unrecoverable * recovered;
                    w.austenite_length * (one + free + (st.plastic + plastic))
                },
                #[inline(always)]
                || w.length - x,
            );
            let dxi_dsigma = ph.dxi_s_dsigma + ph.dxi_t_dsigma;
            let held = st.held.lt(inf);
            let dg = R::choose(
                held,
                #[inline(always)]
                || inf,
                #[inline(always)]
                || {
                    let dxi_dt = ph.dxi_s_dt + ph.dxi_t_dt + dxi_dsigma * dsigma_dt;
                    w.heat_capacity - w.latent_energy * dxi_dt + half * loss(w, tr.t).1
                },
            );
            let dt_deps = R::select(
                R::and(dg.gt(zero), dg.lt(inf)),
                w.latent_energy * dxi_dsigma * dsigma_deps / dg,
                zero,
            );
            let e = EvalOf {
                t: tr.t,
                sigma: tr.sigma,
                phases: *ph,
                slack: tr.slack,
                stiffness: w.area / w.austenite_length * (dsigma_deps + dsigma_dt * dt_deps),
                length,
                x: tr.x,
                eps: tr.eps,
                dt_dx: -dt_deps / w.austenite_length,
                dsigma_deps,
                dsigma_dt,
            };
            stiffness += e.stiffness;
            work.evals[i] = e;
        }
        compliance += one / stiffness.max(R::splat(K_FLOOR));
    }
    work.compliance = compliance;
}

/// One wire at its trial point and its SDS's contraction `x`: its stress equation and enthalpy
/// balance, and their elimination into [`WireIter`]'s affine update. Returns where it turned
/// taut from slack.
#[inline(always)]
fn wire_equations<R: Real>(
    tr: &mut WireIter<R>,
    w: &WireIn<R>,
    st: &StepIn<R>,
    x: R,
    half: R,
) -> R::Mask {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let nan = R::splat(f64::NAN);
    let eps = (w.length - x) / w.austenite_length - one - st.plastic;
    let eq = w
        .law
        .stress_equation(&st.state, eps, tr.t, tr.sigma, st.unrecoverable);
    let slack = tr.slack.gt(R::splat(0.5));
    // Stretched beyond its free length: taut, from zero stress.
    let to_taut = R::and(slack, eq.residual.lt(zero));
    let slack = R::and(slack, R::not(to_taut));
    // At zero stress and not stretched to its free length (a slack wire's stress stays 0, so
    // this is its evaluation).
    let at_rest = R::and(R::not(tr.sigma.gt(zero)), eq.residual.ge(zero));
    let slack = R::or(slack, at_rest);
    tr.slack = R::select(slack, one, zero);
    let ph = &eq.phases;
    let held = st.held.lt(R::splat(f64::INFINITY));
    let (gv, g_t, g_s) = R::choose3(
        held,
        #[inline(always)]
        || (tr.t - st.held, one, zero),
        #[inline(always)]
        || {
            let (l, dl) = loss(w, tr.t);
            (
                w.heat_capacity * (tr.t - st.t0) - w.latent_energy * (ph.xi() - st.xi0) - st.q
                    + half * l,
                w.heat_capacity - w.latent_energy * (ph.dxi_s_dt + ph.dxi_t_dt) + half * dl,
                -w.latent_energy * (ph.dxi_s_dsigma + ph.dxi_t_dsigma),
            )
        },
    );
    let (r, r_s, r_t) = (eq.residual, eq.dr_dsigma, eq.dr_dt);
    let r_x = eq.modulus / w.austenite_length;
    let det = g_t * r_s - g_s * r_t;
    // Not a stable wire where `det <= 0` (never at a solution): no update, and no convergence.
    let stable = det.gt(zero);
    let (a, b, c, e) = (
        (r_t * gv - g_t * r) / det,
        -g_t * r_x / det,
        (g_s * r - r_s * gv) / det,
        g_s * r_x / det,
    );
    tr.a = R::select(slack, zero, R::select(stable, a, nan));
    tr.b = R::select(slack, zero, R::select(stable, b, nan));
    tr.c = R::select(slack, -gv / g_t, R::select(stable, c, nan));
    tr.e = R::select(slack, zero, R::select(stable, e, nan));
    tr.eq = eq;
    tr.x = x;
    tr.eps = eps;
    to_taut
}

/// Heat loss `h(T) S (T - T_0)` and its slope in `T` (the parent module's `loss`).
#[inline(always)]
fn loss<R: Real>(w: &WireIn<R>, t: R) -> (R, R) {
    let h = w.h0 + w.h2 * t * t;
    let dt = t - w.ambient;
    (
        h * w.surface * dt,
        (h + R::splat(2.0) * w.h2 * t * dt) * w.surface,
    )
}

impl<'a> System<'a> {
    /// The system's surroundings.
    pub(in crate::bank::brinson) fn ctx(&self) -> &'a SystemCtx<'a> {
        self.ctx
    }

    /// What [`iterate`] reads of wire `w` that a call does not change.
    pub(in crate::bank::brinson) fn newton_wire(&self, w: usize) -> WireIn<f64> {
        let c = &self.ctx.consts[w];
        let bw = &self.wires[w];
        WireIn {
            law: *bw.law.kernel(),
            length: c.length,
            austenite_length: bw.austenite_length,
            area: c.area,
            heat_capacity: c.heat_capacity,
            latent_energy: c.latent_energy,
            h0: c.h0,
            h2: c.h2,
            surface: c.surface,
            ambient: c.ambient,
            eps_r: c.eps_r,
        }
    }

    /// What [`iterate`] reads of wire `w` (phase state `phases[w]`) at this step, starting
    /// from its last evaluation (or, before the step's first, its stress at the start).
    #[inline]
    pub(in crate::bank::brinson) fn newton_step(
        &self,
        w: usize,
        phases: &[BrinsonState],
    ) -> StepIn<f64> {
        let (s0, e) = (&self.start[w], &self.evals[w]);
        StepIn {
            state: StateOf::of(&phases[w]),
            t0: s0.t,
            xi0: s0.xi,
            q: s0.q,
            held: s0.held,
            plastic: s0.plastic,
            unrecoverable: s0.unrecoverable,
            t: e.t,
            sigma: if e.eps.is_finite() { e.sigma } else { s0.sigma },
        }
    }

    /// What [`iterate`] reads of chain `ch` beyond its wires (on a joint, `geo`: how far the
    /// joint's angle moved the tendon's far end).
    pub(in crate::bank::brinson) fn newton_chain(&self, ch: usize, geo: f64) -> ChainIn<f64> {
        let ctx = self.ctx;
        ChainIn {
            force: match ctx.load {
                Load::Constant { force } => force * ctx.load_scale,
                _ => self.force[ch],
            },
            load_scale: ctx.load_scale,
            geo,
            half: self.half,
            chain: ch,
        }
    }

    /// SDS `s`'s contraction as it stands, m.
    pub(in crate::bank::brinson) fn contraction(&self, s: usize) -> f64 {
        self.x_sds[s]
    }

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
        let load = ChainLoad::of(ctx.load)?;
        let (m, wps) = (ctx.topo.sds_per_chain, ctx.topo.wires_per_sds());
        let w0 = ch * m * wps;
        for i in 0..m * wps {
            self.newton_wires[i] = self.newton_wire(w0 + i);
            self.newton_steps[i] = self.newton_step(w0 + i, phases);
        }
        let chain = self.newton_chain(ch, geo);
        let x0 = &self.x_sds[ch * m..(ch + 1) * m];
        let (converged, f) = iterate(
            &self.newton_wires,
            &self.newton_steps,
            x0,
            &chain,
            load,
            ctx.silicone_stiffness,
            wps,
            true,
            &mut self.newton,
        );
        if !converged {
            return None;
        }
        let work = std::mem::replace(&mut self.newton, ChainIter::new(0, 0));
        self.store_converged(ch, f, &work, 0);
        self.newton = work;
        Some(f)
    }

    /// Store lane `l` of `work`, converged on chain `ch` with tension `f`: every wire's
    /// evaluation, the SDSs' contractions, the chain's compliance and tension.
    #[inline(always)]
    pub(in crate::bank::brinson) fn store_converged<R: Real>(
        &mut self,
        ch: usize,
        f: f64,
        work: &ChainIter<R>,
        l: usize,
    ) {
        let (m, wps) = (self.ctx.topo.sds_per_chain, self.ctx.topo.wires_per_sds());
        let w0 = ch * m * wps;
        for (i, e) in work.evals.iter().enumerate() {
            self.evals[w0 + i] = e.lane(l);
        }
        for k in 0..m {
            self.x_sds[ch * m + k] = work.contraction(k).lane(l);
        }
        self.compliance[ch] = work.compliance.lane(l);
        self.force[ch] = f;
    }
}

lane_default!(WireIn {
    law,
    length,
    austenite_length,
    area,
    heat_capacity,
    latent_energy,
    h0,
    h2,
    surface,
    ambient,
    eps_r
});
lane_default!(StepIn {
    state,
    t0,
    xi0,
    q,
    held,
    plastic,
    unrecoverable,
    t,
    sigma
});
lane_default!(WireIter {
    t,
    sigma,
    slack,
    eq,
    x,
    eps,
    a,
    b,
    c,
    e
});
lane_default!(SdsIter { x, r, k });
lane_default!(EvalOf {
    t,
    sigma,
    phases,
    slack,
    stiffness,
    length,
    x,
    eps,
    dt_dx,
    dsigma_deps,
    dsigma_dt
});
