//! Adaptive Dormand-Prince 5(4) with its own step size per system: the tableau and one step,
//! the [`StepController`] (propose, accept, reject) and a segment between two breakpoints.

use super::events::{band_entry_in_step, missed_entry};
use super::{all_finite, hold_behind_frontier, past_front, tiny, Flow, Progress, Status, Work};
use crate::num::Real;
use crate::system::{
    project, rhs, rhs_core, thermal, time_to_band_entry, update_branches_core, ScratchOf,
    StepDrive, StepDriveOf, SystemCtx, SystemCtxOf, FRONT_TOLERANCE,
};
use crate::topology::wd;

/// What the first stage of an adaptive step can reuse.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum K0 {
    /// Nothing: compute the thermal part, the branches and the first stage.
    Stale,
    /// `k[6]` and the thermal scratch are at this `y` with this branch memory (FSAL).
    Fsal,
    /// `k[0]` and the branches are current (the last attempt was rejected).
    Fresh,
}

/// The step size of one system: proposed from the last error, kept across segments and calls.
pub(super) struct StepController {
    /// Next proposed step, s.
    pub h_prop: f64,
    pub rtol: f64,
    pub atol: f64,
    pub max_steps: u64,
    pub h_min: f64,
    pub h_max: f64,
}

impl StepController {
    /// The next attempt from `t` in a segment ending at `tb`: its size and whether it was cut
    /// to land on `tb`.
    pub(super) fn propose(&self, t: f64, tb: f64) -> (f64, bool) {
        let mut h = self.h_prop.min(self.h_max);
        let clipped = h >= tb - t - tiny(tb);
        if clipped {
            h = tb - t;
        }
        (h, clipped)
    }

    /// An accepted step of `h` with error norm `err`.
    pub(super) fn accept(&mut self, err: f64, h: f64, clipped: bool) {
        let grow = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        // A step shortened to land on a breakpoint says nothing about the next one.
        self.h_prop = if clipped {
            self.h_prop.max(h * grow)
        } else {
            h * grow
        };
    }

    /// A rejected step of `h` (error norm `err`, or a non-finite state): the failure if the next
    /// step would be below `h_min`.
    pub(super) fn reject(&mut self, err: f64, h: f64, finite: bool) -> Option<Status> {
        let shrink = if finite {
            (0.9 * err.powf(-0.25)).clamp(0.1, 0.9)
        } else {
            0.25
        };
        self.h_prop = h * shrink;
        if self.h_prop < self.h_min {
            Some(if finite {
                Status::StepTooSmall
            } else {
                Status::NonFinite
            })
        } else {
            None
        }
    }
}

/// Integrate from `p.t` to the breakpoint `tb` (no breakpoint inside) with steps from `ctl`.
pub(super) fn segment(
    ctx: &SystemCtx,
    sd: &StepDrive,
    tb: f64,
    ctl: &mut StepController,
    p: &mut Progress,
    work: &mut Work,
) -> Flow {
    let mut k0 = K0::Stale;
    // The landing step of an attempt that passed a band entry (`events`), for the next attempt.
    let mut entry = f64::INFINITY;
    while tb - p.t > tiny(tb) {
        if p.out.steps + p.out.rejected >= ctl.max_steps {
            p.fail(Status::StepBudget);
            return Flow::Stop;
        }
        let t = p.t;
        let (h, clipped) = ctl.propose(t, tb);
        match k0 {
            K0::Fresh => {}
            K0::Fsal => {
                // The last stage was evaluated at this y with this branch memory and
                // drive: unless a wire changes branch, it is the first stage.
                if update_branches_core(ctx, p.y, p.disc, &work.sc) {
                    rhs_core(ctx, t, p.y, p.disc, sd, &mut work.k[0], &mut work.sc);
                } else {
                    work.k.swap(0, 6);
                }
            }
            K0::Stale => {
                thermal(ctx, p.y, sd, &mut work.sc);
                update_branches_core(ctx, p.y, p.disc, &work.sc);
                rhs_core(ctx, t, p.y, p.disc, sd, &mut work.k[0], &mut work.sc);
            }
        }
        // Land just inside a transformation band, or just past a frontier, instead of stepping
        // over it, with the wires behind it held out of transformation in every stage (as RK4).
        let to_band = past_front(
            time_to_band_entry(ctx, p.y, p.disc, &work.k[0], true, FRONT_TOLERANCE),
            t,
        )
        .min(entry);
        entry = f64::INFINITY;
        let landing = to_band < h;
        let (h, clipped) = if landing {
            (to_band, false)
        } else {
            (h, clipped)
        };
        work.held.clear();
        if landing {
            hold_behind_frontier(ctx, p.y, p.disc, sd.front_tolerance, &mut work.held);
        }
        let err = dp5_step(ctx, t, h, p.y, p.disc, sd, work, (ctl.rtol, ctl.atol));
        for &(w, front) in &work.held {
            p.disc[w * wd::N + wd::FRONT] = front;
        }
        let finite = err.is_finite() && all_finite(&work.ynew);
        let missed = if finite && err <= 1.0 {
            let theta = band_entry_in_step(ctx, p.y, &work.ynew, p.disc, FRONT_TOLERANCE);
            missed_entry(theta, t, h)
        } else {
            None
        };
        if let Some(land) = missed {
            // Passed a band entry it did not land on: redone landing there (y, the branch
            // memory and so the first stage are unchanged).
            entry = land;
            k0 = K0::Fresh;
            p.out.rejected += 1;
        } else if finite && err <= 1.0 {
            p.t = if clipped { tb } else { t + h };
            p.y.copy_from_slice(&work.ynew);
            let projected = project(ctx, p.t, p.y, p.disc);
            // The last stage saw the held frontiers: it is no first stage for the next step.
            k0 = if projected || !work.held.is_empty() {
                K0::Stale
            } else {
                K0::Fsal
            };
            p.out.steps += 1;
            ctl.accept(err, h, clipped);
        } else {
            // y and the branch memory are unchanged: so is the first stage.
            k0 = K0::Fresh;
            p.out.rejected += 1;
            if let Some(status) = ctl.reject(err, h, finite) {
                p.fail(status);
                return Flow::Stop;
            }
        }
        if p.cancelled(p.out.steps + p.out.rejected) {
            return Flow::Stop;
        }
    }
    Flow::Continue
}

// Dormand-Prince 5(4) tableau (its nodes c_i are not needed: the system is autonomous between
// breakpoints).
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// One Dormand-Prince step of `h` from `(t, y)` into `work.ynew`; returns the error norm (max
/// over the controlled values of |error| / (atol scale + rtol |y|); infinite if NaN).
#[allow(clippy::too_many_arguments)] // the step's inputs; one call site
fn dp5_step(
    ctx: &SystemCtx,
    t: f64,
    h: f64,
    y: &[f64],
    disc: &[f64],
    sd: &StepDrive,
    work: &mut Work,
    tol: (f64, f64),
) -> f64 {
    // k[0] holds the derivative at (t, y), computed by the caller.
    let Work {
        k,
        ytmp,
        ynew,
        sc,
        scale,
        ..
    } = work;
    dp5_stages(ctx, t, h, y, disc, sd, k, ytmp, ynew, sc, scale, tol)
}

/// [`dp5_step`] over a number type, with a step `h` per lane (lanes of systems each at its own
/// time and step, `crate::integrate::lanes_dp5`): the same operations in the same order, so a
/// lane gives the bits of one system. `k[0]` holds the derivative at `y`; `scale` is
/// [`super::error_scale`].
#[allow(clippy::too_many_arguments)] // the step's inputs and work arrays
#[inline(always)] // inlined into each instruction set of crate::dispatch
pub(super) fn dp5_stages<R: Real, K: AsMut<[R]> + AsRef<[R]>>(
    ctx: &SystemCtxOf<R>,
    t: f64,
    h: R,
    y: &[R],
    disc: &[R],
    sd: &StepDriveOf<R>,
    k: &mut [K],
    ytmp: &mut [R],
    ynew: &mut [R],
    sc: &mut ScratchOf<R>,
    scale: &[f64],
    (rtol, atol): (f64, f64),
) -> R {
    let s = R::splat;
    let n = y.len();
    let [k0, k1, k2, k3, k4, k5, k6] = k else {
        unreachable!("seven stages")
    };
    let (k0, k1, k2, k3, k4, k5, k6) = (
        &mut k0.as_mut()[..n],
        &mut k1.as_mut()[..n],
        &mut k2.as_mut()[..n],
        &mut k3.as_mut()[..n],
        &mut k4.as_mut()[..n],
        &mut k5.as_mut()[..n],
        &mut k6.as_mut()[..n],
    );
    let (ytmp, ynew) = (&mut ytmp[..n], &mut ynew[..n]);
    // The system is autonomous between breakpoints: every stage is evaluated "at" `t`.
    for i in 0..n {
        ytmp[i] = y[i] + h * s(A21) * k0[i];
    }
    rhs(ctx, t, ytmp, disc, sd, k1, sc);
    for i in 0..n {
        ytmp[i] = y[i] + h * (s(A31) * k0[i] + s(A32) * k1[i]);
    }
    rhs(ctx, t, ytmp, disc, sd, k2, sc);
    for i in 0..n {
        ytmp[i] = y[i] + h * (s(A41) * k0[i] + s(A42) * k1[i] + s(A43) * k2[i]);
    }
    rhs(ctx, t, ytmp, disc, sd, k3, sc);
    for i in 0..n {
        ytmp[i] = y[i] + h * (s(A51) * k0[i] + s(A52) * k1[i] + s(A53) * k2[i] + s(A54) * k3[i]);
    }
    rhs(ctx, t, ytmp, disc, sd, k4, sc);
    for i in 0..n {
        ytmp[i] = y[i]
            + h * (s(A61) * k0[i]
                + s(A62) * k1[i]
                + s(A63) * k2[i]
                + s(A64) * k3[i]
                + s(A65) * k4[i]);
    }
    rhs(ctx, t, ytmp, disc, sd, k5, sc);
    for i in 0..n {
        ynew[i] = y[i]
            + h * (s(B1) * k0[i] + s(B3) * k2[i] + s(B4) * k3[i] + s(B5) * k4[i] + s(B6) * k5[i]);
    }
    rhs(ctx, t, ynew, disc, sd, k6, sc);
    // |v| for every v but a NaN (whose sign no comparison reads): adding +0 clears a zero's sign.
    let abs = |v: R| R::select(v.lt(s(0.0)), -v, v) + s(0.0);
    let mut err = s(0.0);
    for i in 0..n {
        if scale[i] == 0.0 {
            continue;
        }
        let e = h
            * (s(E1) * k0[i]
                + s(E3) * k2[i]
                + s(E4) * k3[i]
                + s(E5) * k4[i]
                + s(E6) * k5[i]
                + s(E7) * k6[i]);
        let tol = s(atol * scale[i]) + s(rtol) * abs(y[i]).max(abs(ynew[i]));
        err = err.max(abs(e) / tol);
    }
    // A NaN norm (none survives `max`, but the guard costs nothing) is an infinite one.
    R::select(err.ge(err), err, s(f64::INFINITY))
}
