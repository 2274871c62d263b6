//! The error-controlled step of a brinson system (`method = Adaptive`): step doubling on the
//! implicit step of the parent module. Each step of `h` is taken once whole and once as two
//! halves; the step is second order, so the halves' local error is about a third of their
//! difference from the whole step (Richardson). The halves are kept when that error is within
//! `atol * scale + rtol |y|` in the max norm over the error-controlled values (the weights of
//! [`error_scale`]: temperatures, fractions, strains, stresses in MPa, contractions, tensions and
//! the joint), and the next step is scaled by `0.9 err^(-1/3)` within [0.2, 4]; otherwise the
//! step is repeated shorter. Per system, since each system is integrated alone.
//!
//! Events: steps end on the drive's PWM edges and the load's breakpoints, and a step in which a
//! wire starts to transform (its branch's angle crosses its frontier) is cut to end just past the
//! crossing, found by linear interpolation of the angle over the step
//! ([`BrinsonLaw::beyond_front`]): the kink of the transformation's start then falls on a step's
//! end instead of inside a step, where it would cost the step its order.

use super::step::System;
use super::BrinsonWire;
use crate::integrate::{
    error_scale, factors, next_break, tiny, Job, Method, Outcome, Run, Status, SysDrive,
    CANCEL_EVERY,
};
use crate::physics::brinson::{BrinsonState, Mechanism};
use crate::system::SystemCtx;
use crate::topology::wv;
use std::sync::atomic::Ordering;

/// Attempts at landing one step on a transformation's start before the step is taken as it is
/// (the angle's interpolation is exact where it is linear in time; three secant-like passes
/// reach a curved crossing closely enough).
const LANDINGS: u32 = 3;
/// A start within this fraction of the step's end is already on it.
const LANDED: f64 = 0.95;
/// A start within this fraction of the step's beginning is the step's own start (the previous
/// step landed on it).
const EARLY: f64 = 1e-3;

/// One system over `job` with error-controlled steps (see the module). `ramp`: prescribed
/// temperature rates per wire, K/s.
pub(super) fn integrate(
    ctx: &SystemCtx,
    wires: &[BrinsonWire],
    phases: &mut [BrinsonState],
    job: Job,
    drive: &SysDrive,
    run: &Run,
    ramp: Option<&[f64]>,
) -> Outcome {
    let Method::Adaptive {
        rtol,
        atol,
        max_steps,
        h_min,
        h_max,
    } = run.method
    else {
        unreachable!("the fixed step has its own driver")
    };
    let Job {
        y,
        disc,
        last_h,
        from,
        to,
    } = job;
    let nw = ctx.topo.wires();
    let scale = error_scale(nw, ctx.topo.n_state());
    let mut out = Outcome {
        status: Status::Ok,
        steps: 0,
        rejected: 0,
        time: from,
    };
    let breaks = ctx.load.breakpoints();
    let mut factor = vec![0.0; drive.level.len()];
    let mut sys = System::new(ctx, wires);
    let mut held = ramp.map(|r| vec![0.0; r.len()]);
    let (mut y_whole, mut d_whole, mut p_whole) = (y.to_vec(), disc.to_vec(), phases.to_vec());
    let (mut y_half, mut d_half, mut p_half) = (y.to_vec(), disc.to_vec(), phases.to_vec());
    let mut h = if *last_h > 0.0 { *last_h } else { 1e-4 }.min(h_max);
    let mut t = from;
    let mut attempts: u64 = 0;
    while to - t > tiny(to) {
        let tb = next_break(t, to, drive, breaks);
        factors(0.5 * (t + tb), drive, &mut factor);
        let mut landings = 0;
        while tb - t > tiny(tb) {
            if attempts >= max_steps {
                out.status = Status::StepBudget;
                out.time = t;
                return out;
            }
            attempts += 1;
            if attempts.is_multiple_of(CANCEL_EVERY) && run.cancel.load(Ordering::Relaxed) {
                out.time = t;
                return out;
            }
            // A step that would leave a sliver before the break takes it whole.
            let hs = h.min(h_max);
            let t1 = if t + 1.01 * hs >= tb { tb } else { t + hs };
            let hs = t1 - t;
            if (hs < h_min && t1 < tb) || hs <= tiny(t1) {
                out.status = Status::StepTooSmall;
                out.time = t;
                return out;
            }
            let tm = 0.5 * (t + t1);
            let mut held_at = |at: f64, from_y: &[f64]| -> Option<Vec<f64>> {
                let (h, r) = (held.as_mut()?, ramp?);
                for ((hv, &rate), yw) in h.iter_mut().zip(r).zip(from_y.chunks_exact(wv::N)) {
                    *hv = yw[wv::T] + rate * at;
                }
                Some(h.clone())
            };
            // The whole step.
            y_whole.copy_from_slice(y);
            d_whole.copy_from_slice(disc);
            p_whole.copy_from_slice(phases);
            let hw = held_at(hs, y);
            if !sys.step(
                &mut y_whole,
                &mut d_whole,
                &mut p_whole,
                drive,
                &factor,
                hw.as_deref(),
                (t, t1),
            ) {
                out.rejected += 1;
                h = 0.25 * hs;
                continue;
            }
            // A transformation that starts inside the step: end the step just past its start.
            if landings < LANDINGS {
                let start = transformation_start(wires, phases, y, &p_whole, &y_whole);
                if start > EARLY && start < LANDED && start * hs >= h_min {
                    landings += 1;
                    h = hs * (start + 1e-6);
                    continue;
                }
            }
            // Two halves.
            y_half.copy_from_slice(y);
            d_half.copy_from_slice(disc);
            p_half.copy_from_slice(phases);
            let hh = held_at(0.5 * hs, y);
            let first = sys.step(
                &mut y_half,
                &mut d_half,
                &mut p_half,
                drive,
                &factor,
                hh.as_deref(),
                (t, tm),
            );
            let y_mid = y_half.clone();
            let hh = held_at(0.5 * hs, &y_mid);
            if !(first
                && sys.step(
                    &mut y_half,
                    &mut d_half,
                    &mut p_half,
                    drive,
                    &factor,
                    hh.as_deref(),
                    (tm, t1),
                ))
            {
                out.rejected += 1;
                h = 0.25 * hs;
                continue;
            }
            let err = y_half
                .iter()
                .zip(&y_whole)
                .zip(&scale)
                .filter(|(_, &s)| s > 0.0)
                .map(|((&a, &b), &s)| (a - b).abs() / 3.0 / (atol * s + rtol * a.abs()))
                .fold(0.0_f64, f64::max);
            let grow = if err > 0.0 {
                (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 4.0)
            } else {
                4.0
            };
            if !err.is_finite() || err > 1.0 {
                out.rejected += 1;
                h = hs * grow.min(0.9);
                continue;
            }
            y.copy_from_slice(&y_half);
            disc.copy_from_slice(&d_half);
            phases.copy_from_slice(&p_half);
            t = t1;
            out.steps += 1;
            landings = 0;
            // A step cut by a break or a landing does not shrink the next.
            h = (hs * grow).max(if t1 == tb { h } else { 0.0 });
            *last_h = h;
        }
    }
    out.time = to;
    out
}

/// The earliest fraction of a step at which a wire that was not transforming starts to (its
/// fractions moved in the step, and a branch's angle went from before its frontier to beyond
/// it), by linear interpolation of the angle between the step's ends; 1 if none.
fn transformation_start(
    wires: &[BrinsonWire],
    before: &[BrinsonState],
    y0: &[f64],
    after: &[BrinsonState],
    y1: &[f64],
) -> f64 {
    let mut first: f64 = 1.0;
    for (w, bw) in wires.iter().enumerate() {
        let (s0, s1) = (&before[w], &after[w]);
        if s0.xi_s == s1.xi_s && s0.xi_t == s1.xi_t {
            continue;
        }
        let (b0, b1) = (w * wv::N, w * wv::N);
        for mechanism in [Mechanism::Reverse, Mechanism::Detwin, Mechanism::Thermal] {
            let m0 = bw
                .law
                .beyond_front(s0, mechanism, y0[b0 + wv::T], y0[b0 + wv::SIG]);
            let m1 = bw
                .law
                .beyond_front(s0, mechanism, y1[b1 + wv::T], y1[b1 + wv::SIG]);
            if m0 < 0.0 && m1 > 0.0 {
                first = first.min(m0 / (m0 - m1));
            }
        }
    }
    first
}
