//! Liang-Rogers branch memory of every wire: which branch (heating M -> A, cooling A -> M) its
//! net heating rate selects, the anchor a new (minor-loop) branch starts from, and the frontier
//! beyond which a branch transforms.

use super::electrical::thermal;
use super::rhs::sin_quarter;
use super::{Scratch, StepDrive, SystemCtx, SystemCtxOf};
use crate::num::Real;
use crate::params::WireConsts;
use crate::topology::{wd, wv};
use std::f64::consts::PI;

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

/// Before a step: put every wire on the branch its net heating rate selects, re-anchoring
/// at the current state when the branch changes (continuous xi, minor loops without jumps).
pub(crate) fn update_branches(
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
            c.psi(t_w, sig)
        } else {
            c.phi(t_w, sig)
        }
        .clamp(0.0, PI);
        switch_branch(dw, to_cooling, angle, xi);
        true
    } else {
        false
    }
}

/// Advance the active branch's frontier to the wire's band angle when it lies beyond it (the
/// furthest angle transformed to: largest phi heating, smallest psi cooling). The state is
/// finite here.
pub(super) fn advance_frontier(c: &WireConsts, yw: &[f64], dw: &mut [f64]) {
    let (t, sig) = (yw[wv::T], yw[wv::SIG]);
    if dw[wd::BRANCH] > 0.5 {
        let psi = c.psi(t, sig).clamp(0.0, PI);
        if psi >= dw[wd::FRONT] {
            return;
        }
        dw[wd::FRONT] = psi;
    } else {
        let phi = c.phi(t, sig).clamp(0.0, PI);
        if phi <= dw[wd::FRONT] {
            return;
        }
        dw[wd::FRONT] = phi;
    }
}

/// Time until the first wire behind the point where its branch transforms reaches it, by linear
/// extrapolation of its band angle (the caller adds the overshoot that makes its step end just
/// past it); infinite if none is heading there. That point is the branch's frontier (the furthest angle it has
/// transformed to) or, for a fresh branch, the band's edge; `band_edges: false` leaves out the
/// edges, where the rate kinks only in its derivative (sin 0 = 0). A branch whose frontier is
/// at the band's far end is exhausted and left out. Gaps up to `gap_floor` (rad)
/// count as reached.
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn time_to_band_entry<R: Real>(
    ctx: &SystemCtxOf<R>,
    y: &[R],
    disc: &[R],
    dy: &[R],
    band_edges: bool,
    gap_floor: f64,
) -> R {
    let s = R::splat;
    let mut best = s(f64::INFINITY);
    let nw = ctx.consts.len();
    let wires = ctx
        .consts
        .iter()
        .zip(y[..nw * wv::N].chunks_exact(wv::N))
        .zip(dy[..nw * wv::N].chunks_exact(wv::N))
        .zip(disc[..nw * wd::N].chunks_exact(wd::N));
    for (((c, yw), dyw), dw) in wires {
        let (t, sig, t_rate, sig_rate) = (yw[wv::T], yw[wv::SIG], dyw[wv::T], dyw[wv::SIG]);
        // The branch transforms from its frontier on (0 or pi for a fresh branch).
        let front = dw[wd::FRONT];
        let cooling = dw[wd::BRANCH].gt(s(0.5));
        // An exhausted branch (frontier at the band's end) has nothing left to transform.
        let (at_pi, at_zero) = (front.ge(s(PI)), s(0.0).ge(front));
        let (fresh, exhausted) = if !R::any(cooling) {
            (at_zero, at_pi)
        } else if R::all(cooling) {
            (at_pi, at_zero)
        } else {
            (
                R::select_mask(cooling, at_pi, at_zero),
                R::select_mask(cooling, at_zero, at_pi),
            )
        };
        let skip = R::or(R::and(R::mask(!band_edges), fresh), exhausted);
        let (gap, rate) = R::choose2(
            cooling,
            #[inline(always)]
            || {
                let psi = c.psi(t, sig);
                (psi - front.min(s(PI)), -(c.a_m * t_rate + c.b_m * sig_rate))
            },
            #[inline(always)]
            || {
                let phi = c.phi(t, sig);
                (front.max(s(0.0)) - phi, c.a_a * t_rate + c.b_a * sig_rate)
            },
        );
        let hit = R::and(R::not(skip), R::and(gap.gt(s(gap_floor)), rate.gt(s(0.0))));
        best = R::choose(
            hit,
            #[inline(always)]
            || best.min(gap / rate),
            || best,
        );
    }
    best
}
