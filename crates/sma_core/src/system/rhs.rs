//! The right-hand side of one system: branch sensitivities per wire, the closed-form solve of
//! the SDSs' contraction rates and the chain's tension rate against its load, the wires' rates
//! and the joint.

use super::electrical::thermal;
use super::{ScratchOf, StepDriveOf, SystemCtxOf, K_FLOOR};
use crate::load::Load;
use crate::num::Real;
use crate::topology::{wd, wv};
use std::f64::consts::PI;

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
pub(crate) fn sin_quarter<R: Real>(r: R) -> R {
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
pub(crate) fn sin_band<R: Real>(x: R) -> R {
    sin_quarter(x.min(R::splat(PI) - x))
}

/// Derivatives of one system's state at time `t` (the system is autonomous between
/// breakpoints: time enters only through `drive`).
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn rhs<R: Real>(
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
#[inline(always)] // inlined into each instruction set of crate::dispatch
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
            let dxi = R::choose(
                active,
                #[inline(always)]
                || coef * sin_band(ang),
                || s(0.0),
            );
            let lt = a * dxi;
            let ls = bb * dxi;
            let g = R::choose(
                cooling,
                || s(0.0),
                #[inline(always)]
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
            Load::Prescribed { .. } => -(drive.load_rate + c_sum) / s_sum,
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
                let k = law.law_of(x, ctx.load_scale).map_or(s(0.0), |(_, k)| k);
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
                #[inline(always)]
                || {
                    let epsdot = -xd * c.inv_length;
                    let xidot = (lt * q + ls * e * epsdot) * inv_d;
                    (xidot, epsdot, e * (epsdot - et * xidot))
                },
                #[inline(always)]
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
