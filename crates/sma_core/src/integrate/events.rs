//! Band entries the adaptive solver did not see coming. It lands on the point where a wire
//! resumes transforming (its branch's frontier, or a fresh branch's band edge) from a linear
//! extrapolation of the wire's band angle at the step's start (`time_to_band_entry`). When the
//! angle accelerates (a heated wire's temperature rises faster as its resistance grows), the
//! extrapolation puts the entry beyond the step and the step passes it; the error estimate does
//! not see the transformation it left out (only the last stages are beyond the entry, just past
//! it), and the projection after the step moves the frontier to the wire's angle, so the ground
//! between is never transformed. On the paper's SDS heated at 1.2 A this left xi 2.5e-4 high
//! (1 um of contraction) in the middle of the transformation at every tolerance from 1e-6 to
//! 1e-10. [`band_entry_in_step`] finds such a step, and [`missed_entry`] the step that lands on
//! the entry instead.

use super::past_front;
use crate::num::Real;
use crate::system::SystemCtxOf;
use crate::topology::{wd, wv};
use std::f64::consts::PI;

/// The fraction of a step from `y` to `ynew` at which the first wire that was short of the
/// point where its branch transforms (its frontier, or a fresh branch's band edge) by more than
/// `tolerance` (rad) at `y` passed it by more than `tolerance` at `ynew`, by linear
/// interpolation of its band angle over the step; infinite where no wire did. `disc` is the
/// branch memory of the step (the frontiers of held wires restored).
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn band_entry_in_step<R: Real>(
    ctx: &SystemCtxOf<R>,
    y: &[R],
    ynew: &[R],
    disc: &[R],
    tolerance: f64,
) -> R {
    let s = R::splat;
    let mut best = s(f64::INFINITY);
    let nw = ctx.consts.len();
    let wires = ctx
        .consts
        .iter()
        .zip(y[..nw * wv::N].chunks_exact(wv::N))
        .zip(ynew[..nw * wv::N].chunks_exact(wv::N))
        .zip(disc[..nw * wd::N].chunks_exact(wd::N));
    for (((c, y0), y1), dw) in wires {
        let front = dw[wd::FRONT];
        let cooling = dw[wd::BRANCH].gt(s(0.5));
        // An exhausted branch (frontier at the band's far end) has nothing left to transform.
        let exhausted = R::select_mask(cooling, s(0.0).ge(front), front.ge(s(PI)));
        // How far short of the entry the wire is (positive: short), before and after the step.
        let (before, after) = R::choose2(
            cooling,
            #[inline(always)]
            || {
                let at = front.min(s(PI));
                let psi0 = c.psi(y0[wv::T], y0[wv::SIG]);
                let psi1 = c.psi(y1[wv::T], y1[wv::SIG]);
                (psi0 - at, psi1 - at)
            },
            #[inline(always)]
            || {
                let at = front.max(s(0.0));
                let phi0 = c.phi(y0[wv::T], y0[wv::SIG]);
                let phi1 = c.phi(y1[wv::T], y1[wv::SIG]);
                (at - phi0, at - phi1)
            },
        );
        let hit = R::and(
            R::not(exhausted),
            R::and(before.gt(s(tolerance)), s(-tolerance).gt(after)),
        );
        best = R::choose(
            hit,
            #[inline(always)]
            || best.min(before / (before - after)),
            || best,
        );
    }
    best
}

/// For a step of `h` from `t` that passed a band entry at the fraction `theta` of it
/// ([`band_entry_in_step`]): the step that lands just past the entry instead, if this one ends
/// beyond it by more than twice the overshoot of a landing ([`past_front`]; a landing aimed at
/// the entry ends about that far past it).
pub(crate) fn missed_entry(theta: f64, t: f64, h: f64) -> Option<f64> {
    if !theta.is_finite() {
        return None;
    }
    let at = theta * h;
    let land = past_front(at, t);
    (land + (land - at) < h).then_some(land)
}
