//! The right-hand side of one system: branch sensitivities per wire, the closed-form solve of
//! the SDSs' contraction rates and the chain's tension rate against its load, the wires' rates
//! and the joint.

use super::electrical::{heat_per_wire, thermal, wire_heat};
use super::{ScratchOf, StepDriveOf, SystemCtxOf, K_FLOOR};
use crate::load::Load;
use crate::num::Real;
use crate::params::WireConstsOf;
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
/// 2e-18, relative accuracy kept near 0), no branches, no libm call. Its inner polynomial in
/// `z = r^2` is evaluated by Estrin's scheme (pairs, then pairs of pairs by `z^2`, `z^4`,
/// `z^8`): a chain of 10 dependent operations where Horner's rule has 21, for 3 more
/// multiplications. A transforming wire's rates wait on it, and an out-of-order window that
/// holds less than one wire's stage (AMD Zen 1: 192 entries, each 256-bit operation two) cannot
/// hide Horner's chain behind other work: the transforming phase of the race ran 1.12-1.15x
/// faster there (docs/DEVELOPING.md, Performance).
#[inline(always)]
pub(crate) fn sin_quarter<R: Real>(r: R) -> R {
    let s = R::splat;
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let a0 = s(S3) + s(S5) * z;
    let a1 = s(S7) + s(S9) * z;
    let a2 = s(S11) + s(S13) * z;
    let a3 = s(S15) + s(S17) * z;
    let a4 = s(S19) + s(S21) * z;
    let b0 = a0 + a1 * z2;
    let b1 = a2 + a3 * z2;
    let p = (b0 + b1 * z4) + a4 * z8;
    r + r * z * p
}

/// `sin(x)` for `x` in [0, pi] (folded onto [0, pi/2]), absolute error at most 3.3e-16.
#[inline(always)]
pub(crate) fn sin_band<R: Real>(x: R) -> R {
    sin_quarter(x.min(R::splat(PI) - x))
}

/// How many of a wire's values, from the first ([`wv::T`], [`wv::XI`], [`wv::EPS`], [`wv::SIG`]),
/// the right-hand side reads; the others (the energy counters and the plastic strain) are
/// integrals of its rates, so a stage's trial state can leave them out.
pub(crate) const READ_PER_WIRE: usize = 4;

/// Which branch the lanes of a wire are on: all heating, all cooling, or some of each.
const HEATING: u8 = 0;
const COOLING: u8 = 1;
const MIXED: u8 = 2;

/// `cool` on the cooling branch, `heat` on the heating one, per lane (`B`: [`HEATING`],
/// [`COOLING`] or [`MIXED`]).
#[inline(always)]
fn on_branch<R: Real, const B: u8>(cooling: R::Mask, cool: R, heat: R) -> R {
    match B {
        HEATING => heat,
        COOLING => cool,
        _ => R::select(cooling, cool, heat),
    }
}

/// A wire's Liang-Rogers sensitivities `(lT, lS)` and whether it transforms, with every lane on
/// the branch `B` says (`cooling` per lane for [`MIXED`]). On
/// one branch, `sign * x` (sign -1 cooling, +1 heating) is `-x` or `x` exactly, so its compares
/// are the compares of `x`: the same truth values without the multiplications and selects.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn branch_terms<R: Real, const B: u8>(
    c: &WireConstsOf<R>,
    t_w: R,
    sig: R,
    dw: &[R],
    q: R,
    cooling: R::Mask,
    tolerance: f64,
) -> (R, R, R::Mask) {
    let s = R::splat;
    let a = on_branch::<R, B>(cooling, c.a_m, c.a_a);
    let bb = on_branch::<R, B>(cooling, c.b_m, c.b_a);
    let origin = on_branch::<R, B>(cooling, c.m_f, c.a_s);
    let ang = a * (t_w - origin) + bb * sig;
    // Transform only beyond the branch's frontier (in the branch's direction: sign * gap >=
    // -tolerance) and while heating on the heating branch, cooling on the cooling one: a wire
    // re-heated after a pause does not re-transform ground it already covered.
    let gap = ang - dw[wd::FRONT];
    let (heading, beyond) = match B {
        HEATING => (q.gt(s(0.0)), gap.ge(s(-tolerance))),
        COOLING => (q.lt(s(0.0)), s(tolerance).ge(gap)),
        _ => {
            let sign = R::select(cooling, s(-1.0), s(1.0));
            ((sign * q).gt(s(0.0)), (sign * gap).ge(s(-tolerance)))
        }
    };
    let active = R::and(
        R::and(heading, beyond),
        R::and(ang.gt(s(0.0)), ang.lt(s(PI))),
    );
    let coef = dw[wd::COEF];
    let dxi = R::choose(
        active,
        #[inline(always)]
        || coef * sin_band(ang),
        || s(0.0),
    );
    (a * dxi, bb * dxi, active)
}

/// The unrecoverable share `g` of a wire's recovery (docs/model.md, Bearing capacity): on the
/// heating branch only.
#[inline(always)]
fn unrecoverable_share<R: Real>(c: &WireConstsOf<R>, sig: R, cooling: R::Mask) -> R {
    // (x - 1 is never -0, so at_least and at_most are max and min here)
    #[inline(always)]
    fn bearing<R: Real>(c: &WireConstsOf<R>, sig: R) -> R {
        let s = R::splat;
        (c.fatigue + c.trip * (sig * c.inv_bearing - s(1.0)).at_least(s(0.0))).at_most(s(1.0))
    }
    R::choose(
        cooling,
        || R::splat(0.0),
        #[inline(always)]
        || bearing(c, sig),
    )
}

/// Derivatives of one system's state at time `t` (the system is autonomous between
/// breakpoints: time enters only through `drive`).
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn rhs<R: Real>(
    ctx: &SystemCtxOf<R>,
    _t: f64,
    y: &[R],
    disc: &[R],
    drive: &StepDriveOf<R>,
    dy: &mut [R],
    sc: &mut ScratchOf<R>,
) {
    if heat_per_wire(ctx) {
        rhs_body::<R, true>(ctx, y, disc, drive, dy, sc);
    } else {
        thermal(ctx, y, drive, sc);
        rhs_body::<R, false>(ctx, y, disc, drive, dy, sc);
    }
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
    rhs_body::<R, false>(ctx, y, disc, drive, dy, sc);
}

/// The right-hand side; with `HEAT` the thermal part of each wire first, in the same loop
/// (only where [`heat_per_wire`] holds).
#[inline(always)] // inlined into each instruction set of crate::dispatch
fn rhs_body<R: Real, const HEAT: bool>(
    ctx: &SystemCtxOf<R>,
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
    for (sds, ((((cs, ys), ds), ws), (inv_k, b_out))) in per_sds.enumerate() {
        let (mut k_s, mut b_s) = (s(ctx.silicone_stiffness), s(0.0));
        let wires = cs
            .iter()
            .zip(ys.chunks_exact(wv::N))
            .zip(ds.chunks_exact(wd::N))
            .zip(ws.iter_mut());
        for (j, (((c, yw), dw), sw)) in wires.enumerate() {
            if HEAT {
                // One strand per channel: wire w is channel w.
                let w = sds * wps + j;
                let i = drive.level[w];
                wire_heat(c, yw, i * i * drive.factor[w], sw);
            }
            let (t_w, xi, sig) = (yw[wv::T], yw[wv::XI], yw[wv::SIG]);
            let cooling = dw[wd::BRANCH].gt(half);
            let (q, tol) = (sw.q, drive.front_tolerance);
            // Every lane on the same branch (the usual case) needs none of the selects.
            let (lt, ls, active) = if !R::any(cooling) {
                branch_terms::<R, HEATING>(c, t_w, sig, dw, q, cooling, tol)
            } else if R::all(cooling) {
                branch_terms::<R, COOLING>(c, t_w, sig, dw, q, cooling, tol)
            } else {
                branch_terms::<R, MIXED>(c, t_w, sig, dw, q, cooling, tol)
            };
            let e_mod = c.e_a + xi * c.de;
            let taut = dw[wd::TAUT];
            sw.e_mod = e_mod;
            sw.transforming = R::any(active);
            if sw.transforming {
                let g = unrecoverable_share(c, sig, cooling);
                let e_tr = c.eps_r * (s(1.0) - g);
                let inv_d = s(1.0) / (s(1.0) - lt * c.latent_over_c + ls * e_mod * e_tr);
                (sw.lt, sw.ls, sw.g, sw.e_tr, sw.inv_d) = (lt, ls, g, e_tr, inv_d);
                k_s += taut * c.area_over_length * e_mod * (s(1.0) - e_tr * e_mod * ls * inv_d);
                b_s += taut * c.area * e_tr * e_mod * lt * q * inv_d;
            } else {
                // Not transforming: lt and ls are zeros, so the lines above give inv_d = 1,
                // the stiffness term times 1 and a zero drive term (b_s, a sum from +0, is
                // never -0), bit for bit wherever the rates are finite; the second pass
                // leaves out the transformation terms.
                k_s += taut * c.area_over_length * e_mod;
            }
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
            let (e, q) = (sw.e_mod, sw.q);
            dyw[wv::E_EL] = sw.power;
            dyw[wv::E_LOSS] = sw.loss;
            if !sw.transforming {
                // No lane transforms: xi' is a zero, and so are the latent and the plastic
                // rates, so T' = q + 0 and sigma' = E (eps' - 0) exactly. The zeros' signs
                // (from those of q and the contraction rate in the full lines below) are left
                // out: RK4 adds them to state values, and x + 0 is x for every x but -0,
                // which xi, the counters and the plastic strain never are (they start at +0
                // or above, and a sum is -0 only of two -0).
                let epsdot = R::choose(
                    taut,
                    #[inline(always)]
                    || -xd * c.inv_length,
                    || s(0.0),
                );
                dyw[wv::T] = q;
                dyw[wv::XI] = s(0.0);
                dyw[wv::EPS] = epsdot;
                dyw[wv::SIG] = e * epsdot;
                dyw[wv::E_LAT] = s(0.0);
                dyw[wv::EPS_P] = s(0.0);
                continue;
            }
            let (lt, ls, inv_d, et) = (sw.lt, sw.ls, sw.inv_d, sw.e_tr);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{WireConsts, WireParams, P};
    use crate::system::{anchor_coef, Scratch, StepDrive, SystemCtx};
    use crate::topology::Topology;

    /// One SDS of four wires, three taut and transforming on heating, one slack.
    fn system(p: &WireParams) -> (Topology, Vec<f64>, Vec<f64>) {
        let topo = Topology::new(1, 1, 4, 1).unwrap();
        let mut y = vec![0.0; topo.n_state()];
        let mut disc = vec![0.0; topo.n_disc()];
        for w in 0..4 {
            let (yw, dw) = (&mut y[w * wv::N..], &mut disc[w * wd::N..]);
            yw[wv::T] = 0.5 * (p.get(P::As) + p.get(P::Af)) + 2.0 + 0.5 * w as f64;
            yw[wv::XI] = 0.7;
            yw[wv::EPS] = 0.03;
            yw[wv::SIG] = if w == 3 { 0.0 } else { 1e7 };
            dw[wd::TAUT] = if w == 3 { 0.0 } else { 1.0 };
            dw[wd::XI_R] = 1.0;
            dw[wd::COEF] = anchor_coef(false, 0.0, 1.0);
        }
        let rest = 4 * wv::N;
        y[rest] = 1e-3; // the SDS's contraction
        y[rest + 1] = 2.0; // the chain's tension
        disc[4 * wd::N] = 1.0; // the chain is taut
        (topo, y, disc)
    }

    fn rates(topo: Topology, consts: &[WireConsts], y: &[f64], disc: &[f64]) -> Vec<f64> {
        let load = Load::Spring {
            stiffness: 500.0,
            preload: 0.0,
        };
        let ctx = SystemCtx::bare(topo, consts, &load);
        let (level, factor) = ([2.0; 4], [1.0; 4]);
        let drive = StepDrive {
            level: &level,
            factor: &factor,
            load_rate: 0.0,
            front_tolerance: 0.0,
        };
        let mut dy = vec![0.0; y.len()];
        rhs(
            &ctx,
            0.0,
            y,
            disc,
            &drive,
            &mut dy,
            &mut Scratch::new(&topo),
        );
        dy
    }

    /// The trial states of RK4 leave out a wire's values past READ_PER_WIRE: the rates do
    /// not depend on them (bit for bit), while they do on each value before.
    #[test]
    fn the_rates_read_only_the_first_values_of_a_wire() {
        let p = WireParams::table_a1();
        let consts = vec![WireConsts::new(&p); 4];
        let (topo, y, disc) = system(&p);
        let base = rates(topo, &consts, &y, &disc);
        assert!(
            base[wv::XI] < 0.0 && base[3 * wv::N + wv::XI] < 0.0,
            "transforming"
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for v in 0..wv::N {
            let mut moved = y.clone();
            for w in 0..4 {
                moved[w * wv::N + v] = moved[w * wv::N + v] * 1.01 + 0.5;
            }
            let dy = rates(topo, &consts, &moved, &disc);
            assert_eq!(bits(&dy) == bits(&base), v >= READ_PER_WIRE, "value {v}");
        }
    }

    /// The polynomial sine against libm's: within two units in the last place of 1 over the
    /// quarter period and the folded half period (Estrin's order of the sums reaches 1.5 there,
    /// against an exact sine in 40-digit arithmetic; Horner's rule 1.0), relative accuracy kept
    /// near 0 (where the kinetics' rates start), and exact at the ends. A wrong coefficient
    /// from `S3` to `S19` moves it by 4e-14 or more (`S21` alone weighs 2.6e-16 at pi/2).
    #[test]
    fn the_polynomial_sine_is_libm_within_two_ulps() {
        let n = 200_000;
        let (mut quarter, mut band, mut near_0) = (0.0_f64, 0.0_f64, 0.0_f64);
        for i in 0..=n {
            let x = PI * i as f64 / n as f64;
            band = band.max((sin_band(x) - x.sin()).abs());
            if x <= 0.5 * PI {
                quarter = quarter.max((sin_quarter(x) - x.sin()).abs());
            }
            if x > 0.0 && x < 0.1 {
                near_0 = near_0.max((sin_quarter(x) / x.sin() - 1.0).abs());
            }
        }
        for (what, worst) in [
            ("quarter", quarter),
            ("band", band),
            ("relative near 0", near_0),
        ] {
            assert!(worst <= 2.0 * f64::EPSILON, "{what}: {worst:e}");
        }
        assert_eq!(sin_quarter(0.0_f64), 0.0);
        assert!((sin_quarter(0.5 * PI) - 1.0).abs() <= f64::EPSILON);
        // a tiny angle is its own sine (the band's first steps)
        assert_eq!(sin_quarter(1e-9_f64), 1e-9);
    }
}
