//! What happens to a system between two steps: the band ends (a wire that reached the end of
//! its band, or a step that carried xi past 0 or 1, ends exactly there, with the strain, stress
//! and latent heat of the transformation), frontiers and peak temperatures advanced, wires and
//! chains going slack or taking load again, an SDS without a taut wire re-tautened, the
//! elastic re-equilibration that follows and the band ends it brings wires to (all of it in
//! [`project`]; [`project_quiet`] is the common case over lanes).

use super::branch::advance_frontier;
use super::{SystemCtx, SystemCtxOf, K_FLOOR};
use crate::load::{interp_hold, Load};
use crate::num::Real;
use crate::params::{WireConsts, WireConstsOf};
use crate::topology::{wd, wv};
use std::f64::consts::PI;

/// After a step: bring the wires to their band ends, let wires go slack or take load again,
/// re-tauten an SDS with no taut wire, and let chains go slack or take load again. Returns
/// whether anything the right-hand side reads changed (the peak temperatures aside).
pub(crate) fn project(ctx: &SystemCtx, t: f64, y: &mut [f64], disc: &mut [f64]) -> bool {
    /// The fraction a wire must have after a step (`front` is its frontier before the step): the
    /// band's end value once its angle has reached the end of the band from inside it (the closed
    /// form of the branch is 0 at phi = pi heating, 1 at psi = 0 cooling, whatever the rate form
    /// integrated), and never beyond 0 or 1. Also whether the branch is exhausted there (its
    /// fraction at the end value: nothing is left to transform).
    fn band_target(c: &WireConsts, yw: &[f64], dw: &[f64], front: f64) -> (f64, bool) {
        let xi = yw[wv::XI];
        let cooling = dw[wd::BRANCH] > 0.5;
        let reached_end = dw[wd::COEF] != 0.0
            && if cooling {
                front > 0.0 && c.psi(yw[wv::T], yw[wv::SIG]) <= 0.0
            } else {
                front < PI && c.phi(yw[wv::T], yw[wv::SIG]) >= PI
            };
        let end = if cooling { 1.0 } else { 0.0 };
        if reached_end || (cooling && xi > 1.0) || (!cooling && xi < 0.0) {
            (end, true)
        } else {
            (xi.clamp(0.0, 1.0), false)
        }
    }

    /// Transform wire `c` by `dxi` at once, as the rate form would at a fixed contraction: its
    /// latent heat (temperature and counter), the unrecoverable part, and the transformation strain,
    /// as stress if it is taut (the SDS is re-equilibrated afterwards), as length if it is slack.
    fn transform_at_once(c: &WireConsts, yw: &mut [f64], dw: &[f64], dxi: f64) {
        let cooling = dw[wd::BRANCH] > 0.5;
        let sig = yw[wv::SIG];
        let g = if cooling {
            0.0
        } else {
            (c.fatigue + c.trip * (sig * c.inv_bearing - 1.0).max(0.0)).min(1.0)
        };
        let e_tr = c.eps_r * (1.0 - g);
        let xi_mid = yw[wv::XI] + 0.5 * dxi;
        yw[wv::XI] += dxi;
        yw[wv::T] += c.latent_over_c * dxi;
        yw[wv::E_LAT] -= c.latent_energy * dxi;
        yw[wv::EPS_P] = (yw[wv::EPS_P] - c.eps_r * g * dxi).max(0.0);
        if dw[wd::TAUT] > 0.5 {
            yw[wv::SIG] -= (c.e_a + xi_mid * c.de) * e_tr * dxi;
        } else {
            yw[wv::EPS] += e_tr * dxi;
        }
    }

    /// Bring wire `c` to its band end if it reached it ([`band_target`]), transforming the
    /// difference at once; whether its fraction moved (`modified` is raised with it, and when
    /// the branch is exhausted and its frontier moves to the band's end).
    fn settle_band_end(
        c: &WireConsts,
        yw: &mut [f64],
        dw: &mut [f64],
        modified: &mut bool,
    ) -> bool {
        let (target, exhausted) = band_target(c, yw, dw, dw[wd::FRONT]);
        let moved = target != yw[wv::XI];
        if moved {
            transform_at_once(c, yw, dw, target - yw[wv::XI]);
            *modified = true;
        }
        if exhausted {
            // Ahead of its angle (integration error), the fraction reached the end of the
            // band first: the branch has nothing left, so its frontier is the band's end
            // and it transforms no further (without this, every later step would carry xi
            // past the end again).
            let band_end = if dw[wd::BRANCH] > 0.5 { 0.0 } else { PI };
            *modified |= dw[wd::FRONT] != band_end;
            dw[wd::FRONT] = band_end;
        }
        moved
    }

    let mut modified = false;
    let topo = &ctx.topo;
    let wps = topo.wires_per_sds();
    let so = topo.sds_offset();
    let co = topo.chain_offset();
    let mut rebalanced = false;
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
            if settle_band_end(c, yw, dw, &mut modified) {
                // A taut wire's stress moved: its SDS is re-equilibrated below.
                changed |= dw[wd::TAUT] > 0.5;
            }
            advance_frontier(c, yw, dw);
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
            rebalanced = true;
        }
    }
    // A re-equilibration shifts the stress of every taut wire of its SDS (and of the SDSs in
    // series with it): when parallel wires trade the load (one finishing its band or going
    // slack), a heated wire's stress falls and its angle can pass the end of its band after its
    // check above. Bring such wires to their band end too, and re-equilibrate again, until none
    // is left: each wire ends its band at most once (its frontier is then the band's end), so
    // this stops.
    while rebalanced {
        rebalanced = false;
        for s in 0..topo.sds() {
            let mut changed = false;
            let wires = ctx.consts[s * wps..(s + 1) * wps]
                .iter()
                .zip(y[s * wps * wv::N..(s + 1) * wps * wv::N].chunks_exact_mut(wv::N))
                .zip(disc[s * wps * wd::N..(s + 1) * wps * wd::N].chunks_exact_mut(wd::N));
            for ((c, yw), dw) in wires {
                if settle_band_end(c, yw, dw, &mut modified) {
                    changed |= dw[wd::TAUT] > 0.5;
                }
            }
            if changed {
                restore_equilibrium(ctx, s, y, disc);
                rebalanced = true;
            }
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
/// (no chain or wire going slack or taking load, no SDS without a taut wire, no wire at a band
/// end): then it only advances the active branch's frontier and the peak temperature, as
/// [`project`] does. Returns the lanes where something else happens, which it leaves untouched for
/// [`project`] on each. The state must be finite. `held_at` is, per lane, the contraction at
/// which a blocked or prescribed chain takes load at the step's end (0 when blocked; other
/// loads do not read it).
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn project_quiet<R: Real>(
    ctx: &SystemCtxOf<R>,
    y: &mut [R],
    disc: &mut [R],
    held_at: R,
) -> R::Mask {
    #[inline(always)]
    fn clamp<R: Real>(v: R, hi: f64) -> R {
        R::select(
            v.lt(R::splat(0.0)),
            R::splat(0.0),
            R::select(v.gt(R::splat(hi)), R::splat(hi), v),
        )
    }
    // A wire that reached the end of its band from inside it, on either branch.
    #[inline(always)]
    fn cool_end<R: Real>(c: &WireConstsOf<R>, t: R, sig: R, front: R) -> R::Mask {
        let s = R::splat;
        R::and(front.gt(s(0.0)), s(0.0).ge(c.psi(t, sig)))
    }
    #[inline(always)]
    fn heat_end<R: Real>(c: &WireConstsOf<R>, t: R, sig: R, front: R) -> R::Mask {
        let s = R::splat;
        R::and(s(PI).gt(front), c.phi(t, sig).ge(s(PI)))
    }
    // The frontier advanced to the band angle where that lies beyond it, on either branch.
    #[inline(always)]
    fn cool_front<R: Real>(c: &WireConstsOf<R>, t: R, sig: R, front: R) -> R {
        let psi = clamp(c.psi(t, sig), PI);
        R::select(psi.lt(front), psi, front)
    }
    #[inline(always)]
    fn heat_front<R: Real>(c: &WireConstsOf<R>, t: R, sig: R, front: R) -> R {
        let phi = clamp(c.phi(t, sig), PI);
        R::select(phi.gt(front), phi, front)
    }
    let s = R::splat;
    let topo = &ctx.topo;
    let nw = ctx.consts.len();
    let wps = topo.wires_per_sds();
    let (yw_all, y_rest) = y.split_at_mut(nw * wv::N);
    let (dw_all, d_rest) = disc.split_at_mut(nw * wd::N);
    let mut event = R::mask(false);
    // Chains: what `project` does to them. A taut chain stays taut while its tension (the
    // law's, or the state's for a held chain) is not negative. A slack chain stays slack while
    // it carries nothing and the law's tension is negative, or while a held chain's contraction
    // is short of where its load holds it (`held_at`): a slack antagonist stays quiet.
    let m = topo.sds_per_chain;
    let (y_sds, y_tail) = y_rest.split_at(topo.sds());
    for ch in 0..topo.chains {
        let tension = y_tail[ch];
        let taut = d_rest[ch].gt(s(0.5));
        event = R::or(event, tension.lt(s(0.0)));
        let mut x = s(0.0);
        for &xs in &y_sds[ch * m..(ch + 1) * m] {
            x += xs;
        }
        // Whether a chain under a law's tension `f` stays as it is (a NaN tension leaves a slack
        // chain slack and takes a taut one slack, as in `project`).
        #[inline(always)]
        fn law_stays<R: Real>(taut: R::Mask, tension: R, f: R) -> R::Mask {
            let s = R::splat;
            let holds = f.ge(s(0.0));
            R::select_mask(taut, holds, R::not(R::or(holds, tension.gt(s(0.0)))))
        }
        let stays = match ctx.load {
            Load::Blocked | Load::Prescribed { .. } => {
                R::select_mask(taut, R::mask(true), x.lt(held_at))
            }
            Load::Joint(j) => {
                // The tendon's tension, as `project` computes it.
                let theta = y_tail[topo.chains];
                let xg = if ch == 0 {
                    s(j.moment_arm) * theta
                } else {
                    s(-j.moment_arm) * theta
                };
                let f0 = R::from_fn(|l| joint_pretension(j, ctx.load_scale.lane(l), ch));
                law_stays(taut, tension, f0 + s(j.tendon_stiffness) * (x - xg))
            }
            law => {
                let f = law
                    .law_of(x, ctx.load_scale)
                    .map_or(s(f64::NAN), |(f, _)| f);
                law_stays(taut, tension, f)
            }
        };
        event = R::or(event, R::not(stays));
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
            // A band end: xi past 0 or 1, or a wire that reached the end of its band from
            // inside it without ending exactly there (`band_target`).
            let (t, xi, sig) = (yw[wv::T], yw[wv::XI], yw[wv::SIG]);
            let (cooling, front) = (dw[wd::BRANCH].gt(s(0.5)), dw[wd::FRONT]);
            // Every lane on the same branch (the usual case): that branch's angle only.
            let (at_end, off_end) = if !R::any(cooling) {
                (
                    heat_end(c, t, sig, front),
                    R::or(xi.gt(s(0.0)), xi.lt(s(0.0))),
                )
            } else if R::all(cooling) {
                (
                    cool_end(c, t, sig, front),
                    R::or(xi.gt(s(1.0)), xi.lt(s(1.0))),
                )
            } else {
                let end = R::select(cooling, s(1.0), s(0.0));
                (
                    R::select_mask(
                        cooling,
                        cool_end(c, t, sig, front),
                        heat_end(c, t, sig, front),
                    ),
                    R::or(xi.gt(end), xi.lt(end)),
                )
            };
            let reached_end = R::and(dw[wd::COEF].lt(s(0.0)), at_end);
            event = R::or(event, R::or(xi.lt(s(0.0)), xi.gt(s(1.0))));
            event = R::or(event, R::and(reached_end, off_end));
            let slack = R::not(taut);
            if R::any(slack) {
                let eps_geo = c.eps_r - x_s / c.length;
                event = R::or(event, R::and(slack, eps_geo.ge(yw[wv::EPS])));
            }
            any_taut = R::or(any_taut, taut);
        }
        if ctx.silicone_stiffness <= 0.0 {
            event = R::or(event, R::not(any_taut));
        }
    }
    // The rest of the lanes: what `project` does to a wire when nothing else happens.
    let quiet = R::not(event);
    let wires = ctx
        .consts
        .iter()
        .zip(yw_all.chunks_exact_mut(wv::N))
        .zip(dw_all.chunks_exact_mut(wd::N));
    for ((c, yw), dw) in wires {
        let (t, sig) = (yw[wv::T], yw[wv::SIG]);
        let cooling = dw[wd::BRANCH].gt(s(0.5));
        let front = dw[wd::FRONT];
        let advanced = if !R::any(cooling) {
            heat_front(c, t, sig, front)
        } else if R::all(cooling) {
            cool_front(c, t, sig, front)
        } else {
            R::select(
                cooling,
                cool_front(c, t, sig, front),
                heat_front(c, t, sig, front),
            )
        };
        dw[wd::FRONT] = R::select(quiet, advanced, front);
        dw[wd::PEAK] = R::select(quiet, dw[wd::PEAK].max(t), dw[wd::PEAK]);
    }
    event
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::Joint;
    use crate::params::WireParams;
    use crate::system::anchor_coef;
    use crate::topology::Topology;

    /// Cold, taut wires below their band (nothing for `project` to do to them), SDS contraction
    /// `x_s`, each chain with the tension `tension` and the flag `taut`.
    fn state(topo: &Topology, x_s: f64, tension: f64, taut: bool) -> (Vec<f64>, Vec<f64>) {
        let mut y = vec![0.0; topo.n_state()];
        let mut disc = vec![0.0; topo.n_disc()];
        for w in 0..topo.wires() {
            let (yw, dw) = (&mut y[w * wv::N..], &mut disc[w * wd::N..]);
            yw[wv::T] = 30.0 + w as f64;
            yw[wv::XI] = 1.0;
            yw[wv::EPS] = 0.04;
            yw[wv::SIG] = if taut { 2e6 } else { 0.0 };
            dw[wd::TAUT] = 1.0;
            dw[wd::XI_R] = 1.0;
            dw[wd::COEF] = anchor_coef(false, 0.0, 1.0);
            dw[wd::PEAK] = 25.0;
        }
        for s in 0..topo.sds() {
            y[topo.sds_offset() + s] = x_s;
        }
        for ch in 0..topo.chains {
            y[topo.chain_offset() + ch] = tension;
            disc[topo.wires() * wd::N + ch] = if taut { 1.0 } else { 0.0 };
        }
        (y, disc)
    }

    /// Wherever `project_quiet` finds a system quiet, it leaves it with the bits `project` gives
    /// it: for taut and slack chains under every kind of load, at tensions and contractions on
    /// both sides of where the chain changes. And the slack chains that stay slack are quiet.
    #[test]
    fn a_quiet_chain_gets_the_bits_of_project() {
        let p = WireParams::table_a1();
        let joint = Load::Joint(Joint {
            moment_arm: 0.01,
            inertia: 2e-4,
            damping: 5e-3,
            tendon_stiffness: 2e4,
            tendon_preload: 2.0,
            gravity_torque: 0.02,
            load_torque: 0.01,
            load_torque_slope: 0.05,
        });
        let loads = [
            Load::Spring {
                stiffness: 500.0,
                preload: -1.0,
            },
            Load::Constant { force: 0.0 },
            Load::Tabulated {
                x: vec![0.0, 1e-3, 3e-3],
                force: vec![-2.0, 0.5, 6.0],
            },
            joint,
            Load::Blocked,
            Load::Prescribed {
                t: vec![0.0, 1.0],
                x: vec![0.0, 2e-3],
            },
        ];
        let mut slack_quiet = vec![];
        for load in &loads {
            let topo = Topology::new(load.chains(), 1, 4, 1).unwrap();
            let consts = vec![WireConsts::new(&p); topo.wires()];
            let ctx = SystemCtx::bare(topo, &consts, load);
            for x_s in [-5e-4, -1e-4, 0.0, 1e-3, 2.5e-3] {
                for tension in [-0.5, 0.0, 0.5, 3.0] {
                    for taut in [false, true] {
                        for t in [0.2, 0.6, 1.5] {
                            let (mut y1, mut d1) = state(&topo, x_s, tension, taut);
                            let (mut y2, mut d2) = (y1.clone(), d1.clone());
                            project(&ctx, t, &mut y1, &mut d1);
                            let held_at = match load {
                                Load::Prescribed { t: ts, x: xs } => interp_hold(ts, xs, t).0,
                                _ => 0.0,
                            };
                            if project_quiet(&ctx, &mut y2, &mut d2, held_at) {
                                continue;
                            }
                            let case = format!("{load:?} x {x_s} F {tension} taut {taut} t {t}");
                            let bits =
                                |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                            assert_eq!(bits(&y1), bits(&y2), "{case}");
                            assert_eq!(bits(&d1), bits(&d2), "{case}");
                            if !taut {
                                slack_quiet.push(case);
                            }
                        }
                    }
                }
            }
        }
        // Every load but the constant force (which takes up any slack) has slack chains that
        // stay slack and quiet.
        for load in loads.iter().filter(|l| !matches!(l, Load::Constant { .. })) {
            let name = format!("{load:?}");
            assert!(
                slack_quiet.iter().any(|c| c.starts_with(&name)),
                "{name}: no quiet slack chain"
            );
        }
    }
}
