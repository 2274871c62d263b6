//! One implicit step of a brinson system (see the parent module): per wire the enthalpy balance
//! at its strain, per SDS the force balance in its contraction, per chain the balance with its
//! load, each a monotone root (or, where it converges, all of them at once: `newton`); then the
//! state written and the phases committed.

pub(super) mod newton;

use super::BrinsonWire;
use crate::integrate::SysDrive;
use crate::load::{interp_hold, Joint, Load};
use crate::params::WireConsts;
use crate::physics::brinson::{BrinsonState, Mechanism, Phases};
use crate::system::{joint_pretension, thermal, Scratch, StepDrive, SystemCtx, K_FLOOR};
use crate::topology::{wd, wv};

/// Tolerance of a wire's temperature in the enthalpy solve, K.
const T_TOL: f64 = 1e-10;
/// Tolerance of an SDS's contraction, m (a strain of about 1e-12 on an 80 mm wire).
const X_TOL: f64 = 1e-13;
/// Tolerance of a chain's tension, N.
const F_TOL: f64 = 1e-10;
/// Tolerance of the joint's rate at a step's end, rad/s (its angle then to `h/2` of that), and of
/// its angle in a static balance, rad (0.01 nm of tendon travel on a 10 mm arm).
const OMEGA_TOL: f64 = 1e-12;
const THETA_TOL: f64 = 1e-12;
/// Iterations of one root at most (Newton in a bracket converges in a few; bisection on a
/// bracket of any float64 width in about 2100, never reached with the expanding start).
const MAX_ROOT_ITER: u32 = 300;

/// Start-of-step values of one wire.
#[derive(Debug, Clone, Copy, Default)]
struct Start {
    /// Temperature, C.
    t: f64,
    /// Martensite fraction.
    xi: f64,
    /// Heat of the step without the end point's loss, J.
    q: f64,
    /// Prescribed temperature at the step's end, C (NaN: from the heat balance).
    held: f64,
    /// Stress, Pa.
    sigma: f64,
    /// Unrecoverable strain, from `L_A`.
    plastic: f64,
    /// Share of the transformation strain recovered in the step that stays unrecoverable, at
    /// the step's start stress (as the rate form's `g`; docs/model.md, Bearing capacity).
    unrecoverable: f64,
}

/// A wire evaluated at a trial contraction of its SDS.
#[derive(Debug, Clone, Copy)]
struct Eval {
    t: f64,
    sigma: f64,
    phases: Phases,
    slack: bool,
    /// `A/L_A d sigma/d eps` along the wire's solution (with its temperature's response to
    /// the strain through the latent heat): the wire's share of its SDS's stiffness, N/m.
    stiffness: f64,
    /// Present length, m (taut: the SDS's; slack: its stress-free length).
    length: f64,
    /// The SDS's contraction and the wire's strain (from `L_A`) of the evaluation, m and 1.
    x: f64,
    eps: f64,
    /// `dT/dx` along the solution, K/m, and the stress's `d sigma/d eps` and `d sigma/dT` at
    /// fixed temperature and strain, Pa and Pa/K: the next evaluation's predictors.
    dt_dx: f64,
    dsigma_deps: f64,
    dsigma_dt: f64,
}

/// One system's step: its constants, laws and work arrays.
pub(super) struct System<'a> {
    ctx: &'a SystemCtx<'a>,
    wires: &'a [BrinsonWire],
    start: Vec<Start>,
    evals: Vec<Eval>,
    x_sds: Vec<f64>,
    force: Vec<f64>,
    /// Compliance `-dX/dF` of every chain at its last evaluation, m/N.
    compliance: Vec<f64>,
    /// The joint at the step's start (angle, rate, torque) and at its end (angle, rate).
    joint_start: [f64; 3],
    joint_end: [f64; 2],
    p0: Vec<f64>,
    l0: Vec<f64>,
    p1: Vec<f64>,
    trial: Vec<f64>,
    sc: Scratch,
    /// Half the step in progress, s (the weight of the end point's loss).
    half: f64,
    /// Work of [`System::chain_newton`] on one chain: its wires' inputs and the iteration.
    newton_wires: Vec<newton::WireIn<f64>>,
    newton_steps: Vec<newton::StepIn<f64>>,
    newton: newton::ChainIter<f64>,
}

impl<'a> System<'a> {
    pub(super) fn new(ctx: &'a SystemCtx<'a>, wires: &'a [BrinsonWire]) -> Self {
        let topo = &ctx.topo;
        let nw = topo.wires();
        let none = Phases {
            xi_s: 0.0,
            xi_t: 0.0,
            mechanism: Mechanism::None,
            dxi_s_dsigma: 0.0,
            dxi_t_dsigma: 0.0,
            dxi_s_dt: 0.0,
            dxi_t_dt: 0.0,
        };
        System {
            ctx,
            wires,
            start: vec![Start::default(); nw],
            evals: vec![
                Eval {
                    t: 0.0,
                    sigma: 0.0,
                    phases: none,
                    slack: false,
                    stiffness: 0.0,
                    length: 0.0,
                    x: f64::NAN,
                    eps: f64::NAN,
                    dt_dx: 0.0,
                    dsigma_deps: 0.0,
                    dsigma_dt: 0.0,
                };
                nw
            ],
            x_sds: vec![0.0; topo.sds()],
            force: vec![0.0; topo.chains],
            compliance: vec![0.0; topo.chains],
            joint_start: [0.0; 3],
            joint_end: [0.0; 2],
            p0: vec![0.0; nw],
            l0: vec![0.0; nw],
            p1: vec![0.0; nw],
            trial: vec![0.0; topo.n_state()],
            sc: Scratch::new(topo),
            half: 0.0,
            newton_wires: vec![Default::default(); topo.sds_per_chain * topo.wires_per_sds()],
            newton_steps: vec![Default::default(); topo.sds_per_chain * topo.wires_per_sds()],
            newton: newton::ChainIter::new(topo.sds_per_chain, topo.wires_per_sds()),
        }
    }

    /// One step over `span`; writes the state only if the step is finite (returns false
    /// otherwise, leaving `y`, `disc` and `phases` as they were).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step(
        &mut self,
        y: &mut [f64],
        disc: &mut [f64],
        phases: &mut [BrinsonState],
        drive: &SysDrive,
        factor: &[f64],
        held: Option<&[f64]>,
        span: (f64, f64),
    ) -> bool {
        self.begin(y, drive, factor, held, span);
        for pass in 0..2 {
            self.heat_of_pass();
            if !self.balance(span.1, phases, pass) {
                return false;
            }
            if pass == 0 && self.end_power_unchanged(drive, factor) {
                // The end's power is the start's (no current): the first pass was the step.
                break;
            }
        }
        self.finish(y, disc, phases)
    }

    /// The step's start from state `y`: the wires' start values, Joule power and loss, the
    /// SDSs, chains and joint as they stand.
    #[allow(clippy::needless_range_loop)] // wire w of 4 arrays
    pub(super) fn begin(
        &mut self,
        y: &[f64],
        drive: &SysDrive,
        factor: &[f64],
        held: Option<&[f64]>,
        span: (f64, f64),
    ) {
        let ctx = self.ctx;
        let topo = ctx.topo;
        let (so, co) = (topo.sds_offset(), topo.chain_offset());
        self.half = 0.5 * (span.1 - span.0);
        let sd = StepDrive {
            level: &drive.level,
            factor,
            load_rate: 0.0,
            front_tolerance: 0.0,
        };
        thermal(ctx, y, &sd, &mut self.sc);
        for w in 0..topo.wires() {
            self.p0[w] = self.sc.w[w].power;
            self.l0[w] = self.sc.w[w].loss;
            self.p1[w] = self.p0[w];
            let yw = &y[w * wv::N..(w + 1) * wv::N];
            self.start[w] = Start {
                t: yw[wv::T],
                xi: yw[wv::XI],
                q: 0.0,
                held: held.map_or(f64::NAN, |h| h[w]),
                sigma: yw[wv::SIG],
                plastic: yw[wv::EPS_P],
                unrecoverable: unrecoverable_share(&ctx.consts[w], yw[wv::SIG]),
            };
            self.evals[w].t = yw[wv::T];
        }
        self.x_sds.copy_from_slice(&y[so..so + topo.sds()]);
        self.force.copy_from_slice(&y[co..co + topo.chains]);
        self.trial.copy_from_slice(y);
        let jo = topo.joint_offset();
        if let Load::Joint(j) = ctx.load {
            let (theta, omega) = (y[jo], y[jo + 1]);
            let tau = joint_torque(j, ctx.load_scale, &self.force, theta, omega);
            self.joint_start = [theta, omega, tau];
        }
    }

    /// Every wire's heat of the step without its end point's loss, from the powers at both
    /// ends as they stand.
    pub(super) fn heat_of_pass(&mut self) {
        let hh = self.half;
        for w in 0..self.start.len() {
            self.start[w].q = hh * (self.p0[w] + self.p1[w] - self.l0[w]);
        }
    }

    /// Every chain (or the joint) in balance at the step's end `t`; false if not finite.
    pub(super) fn balance(&mut self, t: f64, phases: &[BrinsonState], pass: usize) -> bool {
        if let Load::Joint(j) = self.ctx.load {
            return self.joint(j, t, phases, pass);
        }
        (0..self.ctx.topo.chains).all(|ch| self.chain(ch, t, phases, 0.0))
    }

    /// The Joule power at the step's end from the balance just found, into `p1`: whether it is
    /// the start's (no current), so that the pass was the step.
    pub(super) fn end_power_unchanged(&mut self, drive: &SysDrive, factor: &[f64]) -> bool {
        let ctx = self.ctx;
        let sd = StepDrive {
            level: &drive.level,
            factor,
            load_rate: 0.0,
            front_tolerance: 0.0,
        };
        for (w, (c, e)) in ctx.consts.iter().zip(&self.evals).enumerate() {
            let b = w * wv::N;
            self.trial[b + wv::T] = e.t;
            self.trial[b + wv::XI] = e.phases.xi();
            self.trial[b + wv::EPS] = c.eps_r + (e.length - c.length) / c.length;
        }
        thermal(ctx, &self.trial, &sd, &mut self.sc);
        let mut same = true;
        for w in 0..ctx.topo.wires() {
            self.p1[w] = self.sc.w[w].power;
            same &= self.p1[w] == self.p0[w];
        }
        same
    }

    /// Write the step's end into `y`, `disc` and `phases` if it is finite (false otherwise,
    /// leaving them as they were).
    #[allow(clippy::needless_range_loop)] // wire w of 6 arrays
    pub(super) fn finish(
        &mut self,
        y: &mut [f64],
        disc: &mut [f64],
        phases: &mut [BrinsonState],
    ) -> bool {
        let ctx = self.ctx;
        let topo = ctx.topo;
        let nw = topo.wires();
        let (so, co, jo) = (topo.sds_offset(), topo.chain_offset(), topo.joint_offset());
        let hh = self.half;
        let finite = self
            .evals
            .iter()
            .all(|e| e.t.is_finite() && e.sigma.is_finite() && e.length.is_finite())
            && self.x_sds.iter().chain(&self.force).all(|v| v.is_finite())
            && self.joint_end.iter().all(|v| v.is_finite());
        if !finite {
            return false;
        }
        for w in 0..nw {
            let (c, e, s0) = (&ctx.consts[w], &self.evals[w], &self.start[w]);
            let (b, d) = (w * wv::N, w * wd::N);
            let xi = e.phases.xi();
            let end_loss = loss(c, e.t).0;
            // The temperature the step's heat gives (within T_TOL of the solve's): the energy
            // balance then closes to rounding.
            y[b + wv::T] = if s0.held.is_finite() {
                e.t
            } else {
                s0.t + (s0.q - hh * end_loss + c.latent_energy * (xi - s0.xi)) / c.heat_capacity
            };
            y[b + wv::XI] = xi;
            y[b + wv::EPS] = c.eps_r + (e.length - c.length) / c.length;
            y[b + wv::SIG] = e.sigma;
            y[b + wv::E_EL] += hh * (self.p0[w] + self.p1[w]);
            y[b + wv::E_LOSS] += hh * (self.l0[w] + end_loss);
            y[b + wv::E_LAT] += c.latent_energy * (s0.xi - xi);
            y[b + wv::EPS_P] = s0.plastic + new_plastic(c, s0, &phases[w], &e.phases);
            disc[d + wd::TAUT] = if e.slack { 0.0 } else { 1.0 };
            disc[d + wd::PEAK] = disc[d + wd::PEAK].max(y[b + wv::T]);
            match e.phases.mechanism {
                Mechanism::Reverse => disc[d + wd::BRANCH] = 0.0,
                Mechanism::Detwin | Mechanism::Thermal => disc[d + wd::BRANCH] = 1.0,
                Mechanism::None => {}
            }
            self.wires[w]
                .law
                .commit(&mut phases[w], &e.phases, e.t, e.sigma);
        }
        y[so..so + topo.sds()].copy_from_slice(&self.x_sds);
        for ch in 0..topo.chains {
            y[co + ch] = self.force[ch];
            disc[nw * wd::N + ch] = if self.force[ch] > 0.0 { 1.0 } else { 0.0 };
        }
        if matches!(ctx.load, Load::Joint(_)) {
            y[jo..jo + 2].copy_from_slice(&self.joint_end);
        }
        true
    }

    /// Wire `w` at contraction `x` of its SDS: its temperature from the enthalpy balance (or
    /// as prescribed) and its stress and phases from the strain, into `evals[w]`. The roots
    /// start from the wire's last evaluation carried along its tangents (temperature along
    /// `dT/dx`, stress along `d sigma/d eps` and `d sigma/dT`).
    fn wire_at(&mut self, w: usize, x: f64, phases: &[BrinsonState]) {
        let c = &self.ctx.consts[w];
        let bw = &self.wires[w];
        let st = &phases[w];
        let s0 = self.start[w];
        let prev = self.evals[w];
        let eps = (c.length - x) / bw.austenite_length - 1.0 - s0.plastic;
        let g = s0.unrecoverable;
        // The stress's predictor at temperature `t`, from the last solve (NaN: none yet).
        let mut base = (
            prev.t,
            prev.sigma + prev.dsigma_deps * (eps - prev.eps),
            prev.dsigma_dt,
        );
        let mut last = None;
        if s0.held.is_finite() {
            let guess = base.1 + base.2 * (s0.held - base.0);
            last = bw
                .law
                .solve_strain_from(st, eps, s0.held, g, guess)
                .ok()
                .map(|r| (s0.held, r, f64::INFINITY));
        } else {
            let (cap, lat, half) = (c.heat_capacity, c.latent_energy, self.half);
            let moved = prev.dt_dx * (x - prev.x);
            let t_guess = if moved.is_finite() {
                prev.t + moved
            } else {
                prev.t
            };
            increasing_root(
                |t| {
                    let guess = base.1 + base.2 * (t - base.0);
                    let Ok(r) = bw.law.solve_strain_from(st, eps, t, g, guess) else {
                        return (f64::NAN, f64::NAN);
                    };
                    base = (t, r.sigma, r.dsigma_dt);
                    let ph = &r.phases;
                    let dxi_dt = ph.dxi_s_dt
                        + ph.dxi_t_dt
                        + (ph.dxi_s_dsigma + ph.dxi_t_dsigma) * r.dsigma_dt;
                    let (l, dl) = loss(c, t);
                    let g = cap * (t - s0.t) - lat * (ph.xi() - s0.xi) - s0.q + half * l;
                    let dg = cap - lat * dxi_dt + half * dl;
                    last = Some((t, r, dg));
                    (g, dg)
                },
                t_guess,
                1.0,
                T_TOL,
            );
        }
        let e = &mut self.evals[w];
        match last {
            Some((t, r, dg)) => {
                let ph = &r.phases;
                let length = if r.slack {
                    let free = bw.law.strain(0.0, t, ph.xi_s, ph.xi_t);
                    bw.austenite_length * (1.0 + free + (s0.plastic + new_plastic(c, &s0, st, ph)))
                } else {
                    c.length - x
                };
                // The temperature's response to the strain at constant heat, through the
                // transformation's latent heat: `dT/d eps = -(dg/d eps)/(dg/dT)` (none when
                // held).
                let dxi_dsigma = ph.dxi_s_dsigma + ph.dxi_t_dsigma;
                let dt_deps = if dg > 0.0 && dg.is_finite() {
                    c.latent_energy * dxi_dsigma * r.dsigma_deps / dg
                } else {
                    0.0
                };
                *e = Eval {
                    t,
                    sigma: r.sigma,
                    phases: r.phases,
                    slack: r.slack,
                    stiffness: c.area / bw.austenite_length
                        * (r.dsigma_deps + r.dsigma_dt * dt_deps),
                    length,
                    x,
                    eps,
                    dt_dx: -dt_deps / bw.austenite_length,
                    dsigma_deps: r.dsigma_deps,
                    dsigma_dt: r.dsigma_dt,
                };
            }
            None => {
                e.t = f64::NAN;
                e.sigma = f64::NAN;
                e.length = f64::NAN;
            }
        }
    }

    /// Every wire of SDS `s` at contraction `x`: the SDS's pull on its plates (wires less the
    /// silicone) and its stiffness `-d pull/dx`, N and N/m.
    fn sds_at(&mut self, s: usize, x: f64, phases: &[BrinsonState]) -> (f64, f64) {
        let wps = self.ctx.topo.wires_per_sds();
        let k_sil = self.ctx.silicone_stiffness;
        let (mut pull, mut stiffness) = (-k_sil * x, k_sil);
        for w in s * wps..(s + 1) * wps {
            self.wire_at(w, x, phases);
            let e = &self.evals[w];
            pull += self.ctx.consts[w].area * e.sigma;
            stiffness += e.stiffness;
        }
        (pull, stiffness)
    }

    /// SDS `s` under tension `force`: its contraction (into `x_sds[s]`, its wires into
    /// `evals`) and its stiffness. Without tension or silicone nothing holds the plates apart:
    /// the SDS closes until its shortest wire is straight.
    fn sds(&mut self, s: usize, force: f64, phases: &[BrinsonState]) -> f64 {
        if force <= 0.0 && self.ctx.silicone_stiffness <= 0.0 {
            let wps = self.ctx.topo.wires_per_sds();
            let mut closed = f64::NEG_INFINITY;
            for w in s * wps..(s + 1) * wps {
                // Contracted to nothing, every wire is slack: its free length.
                let l0 = self.ctx.consts[w].length;
                self.wire_at(w, l0, phases);
                closed = closed.max(l0 - self.evals[w].length);
            }
            self.x_sds[s] = closed;
            return self.sds_at(s, closed, phases).1;
        }
        let mut stiffness = 0.0;
        let x0 = self.x_sds[s];
        let x = increasing_root(
            |x| {
                let (pull, k) = self.sds_at(s, x, phases);
                stiffness = k;
                (force - pull, k)
            },
            x0,
            1e-4,
            X_TOL,
        );
        self.x_sds[s] = x;
        stiffness
    }

    /// Every SDS of chain `ch` under tension `force`: the chain's contraction and compliance
    /// `-dX/dF`.
    fn chain_at(&mut self, ch: usize, force: f64, phases: &[BrinsonState]) -> (f64, f64) {
        let m = self.ctx.topo.sds_per_chain;
        let (mut x, mut compliance) = (0.0, 0.0);
        for s in ch * m..(ch + 1) * m {
            let k = self.sds(s, force, phases);
            x += self.x_sds[s];
            compliance += 1.0 / k.max(K_FLOOR);
        }
        self.compliance[ch] = compliance;
        (x, compliance)
    }

    /// Chain `ch` in balance with its load at time `t`: its tension (into `force[ch]`) and
    /// every SDS and wire. On a joint the chain pulls through its tendon, whose far end the
    /// joint's angle has moved by `geo` (m, towards the chain). Returns false if the balance is
    /// not finite.
    fn chain(&mut self, ch: usize, t: f64, phases: &[BrinsonState], geo: f64) -> bool {
        if let Some(f) = self.chain_newton(ch, phases, geo) {
            self.force[ch] = f;
            return true;
        }
        self.chain_nested(ch, t, phases, geo)
    }

    /// [`System::chain`] by the nested roots alone (where the joint Newton did not converge).
    pub(super) fn chain_nested(
        &mut self,
        ch: usize,
        t: f64,
        phases: &[BrinsonState],
        geo: f64,
    ) -> bool {
        let load = self.ctx.load;
        let scale = self.ctx.load_scale;
        let f0 = self.force[ch].max(0.0);
        let f = match load {
            Load::Constant { force } => {
                let f = force * scale;
                self.chain_at(ch, f, phases);
                f
            }
            Load::Blocked | Load::Prescribed { .. } => {
                // The chain's contraction is held (blocked: where it started): the tension that
                // gives it. Below zero tension the wires are longer than the gap: slack.
                let target = match load {
                    Load::Prescribed { t: ts, x: xs } => interp_hold(ts, xs, t).0,
                    _ => 0.0,
                };
                increasing_root(
                    |f| {
                        let (x, comp) = self.chain_at(ch, f.max(0.0), phases);
                        let v = target - x + 1e-6 * f.min(0.0);
                        (v, if f < 0.0 { 1e-6 } else { comp })
                    },
                    f0,
                    1.0,
                    F_TOL,
                )
            }
            law => increasing_root(
                |f| {
                    let (x, comp) = self.chain_at(ch, f.max(0.0), phases);
                    let (lf, lk) = match law {
                        // The tendon: `F = F0 + k_t (X - X_geo)`, slack below zero.
                        Load::Joint(j) => (
                            joint_pretension(j, scale, ch) + j.tendon_stiffness * (x - geo),
                            j.tendon_stiffness,
                        ),
                        _ => law.law(x, scale).unwrap_or((0.0, 0.0)),
                    };
                    let taut = f > 0.0 && lf > 0.0;
                    (f - lf.max(0.0), 1.0 + if taut { lk * comp } else { 0.0 })
                },
                f0,
                1.0,
                F_TOL,
            ),
        };
        if !f.is_finite() {
            return false;
        }
        // Within the tolerance of zero tension the chain is slack: exactly zero.
        let f = if f <= F_TOL && !matches!(load, Load::Constant { .. }) {
            self.chain_at(ch, 0.0, phases);
            0.0
        } else {
            f
        };
        self.force[ch] = f;
        true
    }
}

impl System<'_> {
    /// The joint at the step's end: its angle `theta_1` and rate from the trapezoidal rule
    ///
    /// ```text
    /// theta_1 = theta_0 + h/2 (omega_0 + omega_1),   J (omega_1 - omega_0) = h/2 (tau_0 + tau_1)
    /// ```
    ///
    /// with both chains in balance with their tendons at `theta_1`: an increasing root in
    /// `omega_1` (the tendons, the damping and the inertia all resist it; the rate is the unknown
    /// because the angle's error reaches it magnified by `2/h`). A step of zero length
    /// (the installation) finds the static balance `tau(theta) = 0` at rest instead. The
    /// trapezoidal rule is A-stable and books the joint's work exactly: the mean torque of each
    /// step times its turn is its change of kinetic energy. Into `joint_end`; false if not finite.
    fn joint(&mut self, j: &Joint, t: f64, phases: &[BrinsonState], pass: usize) -> bool {
        let mut search = self.joint_search(pass);
        loop {
            let (theta, omega, geo) = self.joint_point(j, search.x());
            let mut finite = true;
            for (ch, &geo) in geo.iter().enumerate() {
                if !self.chain(ch, t, phases, geo) {
                    finite = false;
                    break;
                }
            }
            let (v, d) = if finite {
                self.joint_residual(j, theta, omega)
            } else {
                (f64::NAN, f64::NAN)
            };
            if let Some(root) = search.feed(v, d) {
                return finite && root.is_finite();
            }
        }
    }

    /// The joint's search of pass `pass` ([`System::joint`]): in the rate at the step's end,
    /// or (a step of zero length, the installation) in the angle at rest; the first pass from
    /// the start's rate (or angle), the second from the first's end.
    pub(super) fn joint_search(&self, pass: usize) -> RootSearch {
        let [theta0, omega0, _] = self.joint_start;
        let static_balance = self.half <= 0.0;
        let guess = match (static_balance, pass) {
            (true, 0) => theta0,
            (true, _) => self.joint_end[0],
            (false, 0) => omega0,
            (false, _) => self.joint_end[1],
        };
        if static_balance {
            RootSearch::new(guess, 1e-3, THETA_TOL)
        } else {
            RootSearch::new(guess, 1e-2, OMEGA_TOL)
        }
    }

    /// The joint's angle and rate at the search's unknown `u`, and how far the angle moves each
    /// chain's tendon end (m, towards the chain).
    pub(super) fn joint_point(&self, j: &Joint, u: f64) -> (f64, f64, [f64; 2]) {
        let [theta0, omega0, _] = self.joint_start;
        let (theta, omega) = if self.half <= 0.0 {
            (u, 0.0)
        } else {
            (theta0 + self.half * (omega0 + u), u)
        };
        let r = j.moment_arm;
        (theta, omega, [r * theta, -r * theta])
    }

    /// The joint's equation at `(theta, omega)` with both chains in balance there, and its
    /// slope in the search's unknown; the point into `joint_end`.
    pub(super) fn joint_residual(&mut self, j: &Joint, theta: f64, omega: f64) -> (f64, f64) {
        let [_, omega0, tau0] = self.joint_start;
        let scale = self.ctx.load_scale;
        let (r, kt) = (j.moment_arm, j.tendon_stiffness);
        let tau = joint_torque(j, scale, &self.force, theta, omega);
        // The tendons' joint stiffness r^2 k_t / (1 + k_t S) of each taut chain.
        let tendons: f64 = (0..2)
            .filter(|&ch| self.force[ch] > 0.0)
            .map(|ch| r * r * kt / (1.0 + kt * self.compliance[ch]))
            .sum();
        let stiffness = tendons - j.gravity_torque * theta.sin() + scale * j.load_torque_slope;
        self.joint_end = [theta, omega];
        if self.half <= 0.0 {
            (-tau, stiffness)
        } else {
            (
                j.inertia * (omega - omega0) - self.half * (tau0 + tau),
                j.inertia + self.half * (j.damping + self.half * stiffness),
            )
        }
    }
}

/// Torque on the joint, N m: the chains' pull `r (F_0 - F_1)` (chain 0 dorsiflexes), the
/// damping, the foot plate's gravity and the external load (docs/model.md, Ankle joint; the
/// same law as the rate form's).
fn joint_torque(j: &Joint, load_scale: f64, force: &[f64], theta: f64, omega: f64) -> f64 {
    j.moment_arm * (force[0] - force[1])
        - j.damping * omega
        - j.gravity_torque * theta.cos()
        - load_scale * (j.load_torque + j.load_torque_slope * theta)
}

/// The share of recovered transformation strain that turns unrecoverable at stress `sigma`:
/// `g = min(1, fatigue + trip max(0, sigma/sigma_lim - 1))`, as in the rate form.
fn unrecoverable_share(c: &WireConsts, sigma: f64) -> f64 {
    (c.fatigue + c.trip * (sigma * c.inv_bearing - 1.0).max(0.0)).clamp(0.0, 1.0)
}

/// Unrecoverable strain a step from `before` to the phases `now` adds:
/// `eps_L g (xi_S,before - xi_S,now)+` (recovered detwinned martensite only).
fn new_plastic(c: &WireConsts, s0: &Start, before: &BrinsonState, now: &Phases) -> f64 {
    c.eps_r * s0.unrecoverable * (before.xi_s - now.xi_s).max(0.0)
}

/// Heat loss to the surroundings `h(T) S (T - T_0)` and its slope in `T`, W and W/K.
#[inline]
fn loss(c: &WireConsts, t: f64) -> (f64, f64) {
    let h = c.h0 + c.h2 * t * t;
    let dt = t - c.ambient;
    (h * c.surface * dt, (h + 2.0 * c.h2 * t * dt) * c.surface)
}

/// The root of an increasing function `f` (value and slope) from `x0`: Newton steps kept inside
/// the bracket found so far (false position when a step leaves it), an expanding search while
/// one side is open. A Newton step below `tol/2` is confirmed by going `tol/2` beyond it, which
/// must close the bracket; if it does not (the slope was overestimated, as at a wire's slack edge or a
/// branch's frontier, where the slope jumps), Newton is dropped for false position. False
/// position is the Illinois variant (the end kept twice has its value halved), superlinear on a
/// kinked function where bisection needs a step per bit, with bisection when a point falls
/// outside the bracket. Returns the last point evaluated, within `tol` of the root (so that
/// whatever `f` records there is the solution); NaN if `f` is not finite.
fn increasing_root(mut f: impl FnMut(f64) -> (f64, f64), x0: f64, scale: f64, tol: f64) -> f64 {
    let mut search = RootSearch::new(x0, scale, tol);
    loop {
        let (v, d) = f(search.x());
        if let Some(root) = search.feed(v, d) {
            return root;
        }
    }
}

/// [`increasing_root`] one evaluation at a time, so that several searches (a lane group's
/// joints) can share their evaluations: [`RootSearch::x`] is where to evaluate next,
/// [`RootSearch::feed`] takes the value and slope there.
#[derive(Debug, Clone, Copy)]
pub(super) struct RootSearch {
    tol: f64,
    /// The bracket so far and its ends' values (Illinois-weighted), and which end the last
    /// point replaced.
    lo: f64,
    hi: f64,
    v_lo: f64,
    v_hi: f64,
    last_low: Option<bool>,
    x: f64,
    reach: f64,
    trust: bool,
    confirming: bool,
    /// The last Newton step taken, NaN if the last move was not one.
    newton: f64,
    evaluations: u32,
}

impl RootSearch {
    pub(super) fn new(x0: f64, scale: f64, tol: f64) -> Self {
        RootSearch {
            tol,
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
            v_lo: f64::NAN,
            v_hi: f64::NAN,
            last_low: None,
            x: x0,
            reach: scale,
            trust: true,
            confirming: false,
            newton: f64::NAN,
            evaluations: 0,
        }
    }

    /// The point to evaluate next.
    pub(super) fn x(&self) -> f64 {
        self.x
    }

    /// The value `v` and slope `d` of the function at [`RootSearch::x`]: the root once found
    /// (NaN if `v` is not finite), else `None` and the next point to evaluate.
    pub(super) fn feed(&mut self, v: f64, d: f64) -> Option<f64> {
        let tol = self.tol;
        let x = self.x;
        if !v.is_finite() {
            return Some(f64::NAN);
        }
        if v == 0.0 {
            return Some(x);
        }
        let low = v < 0.0;
        if low {
            self.lo = x;
            self.v_lo = v;
        } else {
            self.hi = x;
            self.v_hi = v;
        }
        if self.last_low == Some(low) {
            if low {
                self.v_hi *= 0.5;
            } else {
                self.v_lo *= 0.5;
            }
        }
        self.last_low = Some(low);
        if self.hi - self.lo <= tol {
            return Some(x);
        }
        if self.confirming {
            // The confirming step did not close the bracket: the slope misled.
            self.trust = false;
            self.confirming = false;
        }
        let dir = if v < 0.0 { 1.0 } else { -1.0 };
        let mut step = if self.trust && d > 0.0 && d.is_finite() {
            -v / d
        } else {
            f64::NAN
        };
        if step.abs() <= 0.5 * tol {
            if step.abs() <= 0.1 * self.newton.abs() && step.abs() <= 1e-3 * tol {
                // Quadratic convergence (a step a tenth of the last or less): the error at `x`
                // is about this step, far below `tol` (a thousandth: room for a slope that jumps
                // at a kink between `x` and the root, as at a branch's frontier). A misleading
                // slope converges linearly, with steps that shrink by less, and is confirmed as
                // below.
                return Some(x);
            }
            // Half a tolerance beyond the Newton point: if it closes the bracket, the bracket
            // is at most `tol` wide and the root is found with this one evaluation.
            step += 0.5 * tol * dir;
            self.confirming = true;
        }
        self.newton = f64::NAN;
        let (lo, hi) = (self.lo, self.hi);
        let bracketed = lo.is_finite() && hi.is_finite();
        let next = if bracketed {
            let n = x + step;
            if n > lo && n < hi {
                if !self.confirming {
                    self.newton = step;
                }
                n
            } else {
                self.confirming = false;
                let fp = (lo * self.v_hi - hi * self.v_lo) / (self.v_hi - self.v_lo);
                if fp > lo && fp < hi {
                    fp
                } else {
                    0.5 * (lo + hi)
                }
            }
        } else {
            // One side open: Newton within a growing reach, or a step of that reach.
            let reach = self.reach;
            let s = if step.is_finite() {
                if !self.confirming && step.abs() <= reach * 1e3 {
                    self.newton = step;
                }
                step.clamp(-reach * 1e3, reach * 1e3)
            } else {
                dir * reach
            };
            self.reach *= 2.0;
            x + s
        };
        self.x = next;
        self.evaluations += 1;
        if self.evaluations >= MAX_ROOT_ITER {
            return Some(self.x);
        }
        None
    }
}
