//! The right-hand side of one system and what happens between steps (branch memory, slack).
//!
//! Per wire (MODEL.md 1.1-1.5), with `q = (P_el - h(T) S (T - T_0)) / (rho c V)`:
//!
//! ```text
//! xi' = lT T' + lS sigma'          lT = dxi/dT, lS = dxi/dsigma on the active Liang-Rogers branch
//! T'  = q + (H/c) xi'              heat balance with latent heat (paper eq. 7)
//! sigma' = E(xi) (eps' - e xi')    rate constitutive law (paper eq. 5), e = eps_r (1 - g) on heating
//! ```
//!
//! `g = min(1, fatigue + trip * max(0, sigma/sigma_lim - 1))` is the part of the recovery that turns
//! into unrecoverable strain (bearing capacity, MODEL.md 1.5). Wires of an SDS share its contraction
//! `x_s` (`eps' = -x_s'/L0` while taut); SDSs of a chain share its tension `F`. The system is linear
//! in the rates and is solved in closed form: `x_s' = -(F' + B_s)/K_s`, `X' = -S F' - C` with
//! `K_s = k_sil + sum A E/L0 (1 - e E lS/D)`, `B_s = sum A e E lT q / D`, `D = 1 - lT H/c + lS E e >= 1`,
//! `S = sum 1/K_s`, `C = sum B_s/K_s`, and `F'` from the load law. For one group of identical
//! wires against a spring this is the paper's eq. (8).

use crate::load::{interp_hold, Load};
use crate::num::Real;
use crate::params::{WireConsts, WireConstsOf};
use crate::topology::{wd, wv, Topology};
use std::f64::consts::PI;

/// Series circuit of every channel (MODEL.md section 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circuit {
    /// Sampling resistor, ohm.
    pub sampling_resistance: f64,
    /// Lead and switch resistance, ohm.
    pub lead_resistance: f64,
}

/// How the channel level is interpreted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveKind {
    /// Level is the channel current, A.
    Current,
    /// Level is the supply voltage, V, across wire strands + sampling + lead resistance.
    Voltage,
}

/// Everything fixed about a system while it integrates.
pub type SystemCtx<'a> = SystemCtxOf<'a, f64>;

/// [`SystemCtx`] over a number type (`f64` or lanes of several systems).
pub struct SystemCtxOf<'a, R> {
    /// Shape.
    pub topo: Topology,
    /// Per-wire constants of this system.
    pub consts: &'a [WireConstsOf<R>],
    /// Load law of every chain.
    pub load: &'a Load,
    /// Per-system multiplier on the load's force (or the joint's load torque).
    pub load_scale: R,
    /// Silicone stiffness in parallel with each SDS, N/m.
    pub silicone_stiffness: f64,
    /// Channel circuit.
    pub circuit: Circuit,
    /// Whether channel levels are currents or supply voltages.
    pub kind: DriveKind,
}

/// Per-step channel drive: level (A or V) and power factor (0/1 resolved PWM, duty averaged),
/// and the rate of a prescribed contraction (constant between breakpoints).
pub type StepDrive<'a> = StepDriveOf<'a, f64>;

/// [`StepDrive`] over a number type.
pub struct StepDriveOf<'a, R> {
    /// Level per channel.
    pub level: &'a [R],
    /// Power factor per channel.
    pub factor: &'a [R],
    /// dX/dt of a prescribed load over the step, m/s.
    pub load_rate: f64,
    /// How close (rad) behind its frontier a wire already transforms: 0 for RK4, which ends its
    /// steps on the frontier; [`FRONT_TOLERANCE`] for the adaptive solver.
    pub front_tolerance: f64,
}

/// Per-wire work values of one right-hand-side evaluation (one struct per wire keeps them on
/// one or two cache lines and needs one bounds check, not one per array).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WireScratch<R> {
    pub(crate) lt: R,
    pub(crate) ls: R,
    pub(crate) inv_d: R,
    pub(crate) e_mod: R,
    pub(crate) e_tr: R,
    pub(crate) g: R,
    pub(crate) q: R,
    pub(crate) power: R,
    pub(crate) loss: R,
}

/// Work arrays sized for one system, reused across steps.
pub type Scratch = ScratchOf<f64>;

/// [`Scratch`] over a number type.
#[derive(Debug, Clone, Default)]
pub struct ScratchOf<R> {
    pub(crate) w: Vec<WireScratch<R>>,
    pub(crate) inv_k: Vec<R>,
    pub(crate) b_s: Vec<R>,
    pub(crate) xdot_s: Vec<R>,
}

impl<R: Real> ScratchOf<R> {
    /// Work arrays for a topology.
    pub fn new(topo: &Topology) -> Self {
        let w = topo.wires();
        let s = topo.sds();
        ScratchOf {
            w: vec![
                WireScratch {
                    inv_d: R::splat(1.0),
                    ..WireScratch::default()
                };
                w
            ],
            inv_k: vec![R::splat(0.0); s],
            b_s: vec![R::splat(0.0); s],
            xdot_s: vec![R::splat(0.0); s],
        }
    }
}

/// Smallest SDS stiffness used in the solve, N/m (a fully slack SDS is re-tautened between steps).
pub(crate) const K_FLOOR: f64 = 1e-9;

// Taylor coefficients (-1)^n / (2n+1)! of sin.
const S3: f64 = -1.0 / 6.0;
const S5: f64 = 1.0 / 120.0;
const S7: f64 = -1.0 / 5040.0;
const S9: f64 = 1.0 / 362880.0;
const S11: f64 = -1.0 / 39916800.0;
const S13: f64 = 1.0 / 6227020800.0;
const S15: f64 = -1.0 / 1307674368000.0;
const S17: f64 = 1.0 / 355687428096000.0;
const S19: f64 = -1.0 / 121645100408832000.0;
const S21: f64 = 1.0 / 51090942171709440000.0;

/// `sin(r)` for `r` in [0, pi/2]: the odd Taylor polynomial of degree 21 (truncation below
/// 2e-18, relative accuracy kept near 0), no branches, no libm call.
#[inline(always)]
pub fn sin_quarter<R: Real>(r: R) -> R {
    let s = R::splat;
    let z = r * r;
    let mut p = s(S21);
    p = p * z + s(S19);
    p = p * z + s(S17);
    p = p * z + s(S15);
    p = p * z + s(S13);
    p = p * z + s(S11);
    p = p * z + s(S9);
    p = p * z + s(S7);
    p = p * z + s(S5);
    p = p * z + s(S3);
    r + r * z * p
}

/// `sin(x)` for `x` in [0, pi] (folded onto [0, pi/2]), absolute error a few 1e-16.
#[inline(always)]
pub fn sin_band<R: Real>(x: R) -> R {
    sin_quarter(x.min(R::splat(PI) - x))
}

/// The anchor coefficient [`wd::COEF`] of a branch anchored at `angle` in [0, pi] and `xi_r`:
/// `1 + cos a = 2 sin^2((pi - a)/2)` and `1 - cos a = 2 sin^2(a/2)` keep the relative accuracy
/// of the denominator near the band ends.
#[inline(always)]
pub fn anchor_coef(cooling: bool, angle: f64, xi_r: f64) -> f64 {
    let (half, weight) = if cooling {
        (0.5 * angle, 1.0 - xi_r)
    } else {
        (0.5 * (PI - angle), xi_r)
    };
    let s = sin_quarter(half);
    let norm = 2.0 * s * s;
    if norm > 1e-12 {
        -weight / norm
    } else {
        0.0
    }
}

/// Electrical resistance of a wire, ohm (MODEL.md 1.4): resistivity mixed by phase, length
/// squared at constant volume.
#[inline]
pub fn resistance<R: Real>(c: &WireConstsOf<R>, t: R, xi: R, eps: R) -> R {
    let one = R::splat(1.0);
    let dt = t - c.t_ref;
    let stretch = one + eps - c.eps_r;
    (xi * c.r_m * (one + c.alpha_m * dt) + (one - xi) * c.r_a * (one + c.alpha_a * dt))
        * stretch
        * stretch
}

/// Channel currents (A) with every switch closed, for the given levels.
pub fn channel_currents(ctx: &SystemCtx, y: &[f64], level: &[f64], out: &mut [f64]) {
    let k = ctx.topo.strands_per_channel;
    for (ch, cur) in out.iter_mut().enumerate() {
        *cur = match ctx.kind {
            DriveKind::Current => level[ch],
            DriveKind::Voltage => {
                let mut r = ctx.circuit.sampling_resistance + ctx.circuit.lead_resistance;
                for w in ch * k..(ch + 1) * k {
                    let b = w * wv::N;
                    r += resistance(&ctx.consts[w], y[b + wv::T], y[b + wv::XI], y[b + wv::EPS]);
                }
                level[ch] / r
            }
        };
    }
}

/// Joule power and the thermal rate without latent heat, per wire.
pub(crate) fn thermal<R: Real>(
    ctx: &SystemCtxOf<R>,
    y: &[R],
    drive: &StepDriveOf<R>,
    sc: &mut ScratchOf<R>,
) {
    let k = ctx.topo.strands_per_channel;
    let nw = ctx.consts.len();
    if k == 1 && ctx.kind == DriveKind::Current {
        // One strand per channel, current drive: the same arithmetic in one flat loop.
        let wires = ctx
            .consts
            .iter()
            .zip(y[..nw * wv::N].chunks_exact(wv::N))
            .zip(sc.w[..nw].iter_mut())
            .zip(drive.level.iter().zip(drive.factor));
        for (((c, yw), s), (&i, &factor)) in wires {
            let t = yw[wv::T];
            let r = resistance(c, t, yw[wv::XI], yw[wv::EPS]);
            s.power = r * (i * i * factor);
            let h = c.h0 + c.h2 * t * t;
            s.loss = h * c.surface * (t - c.ambient);
            s.q = (s.power - s.loss) * c.inv_heat_capacity;
        }
        return;
    }
    let channels = ctx
        .consts
        .chunks_exact(k)
        .zip(y[..nw * wv::N].chunks_exact(k * wv::N))
        .zip(sc.w[..nw].chunks_exact_mut(k))
        .zip(drive.level.iter().zip(drive.factor));
    for (((cs, ys), ws), (&level, &factor)) in channels {
        let mut r_strands = R::splat(0.0);
        for ((c, yw), s) in cs.iter().zip(ys.chunks_exact(wv::N)).zip(ws.iter_mut()) {
            let r = resistance(c, yw[wv::T], yw[wv::XI], yw[wv::EPS]);
            s.power = r;
            r_strands += r;
        }
        let i = match ctx.kind {
            DriveKind::Current => level,
            DriveKind::Voltage => {
                level
                    / (r_strands
                        + R::splat(ctx.circuit.sampling_resistance)
                        + R::splat(ctx.circuit.lead_resistance))
            }
        };
        let i2f = i * i * factor;
        for ((c, yw), s) in cs.iter().zip(ys.chunks_exact(wv::N)).zip(ws.iter_mut()) {
            s.power *= i2f;
            let t = yw[wv::T];
            let h = c.h0 + c.h2 * t * t;
            s.loss = h * c.surface * (t - c.ambient);
            s.q = (s.power - s.loss) * c.inv_heat_capacity;
        }
    }
}

/// Derivatives of one system's state at time `t` (the system is autonomous between
/// breakpoints: time enters only through `drive`).
pub fn rhs<R: Real>(
    ctx: &SystemCtxOf<R>,
    t: f64,
    y: &[R],
    disc: &[R],
    drive: &StepDriveOf<R>,
    dy: &mut [R],
    sc: &mut ScratchOf<R>,
) {
    thermal(ctx, y, drive, sc);
    rhs_core(ctx, t, y, disc, drive, dy, sc);
}

/// [`rhs`] with the thermal part (`sc.power`, `sc.loss`, `sc.q`) already computed at `y`.
pub(crate) fn rhs_core<R: Real>(
    ctx: &SystemCtxOf<R>,
    _t: f64,
    y: &[R],
    disc: &[R],
    drive: &StepDriveOf<R>,
    dy: &mut [R],
    sc: &mut ScratchOf<R>,
) {
    let topo = &ctx.topo;
    let nw = ctx.consts.len();
    let wps = topo.wires_per_sds();
    let (yw_all, y_rest) = y.split_at(nw * wv::N);
    let (dw_all, d_rest) = disc.split_at(nw * wd::N);
    let (dyw_all, dy_rest) = dy.split_at_mut(nw * wv::N);
    let s = R::splat;
    let half = s(0.5);

    // Per SDS, per wire: branch sensitivities and the closed-form coefficients; then the SDS's
    // stiffness K_s and transformation drive B_s of its taut wires.
    let per_sds = ctx
        .consts
        .chunks_exact(wps)
        .zip(yw_all.chunks_exact(wps * wv::N))
        .zip(dw_all.chunks_exact(wps * wd::N))
        .zip(sc.w[..nw].chunks_exact_mut(wps))
        .zip(sc.inv_k.iter_mut().zip(sc.b_s.iter_mut()));
    for ((((cs, ys), ds), ws), (inv_k, b_out)) in per_sds {
        let (mut k_s, mut b_s) = (s(ctx.silicone_stiffness), s(0.0));
        let wires = cs
            .iter()
            .zip(ys.chunks_exact(wv::N))
            .zip(ds.chunks_exact(wd::N))
            .zip(ws.iter_mut());
        for (((c, yw), dw), sw) in wires {
            let (t_w, xi, sig) = (yw[wv::T], yw[wv::XI], yw[wv::SIG]);
            let cooling = dw[wd::BRANCH].gt(half);
            let coef = dw[wd::COEF];
            let q = sw.q;
            let a = R::select(cooling, c.a_m, c.a_a);
            let bb = R::select(cooling, c.b_m, c.b_a);
            let origin = R::select(cooling, c.m_f, c.a_s);
            let sign = R::select(cooling, s(-1.0), s(1.0));
            let ang = a * (t_w - origin) + bb * sig;
            // Transform only beyond the branch's frontier (sign flips the direction on cooling):
            // a wire re-heated after a pause does not re-transform ground it already covered.
            let beyond = (sign * (ang - dw[wd::FRONT])).ge(s(-drive.front_tolerance));
            let active = R::and(
                R::and((sign * q).gt(s(0.0)), beyond),
                R::and(ang.gt(s(0.0)), ang.lt(s(PI))),
            );
            let dxi = R::choose(active, || coef * sin_band(ang), || s(0.0));
            let lt = a * dxi;
            let ls = bb * dxi;
            let g = R::choose(
                cooling,
                || s(0.0),
                || (c.fatigue + c.trip * (sig * c.inv_bearing - s(1.0)).max(s(0.0))).min(s(1.0)),
            );
            let e_mod = c.e_a + xi * c.de;
            let e_tr = c.eps_r * (s(1.0) - g);
            let inv_d = s(1.0) / (s(1.0) - lt * c.latent_over_c + ls * e_mod * e_tr);
            sw.lt = lt;
            sw.ls = ls;
            sw.g = g;
            sw.e_mod = e_mod;
            sw.e_tr = e_tr;
            sw.inv_d = inv_d;
            let taut = dw[wd::TAUT];
            k_s += taut * c.area_over_length * e_mod * (s(1.0) - e_tr * e_mod * ls * inv_d);
            b_s += taut * c.area * e_tr * e_mod * lt * q * inv_d;
        }
        *inv_k = s(1.0) / k_s.max(s(K_FLOOR));
        *b_out = b_s;
    }

    // Per chain: the tension rate from the load law, then the SDS contraction rates.
    let m = topo.sds_per_chain;
    let n_sds = topo.sds();
    let (y_sds, y_tail) = y_rest.split_at(n_sds);
    let (dy_sds, dy_tail) = dy_rest.split_at_mut(n_sds);
    let omega = y_tail[topo.chains + 1];
    for ch in 0..topo.chains {
        let (mut s_sum, mut c_sum, mut x) = (s(0.0), s(0.0), s(0.0));
        let sds = ch * m..(ch + 1) * m;
        for ((&ik, &b), &xs) in sc.inv_k[sds.clone()]
            .iter()
            .zip(&sc.b_s[sds.clone()])
            .zip(&y_sds[sds.clone()])
        {
            s_sum += ik;
            c_sum += b * ik;
            x += xs;
        }
        let taut = d_rest[ch].gt(half);
        let fdot = match ctx.load {
            Load::Blocked => -c_sum / s_sum,
            Load::Prescribed { .. } => -(s(drive.load_rate) + c_sum) / s_sum,
            Load::Joint(j) => {
                let xg_rate = if ch == 0 {
                    s(j.moment_arm) * omega
                } else {
                    s(-j.moment_arm) * omega
                };
                s(-j.tendon_stiffness) * (c_sum + xg_rate)
                    / (s(1.0) + s(j.tendon_stiffness) * s_sum)
            }
            law => {
                let k = R::from_fn(|l| {
                    law.law(x.lane(l), ctx.load_scale.lane(l))
                        .unwrap_or((0.0, 0.0))
                        .1
                });
                -k * c_sum / (s(1.0) + k * s_sum)
            }
        };
        let fdot = R::select(taut, fdot, s(0.0));
        dy_tail[ch] = fdot;
        for (((xd_out, dys), &b), &ik) in sc.xdot_s[sds.clone()]
            .iter_mut()
            .zip(&mut dy_sds[sds.clone()])
            .zip(&sc.b_s[sds.clone()])
            .zip(&sc.inv_k[sds])
        {
            let xd = -(fdot + b) * ik;
            *xd_out = xd;
            *dys = xd;
        }
    }

    // Per wire: the rates.
    let per_sds = ctx
        .consts
        .chunks_exact(wps)
        .zip(dyw_all.chunks_exact_mut(wps * wv::N))
        .zip(dw_all.chunks_exact(wps * wd::N))
        .zip(sc.w[..nw].chunks_exact(wps))
        .zip(&sc.xdot_s);
    for ((((cs, dys), ds), ws), &xd) in per_sds {
        let wires = cs
            .iter()
            .zip(dys.chunks_exact_mut(wv::N))
            .zip(ds.chunks_exact(wd::N))
            .zip(ws);
        for (((c, dyw), dw), sw) in wires {
            let taut = dw[wd::TAUT].gt(half);
            let (lt, ls, inv_d, e, et, q) = (sw.lt, sw.ls, sw.inv_d, sw.e_mod, sw.e_tr, sw.q);
            // Taut: the wire follows its SDS's contraction. Slack: it transforms freely.
            let (xidot, epsdot, sigdot) = R::choose3(
                taut,
                || {
                    let epsdot = -xd * c.inv_length;
                    let xidot = (lt * q + ls * e * epsdot) * inv_d;
                    (xidot, epsdot, e * (epsdot - et * xidot))
                },
                || {
                    let xidot = lt * q / (s(1.0) - lt * c.latent_over_c);
                    (xidot, et * xidot, s(0.0))
                },
            );
            dyw[wv::T] = q + c.latent_over_c * xidot;
            dyw[wv::XI] = xidot;
            dyw[wv::EPS] = epsdot;
            dyw[wv::SIG] = sigdot;
            dyw[wv::E_EL] = sw.power;
            dyw[wv::E_LOSS] = sw.loss;
            dyw[wv::E_LAT] = -c.latent_energy * xidot;
            dyw[wv::EPS_P] = c.eps_r * sw.g * (-xidot).max(s(0.0));
        }
    }

    // Joint.
    let dy_joint = &mut dy_tail[topo.chains..];
    if let Load::Joint(j) = ctx.load {
        let theta = y_tail[topo.chains];
        let torque = s(j.moment_arm) * (y_tail[0] - y_tail[1])
            - s(j.damping) * omega
            - s(j.gravity_torque) * R::from_fn(|l| theta.lane(l).cos())
            - ctx.load_scale * (s(j.load_torque) + s(j.load_torque_slope) * theta);
        dy_joint[0] = omega;
        dy_joint[1] = torque / s(j.inertia);
    } else {
        dy_joint[0] = s(0.0);
        dy_joint[1] = s(0.0);
    }
}

/// Before a step: put every wire on the branch its net heating rate selects, re-anchoring
/// at the current state when the branch changes (continuous xi, minor loops without jumps).
pub fn update_branches(
    ctx: &SystemCtx,
    y: &[f64],
    disc: &mut [f64],
    drive: &StepDrive,
    sc: &mut Scratch,
) {
    thermal(ctx, y, drive, sc);
    update_branches_core(ctx, y, disc, sc);
}

/// Put a wire on the other branch. If xi has not moved since that branch was left, it resumes
/// with its anchor and frontier (no ratchet through repeated reversals); otherwise it starts a
/// new (minor-loop) branch anchored at the current state. The branch left is saved.
fn switch_branch(d: &mut [f64], to_cooling: bool, angle: f64, xi: f64) {
    let left = (d[wd::ANGLE], d[wd::XI_R], d[wd::FRONT]);
    if (d[wd::O_EXIT] - xi).abs() <= 1e-9 {
        d[wd::ANGLE] = d[wd::O_ANGLE];
        d[wd::XI_R] = d[wd::O_XI_R];
        d[wd::FRONT] = d[wd::O_FRONT];
    } else {
        d[wd::ANGLE] = angle;
        d[wd::XI_R] = xi;
        d[wd::FRONT] = angle;
    }
    d[wd::COEF] = anchor_coef(to_cooling, d[wd::ANGLE], d[wd::XI_R]);
    d[wd::BRANCH] = if to_cooling { 1.0 } else { 0.0 };
    (d[wd::O_ANGLE], d[wd::O_XI_R], d[wd::O_FRONT]) = left;
    d[wd::O_EXIT] = xi;
}

/// [`update_branches`] with `sc.q` already computed at `y`; whether any wire changed branch.
pub(crate) fn update_branches_core(
    ctx: &SystemCtx,
    y: &[f64],
    disc: &mut [f64],
    sc: &Scratch,
) -> bool {
    let mut flipped = false;
    let nw = ctx.consts.len();
    let wires = ctx
        .consts
        .iter()
        .zip(y[..nw * wv::N].chunks_exact(wv::N))
        .zip(disc[..nw * wd::N].chunks_exact_mut(wd::N))
        .zip(&sc.w[..nw]);
    for (((c, yw), dw), s) in wires {
        flipped |= update_wire_branch(c, yw[wv::T], yw[wv::XI], yw[wv::SIG], s.q, dw);
    }
    flipped
}

/// The branch choice of one wire (state `t_w, xi, sig`, net heating rate `q`, memory `dw`):
/// whether it changed branch.
#[inline(always)]
pub(crate) fn update_wire_branch(
    c: &WireConsts,
    t_w: f64,
    xi: f64,
    sig: f64,
    q: f64,
    dw: &mut [f64],
) -> bool {
    let cooling = dw[wd::BRANCH] > 0.5;
    if (cooling && q > 0.0) || (!cooling && q < 0.0) {
        let to_cooling = !cooling;
        let angle = if to_cooling {
            c.a_m * (t_w - c.m_f) + c.b_m * sig
        } else {
            c.a_a * (t_w - c.a_s) + c.b_a * sig
        }
        .clamp(0.0, PI);
        switch_branch(dw, to_cooling, angle, xi);
        true
    } else {
        false
    }
}

/// After a step: keep xi in [0, 1], let wires go slack or take load again, re-tauten an SDS
/// with no taut wire, and let chains go slack or take load again. Returns whether anything the
/// right-hand side reads changed (the peak temperatures aside).
pub fn project(ctx: &SystemCtx, t: f64, y: &mut [f64], disc: &mut [f64]) -> bool {
    let mut modified = false;
    let topo = &ctx.topo;
    let wps = topo.wires_per_sds();
    let so = topo.sds_offset();
    let co = topo.chain_offset();
    // A chain whose tension went negative inside the step went slack: clear it first, so that
    // the wires are re-equilibrated against zero tension, not against the overshoot.
    for ch in 0..topo.chains {
        if y[co + ch] < 0.0 {
            y[co + ch] = 0.0;
            disc[topo.wires() * wd::N + ch] = 0.0;
            modified = true;
        }
    }
    for s in 0..topo.sds() {
        let x_s = y[so + s];
        let mut any_taut = false;
        let mut changed = false;
        let wires = ctx.consts[s * wps..(s + 1) * wps]
            .iter()
            .zip(y[s * wps * wv::N..(s + 1) * wps * wv::N].chunks_exact_mut(wv::N))
            .zip(disc[s * wps * wd::N..(s + 1) * wps * wd::N].chunks_exact_mut(wd::N));
        for ((c, yw), dw) in wires {
            let xi = yw[wv::XI];
            let xi_c = xi.clamp(0.0, 1.0);
            modified |= xi_c != xi;
            yw[wv::XI] = xi_c;
            if snap_to_branch(c, yw, dw) {
                modified = true;
                changed = true;
            }
            dw[wd::PEAK] = dw[wd::PEAK].max(yw[wv::T]);
            if dw[wd::TAUT] > 0.5 {
                if yw[wv::SIG] < 0.0 {
                    // Unloaded, the wire relaxes elastically to its free length.
                    yw[wv::EPS] -= yw[wv::SIG] / (c.e_a + yw[wv::XI] * c.de);
                    yw[wv::SIG] = 0.0;
                    dw[wd::TAUT] = 0.0;
                    changed = true;
                }
            } else {
                let eps_geo = c.eps_r - x_s / c.length;
                if yw[wv::EPS] <= eps_geo {
                    // Caught up with the gap: it takes load from here (the overshoot of one step
                    // is dropped rather than turned into tension, which could over-contract the
                    // SDS).
                    yw[wv::SIG] = 0.0;
                    yw[wv::EPS] = eps_geo;
                    dw[wd::TAUT] = 1.0;
                    changed = true;
                }
            }
            any_taut |= dw[wd::TAUT] > 0.5;
        }
        if !any_taut && ctx.silicone_stiffness <= 0.0 {
            // Nothing holds the SDS together. Under tension it extends until its longest wire is
            // straight; without tension nothing pulls it open, so its most contracted wire,
            // which pulls the plates together, stays straight.
            let pulled_open = y[co + s / topo.sds_per_chain] > 0.0;
            let (mut best, mut x_free) = (
                s * wps,
                if pulled_open {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                },
            );
            for w in s * wps..(s + 1) * wps {
                let c = &ctx.consts[w];
                let xf = c.length * (c.eps_r - y[w * wv::N + wv::EPS]);
                if (pulled_open && xf < x_free) || (!pulled_open && xf > x_free) {
                    x_free = xf;
                    best = w;
                }
            }
            y[so + s] = x_free;
            disc[best * wd::N + wd::TAUT] = 1.0;
            changed = true;
        }
        if changed {
            restore_equilibrium(ctx, s, y, disc);
            modified = true;
        }
    }
    let jo = topo.joint_offset();
    let m = topo.sds_per_chain;
    for ch in 0..topo.chains {
        let x: f64 = (ch * m..(ch + 1) * m).map(|s| y[so + s]).sum();
        let flag = topo.wires() * wd::N + ch;
        let taut = disc[flag] > 0.5;
        let tension = match ctx.load {
            Load::Joint(j) => {
                let xg = if ch == 0 {
                    j.moment_arm * y[jo]
                } else {
                    -j.moment_arm * y[jo]
                };
                let f0 = joint_pretension(j, ctx.load_scale, ch);
                Some(f0 + j.tendon_stiffness * (x - xg))
            }
            Load::Blocked | Load::Prescribed { .. } => None,
            law => law.law(x, ctx.load_scale).map(|(f, _)| f),
        };
        match tension {
            Some(f) => {
                // A law at exactly zero tension (a spring without preload at rest) holds the chain.
                if f >= 0.0 {
                    if !taut {
                        y[co + ch] = f;
                        modified = true;
                    }
                    disc[flag] = 1.0;
                } else {
                    modified |= taut || y[co + ch] != 0.0;
                    y[co + ch] = 0.0;
                    disc[flag] = 0.0;
                }
            }
            None => {
                let xg = match ctx.load {
                    Load::Prescribed { t: ts, x: xs } => interp_hold(ts, xs, t).0,
                    _ => 0.0,
                };
                if taut && y[co + ch] < 0.0 {
                    y[co + ch] = 0.0;
                    disc[flag] = 0.0;
                    modified = true;
                } else if !taut && x >= xg {
                    disc[flag] = 1.0;
                    modified = true;
                }
            }
        }
    }
    modified
}

/// How close (rad) to its frontier a wire counts as having reached it in the adaptive solver.
/// Without it, a wire that a step-end projection (a neighbour going slack, the SDS
/// re-equilibrated) leaves a hair behind its frontier made the solver land on it again and again
/// with steps of a few ns (about 1.5 % of scattered 4 x 4 AMMs exhausted their step budget while
/// cooling); the ground re-covered is below 1e-6 of the transformation. RK4 uses none: a first
/// stage counted as beyond while the others are not overshoots the end of the band.
pub(crate) const FRONT_TOLERANCE: f64 = 1e-6;

/// Smallest miss of the branch curve that [`snap_to_branch`] applies. Infinite for now: applied
/// at finite thresholds, the snap interacted with the elastic re-equilibration of scattered SDSs
/// in series (strokes beyond or short of eps_r L0), so only its frontier update is active.
/// Known limit left by this: a transformation skipped by a sudden stress jump is not recovered
/// (a set that alone takes its SDS's load can stop at xi ~ 0.005 instead of 0).
const SNAP_THRESHOLD: f64 = f64::INFINITY;

/// Keep a wire on its branch curve `xi(phi)` (or `xi(psi)`): the rate form integrates the
/// derivative of that curve and misses the part of a transformation that a sudden stress change
/// (a neighbour going slack, a load transfer) or a re-anchoring past the band's end skips. The
/// missing transformation is applied at once, with its latent heat, its transformation strain
/// and its energy, so the invariants hold; it only ever moves xi the way the branch goes.
/// Returns whether the wire changed.
fn snap_to_branch(c: &WireConsts, y: &mut [f64], disc: &mut [f64]) -> bool {
    let (t, xi, sig) = (y[wv::T], y[wv::XI], y[wv::SIG]);
    let (angle_r, xi_r, front) = (disc[wd::ANGLE], disc[wd::XI_R], disc[wd::FRONT]);
    let cooling = disc[wd::BRANCH] > 0.5;
    let target = if cooling {
        let psi = (c.a_m * (t - c.m_f) + c.b_m * sig).clamp(0.0, PI);
        if psi >= front {
            return false;
        }
        disc[wd::FRONT] = psi;
        if SNAP_THRESHOLD == f64::INFINITY {
            // No miss is ever applied (see [`SNAP_THRESHOLD`]): the state is finite here, so
            // the target below is too; only the frontier update above is active.
            return false;
        }
        let norm = 1.0 - angle_r.cos();
        if norm > 1e-12 {
            1.0 - (1.0 - xi_r) * (1.0 - psi.cos()) / norm
        } else if psi <= 0.0 {
            1.0
        } else {
            xi
        }
        .max(xi)
    } else {
        let phi = (c.a_a * (t - c.a_s) + c.b_a * sig).clamp(0.0, PI);
        if phi <= front {
            return false;
        }
        disc[wd::FRONT] = phi;
        if SNAP_THRESHOLD == f64::INFINITY {
            return false;
        }
        let norm = 1.0 + angle_r.cos();
        if norm > 1e-12 {
            xi_r * (1.0 + phi.cos()) / norm
        } else if phi >= PI {
            0.0
        } else {
            xi
        }
        .min(xi)
    };
    // Only a real miss is applied: the ordinary integration error (far below this) is left to
    // the integrator, whose accuracy a projection every step would spoil.
    let delta = target.clamp(0.0, 1.0) - xi;
    if delta.abs() < SNAP_THRESHOLD {
        return false;
    }
    let g = if cooling {
        0.0
    } else {
        (c.fatigue + c.trip * (sig * c.inv_bearing - 1.0).max(0.0)).min(1.0)
    };
    y[wv::XI] += delta;
    y[wv::T] += c.latent_over_c * delta;
    // The frontier stays at the angle the wire has transformed to: the latent heat and the
    // stress change of the snap move it back along its band, and it must re-cover that ground
    // before transforming further (moving the frontier with it would snap again every step).
    y[wv::E_LAT] -= c.latent_energy * delta;
    y[wv::EPS_P] += c.eps_r * g * (-delta).max(0.0);
    if disc[wd::TAUT] > 0.5 {
        y[wv::SIG] -= (c.e_a + xi * c.de) * c.eps_r * (1.0 - g) * delta;
    } else {
        y[wv::EPS] += c.eps_r * (1.0 - g) * delta;
    }
    true
}

/// After a wire of SDS `s` went slack or took load again inside a step, its taut wires no
/// longer carry exactly the chain's tension. Shift the SDS's contraction elastically (phase and
/// temperature untouched) so that they do again: the instantaneous elastic response the step
/// could not resolve.
fn restore_equilibrium(ctx: &SystemCtx, s: usize, y: &mut [f64], disc: &[f64]) {
    let topo = &ctx.topo;
    let wps = topo.wires_per_sds();
    let (so, co) = (topo.sds_offset(), topo.chain_offset());
    let chain = s / topo.sds_per_chain;
    let (mut tension, mut stiffness) =
        (-ctx.silicone_stiffness * y[so + s], ctx.silicone_stiffness);
    for w in s * wps..(s + 1) * wps {
        if disc[w * wd::N + wd::TAUT] > 0.5 {
            let c = &ctx.consts[w];
            let b = w * wv::N;
            tension += c.area * y[b + wv::SIG];
            stiffness += c.area * (c.e_a + y[b + wv::XI] * c.de) / c.length;
        }
    }
    if stiffness <= 0.0 {
        return;
    }
    // The load answers the shift with its own stiffness (a held chain answers with its force).
    let x_chain: f64 = (chain * topo.sds_per_chain..(chain + 1) * topo.sds_per_chain)
        .map(|k| y[so + k])
        .sum();
    let load_stiffness = match ctx.load {
        Load::Blocked | Load::Prescribed { .. } => {
            y[co + chain] = tension.max(0.0);
            return;
        }
        Load::Joint(j) => j.tendon_stiffness,
        law => law.law(x_chain, ctx.load_scale).map_or(0.0, |(_, k)| k),
    };
    if disc[topo.wires() * wd::N + chain] < 0.5 {
        // A slack chain carries nothing whatever the shift.
        let delta = tension / stiffness;
        y[so + s] += delta;
        shift_sds(ctx, s, delta, y, disc);
        return;
    }
    // The rest of the chain (the other SDSs in series with the load) yields elastically.
    let sds_stiffness = |o: usize, y: &[f64]| -> f64 {
        let mut k = ctx.silicone_stiffness;
        for w in o * wps..(o + 1) * wps {
            if disc[w * wd::N + wd::TAUT] > 0.5 {
                let c = &ctx.consts[w];
                k += c.area * (c.e_a + y[w * wv::N + wv::XI] * c.de) / c.length;
            }
        }
        k.max(K_FLOOR)
    };
    let others = (chain * topo.sds_per_chain..(chain + 1) * topo.sds_per_chain).filter(|&o| o != s);
    let rest_stiffness = if load_stiffness > 0.0 {
        1.0 / (1.0 / load_stiffness
            + others
                .clone()
                .map(|o| 1.0 / sds_stiffness(o, y))
                .sum::<f64>())
    } else {
        0.0
    };
    let delta = (tension - y[co + chain]) / (stiffness + rest_stiffness);
    let extra = rest_stiffness * delta;
    y[co + chain] += extra;
    y[so + s] += delta;
    shift_sds(ctx, s, delta, y, disc);
    if extra != 0.0 {
        for o in others {
            let stretch = -extra / sds_stiffness(o, y);
            y[so + o] += stretch;
            shift_sds(ctx, o, stretch, y, disc);
        }
    }
}

/// Shorten the taut wires of SDS `s` elastically by `delta` (m) of extra contraction.
fn shift_sds(ctx: &SystemCtx, s: usize, delta: f64, y: &mut [f64], disc: &[f64]) {
    let wps = ctx.topo.wires_per_sds();
    for w in s * wps..(s + 1) * wps {
        if disc[w * wd::N + wd::TAUT] > 0.5 {
            let c = &ctx.consts[w];
            let b = w * wv::N;
            y[b + wv::EPS] -= delta / c.length;
            y[b + wv::SIG] -= (c.e_a + y[b + wv::XI] * c.de) * delta / c.length;
        }
    }
}

/// Tendon pretension of chain `ch` at theta = 0, so that the joint starts at rest: the chain on
/// the side the foot's weight and the load torque pull away from carries them on top of the preload.
pub fn joint_pretension(j: &crate::load::Joint, load_scale: f64, ch: usize) -> f64 {
    let net = (j.gravity_torque + load_scale * j.load_torque) / j.moment_arm;
    match ch {
        0 => j.tendon_preload + net.max(0.0),
        _ => j.tendon_preload + (-net).max(0.0),
    }
}

/// [`project`] over lanes of systems for the common step end where nothing discrete happens
/// (no chain or wire going slack or taking load, no SDS without a taut wire): then it only
/// clamps xi, advances the active branch's frontier and the peak temperature, as [`project`]
/// does. Returns the lanes where something else happens, which it leaves untouched for
/// [`project`] on each. Not for joints or prescribed loads. The state must be finite.
pub(crate) fn project_quiet<R: Real>(ctx: &SystemCtxOf<R>, y: &mut [R], disc: &mut [R]) -> R::Mask {
    let s = R::splat;
    let topo = &ctx.topo;
    let nw = ctx.consts.len();
    let wps = topo.wires_per_sds();
    let (yw_all, y_rest) = y.split_at_mut(nw * wv::N);
    let (dw_all, d_rest) = disc.split_at_mut(nw * wd::N);
    let mut event = R::mask(false);
    // Chains: slack, or under a negative tension.
    let m = topo.sds_per_chain;
    let (y_sds, y_tail) = y_rest.split_at(topo.sds());
    for ch in 0..topo.chains {
        event = R::or(event, y_tail[ch].lt(s(0.0)));
        event = R::or(event, R::not(d_rest[ch].gt(s(0.5))));
        let mut x = s(0.0);
        for &xs in &y_sds[ch * m..(ch + 1) * m] {
            x += xs;
        }
        match ctx.load {
            Load::Blocked => {}
            law => {
                let f = R::from_fn(|l| {
                    law.law(x.lane(l), ctx.load_scale.lane(l))
                        .map_or(f64::NAN, |(f, _)| f)
                });
                event = R::or(event, R::not(f.ge(s(0.0))));
            }
        }
    }
    // Wires going slack or taking load; SDSs without a taut wire.
    let per_sds = ctx
        .consts
        .chunks_exact(wps)
        .zip(yw_all.chunks_exact(wps * wv::N))
        .zip(dw_all.chunks_exact(wps * wd::N))
        .zip(y_sds);
    for (((cs, ys), ds), &x_s) in per_sds {
        let mut any_taut = R::mask(false);
        for ((c, yw), dw) in cs
            .iter()
            .zip(ys.chunks_exact(wv::N))
            .zip(ds.chunks_exact(wd::N))
        {
            let taut = dw[wd::TAUT].gt(s(0.5));
            event = R::or(event, R::and(taut, yw[wv::SIG].lt(s(0.0))));
            let eps_geo = c.eps_r - x_s / c.length;
            event = R::or(event, R::and(R::not(taut), eps_geo.ge(yw[wv::EPS])));
            any_taut = R::or(any_taut, taut);
        }
        if ctx.silicone_stiffness <= 0.0 {
            event = R::or(event, R::not(any_taut));
        }
    }
    // The rest of the lanes: what `project` does to a wire when nothing else happens.
    let quiet = R::not(event);
    let clamp = |v: R, hi: f64| R::select(v.lt(s(0.0)), s(0.0), R::select(v.gt(s(hi)), s(hi), v));
    let wires = ctx
        .consts
        .iter()
        .zip(yw_all.chunks_exact_mut(wv::N))
        .zip(dw_all.chunks_exact_mut(wd::N));
    for ((c, yw), dw) in wires {
        let xi = yw[wv::XI];
        yw[wv::XI] = R::select(quiet, clamp(xi, 1.0), xi);
        let (t, sig) = (yw[wv::T], yw[wv::SIG]);
        let cooling = dw[wd::BRANCH].gt(s(0.5));
        let front = dw[wd::FRONT];
        let psi = clamp(c.a_m * (t - c.m_f) + c.b_m * sig, PI);
        let phi = clamp(c.a_a * (t - c.a_s) + c.b_a * sig, PI);
        let advanced = R::select(
            cooling,
            R::select(psi.lt(front), psi, front),
            R::select(phi.gt(front), phi, front),
        );
        dw[wd::FRONT] = R::select(quiet, advanced, front);
        dw[wd::PEAK] = R::select(quiet, dw[wd::PEAK].max(t), dw[wd::PEAK]);
    }
    event
}
