//! Classical fixed-step RK4: a segment between two breakpoints is cut into an even partition of
//! steps of at most `dt` (and at most the stability limit, [`stable_step`]), except that a step
//! ends just past the point where a wire resumes transforming (its rate jumps there).

use super::{
    all_finite, hold_behind_frontier, meet_frontier, stable_step, tiny, Flow, Progress, Status,
    Work,
};
use crate::num::Real;
use crate::system::{
    project, rhs, rhs_core, time_to_band_entry, update_branches, ScratchOf, StepDrive, StepDriveOf,
    SystemCtx, SystemCtxOf, READ_PER_WIRE,
};
use crate::topology::{wd, wv};

/// Most consecutive RK4 steps shortened to land past a frontier.
pub(super) const MAX_SPLITS: u32 = 8;

/// Most sub-steps a step of `dt` is cut into at the stability limit; beyond, the system stops
/// with [`Status::StepTooSmall`] (its stable step is below `dt / MAX_SUBSTEPS`).
pub(super) const MAX_SUBSTEPS: f64 = 1000.0;

/// How far (rad) behind its frontier a wire counts as having reached it.
pub(crate) const FRONT_GAP: f64 = 1e-9;

/// The step that ends just past a frontier `to_front` seconds after `t` (from
/// `time_to_band_entry`): the ground skipped beyond it, which its wire does not transform, is a
/// millionth of the gap (plus the time resolution at `t`).
#[inline(always)]
pub(crate) fn past_front<R: Real>(to_front: R, t: f64) -> R {
    to_front * R::splat(1.0 + 1e-6) + R::splat(tiny(t))
}

/// Integrate from `p.t` to the breakpoint `tb` (no breakpoint inside) with steps of at most `dt`.
pub(super) fn segment(
    ctx: &SystemCtx,
    sd: &StepDrive,
    tb: f64,
    dt: f64,
    p: &mut Progress,
    work: &mut Work,
) -> Flow {
    let mut splits = 0;
    while tb - p.t > tiny(tb) {
        // An even partition of what is left of the segment, unless a wire resumes
        // transforming (reaches its frontier) inside the step: its rate jumps there,
        // so the step ends just past it. Even a tiny remaining gap matters (a first
        // stage behind the frontier drops a sixth of each step's transformation);
        // a few splits in a row land past it, and more are refused so that a wire
        // whose rate estimate keeps missing cannot stall the integration.
        let t = p.t;
        update_branches(ctx, p.y, p.disc, sd, &mut work.sc);
        rhs_core(ctx, t, p.y, p.disc, sd, &mut work.k[0], &mut work.sc);
        // Never beyond the stability limit: a longer step is cut into even sub-steps, unless
        // it would take more than MAX_SUBSTEPS of them (a dt meant for another system).
        let stable = stable_step(ctx, p.y, &work.sc);
        if dt > MAX_SUBSTEPS * stable {
            p.fail(Status::StepTooSmall);
            return Flow::Stop;
        }
        let h_max = dt.min(stable);
        let n = (((tb - t) / h_max) * (1.0 - 1e-12)).ceil().max(1.0);
        let h_even = (tb - t) / n;
        let to_band = past_front(
            time_to_band_entry(ctx, p.y, p.disc, &work.k[0], false, FRONT_GAP),
            t,
        );
        let split = to_band < h_even && splits < MAX_SPLITS;
        splits = if split { splits + 1 } else { 0 };
        let (h, t_new) = if split {
            (to_band, t + to_band)
        } else if n == 1.0 {
            (h_even, tb)
        } else {
            (h_even, t + h_even)
        };
        // A step that ends at a frontier is integrated with the wires behind their frontier
        // held out of transformation in every stage: the rate on this side of the jump (a
        // last stage past the frontier would credit a sixth of the step with the rate beyond).
        work.held.clear();
        if split {
            hold_behind_frontier(ctx, p.y, p.disc, sd.front_tolerance, &mut work.held);
        }
        rk4_step(ctx, t, h, p.y, p.disc, sd, work);
        for &(w, front) in &work.held {
            p.disc[w * wd::N + wd::FRONT] = front;
        }
        if !all_finite(&work.ynew) {
            p.fail(Status::NonFinite);
            return Flow::Stop;
        }
        p.y.copy_from_slice(&work.ynew);
        project(ctx, t_new, p.y, p.disc);
        // A held wire that landed within the gap that counts as reached is on its frontier
        // (otherwise the next step's first stage, a hair behind it, would not transform).
        for &(w, _) in &work.held {
            meet_frontier(ctx, w, p.y, p.disc, FRONT_GAP);
        }
        p.t = t_new;
        p.out.steps += 1;
        if p.cancelled(p.out.steps) {
            return Flow::Stop;
        }
    }
    p.t = tb;
    Flow::Continue
}

fn rk4_step(
    ctx: &SystemCtx,
    t: f64,
    h: f64,
    y: &[f64],
    disc: &[f64],
    sd: &StepDrive,
    work: &mut Work,
) {
    let Work {
        k, ytmp, ynew, sc, ..
    } = work;
    let (k1, rest) = k.split_at_mut(1);
    let (k2, rest) = rest.split_at_mut(1);
    let (k3, rest) = rest.split_at_mut(1);
    rk4_stages(
        ctx,
        t,
        h,
        y,
        disc,
        sd,
        (&k1[0], &mut k2[0], &mut k3[0], &mut rest[0]),
        ytmp,
        ynew,
        sc,
    );
}

/// One classical RK4 step from `y` into `ynew`, given the first stage `k[0]` (the caller sizes
/// the step from it).
#[allow(clippy::too_many_arguments)]
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn rk4_stages<R: Real>(
    ctx: &SystemCtxOf<R>,
    t: f64,
    h: f64,
    y: &[R],
    disc: &[R],
    sd: &StepDriveOf<R>,
    k: (&[R], &mut [R], &mut [R], &mut [R]),
    ytmp: &mut [R],
    ynew: &mut [R],
    sc: &mut ScratchOf<R>,
) {
    rk4_stages_each(ctx, t, R::splat(h), y, disc, sd, k, ytmp, ynew, sc);
}

/// [`rk4_stages`] with a step per lane (lanes of systems each at its own time and step,
/// `crate::integrate::lanes_rk4`): the same operations on the same values, so the same bits.
#[allow(clippy::too_many_arguments)]
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(crate) fn rk4_stages_each<R: Real>(
    ctx: &SystemCtxOf<R>,
    t: f64,
    h: R,
    y: &[R],
    disc: &[R],
    sd: &StepDriveOf<R>,
    k: (&[R], &mut [R], &mut [R], &mut [R]),
    ytmp: &mut [R],
    ynew: &mut [R],
    sc: &mut ScratchOf<R>,
) {
    let n = y.len();
    let (k1, k2, k3, k4) = (&k.0[..n], &mut k.1[..n], &mut k.2[..n], &mut k.3[..n]);
    let (ytmp, ynew) = (&mut ytmp[..n], &mut ynew[..n]);
    let wires = ctx.consts.len() * wv::N;
    // 0.5 h and h / 6 per lane: the products and quotient the scalar step forms.
    let hh = R::splat(0.5) * h;
    trial_state(wires, y, k1, hh, ytmp);
    rhs(ctx, t, ytmp, disc, sd, k2, sc);
    trial_state(wires, y, k2, hh, ytmp);
    rhs(ctx, t, ytmp, disc, sd, k3, sc);
    trial_state(wires, y, k3, h, ytmp);
    rhs(ctx, t, ytmp, disc, sd, k4, sc);
    let h6 = h / R::splat(6.0);
    let two = R::splat(2.0);
    #[inline(always)]
    fn combine<R: Real>(h6: R, two: R, y: R, a: R, b: R, c: R, d: R) -> R {
        y + h6 * (a + two * b + two * c + d)
    }
    // A wire's values at a time (the loop over them unrolled), then the rest.
    let (ynew_w, ynew_rest) = ynew.split_at_mut(wires);
    let per_wire = ynew_w
        .chunks_exact_mut(wv::N)
        .zip(y.chunks_exact(wv::N))
        .zip(k1.chunks_exact(wv::N))
        .zip(k2.chunks_exact(wv::N))
        .zip(k3.chunks_exact(wv::N))
        .zip(k4.chunks_exact(wv::N));
    for (((((o, yw), a), b), c), d) in per_wire {
        for v in 0..wv::N {
            o[v] = combine(h6, two, yw[v], a[v], b[v], c[v], d[v]);
        }
    }
    for (i, o) in ynew_rest.iter_mut().enumerate() {
        let j = wires + i;
        *o = combine(h6, two, y[j], k1[j], k2[j], k3[j], k4[j]);
    }
}

/// A stage's trial state `y + c k` in `out`: of each wire only the values the right-hand side
/// reads ([`READ_PER_WIRE`]; the others keep whatever they held), then every value of the
/// SDSs, chains and joint. `wires` is the count of wire values (wires times [`wv::N`]).
#[inline(always)]
fn trial_state<R: Real>(wires: usize, y: &[R], k: &[R], c: R, out: &mut [R]) {
    let (out_w, out_rest) = out.split_at_mut(wires);
    let per_wire = out_w
        .chunks_exact_mut(wv::N)
        .zip(y.chunks_exact(wv::N))
        .zip(k.chunks_exact(wv::N));
    for ((o, yw), kw) in per_wire {
        for v in 0..READ_PER_WIRE {
            o[v] = yw[v] + c * kw[v];
        }
    }
    for ((o, &yi), &ki) in out_rest.iter_mut().zip(&y[wires..]).zip(&k[wires..]) {
        *o = yi + c * ki;
    }
}
