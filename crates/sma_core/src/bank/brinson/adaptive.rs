//! The error-controlled step of a brinson system (`method = Adaptive`): step doubling on the
//! implicit step of the parent module. Each step of `h` is taken once whole and once as two
//! halves; the step is second order, so the halves' local error is about a third of their
//! difference from the whole step (Richardson). The halves are kept when that error is within
//! `atol * scale + rtol |y|` in the max norm over the error-controlled values (the weights of
//! [`error_scale`]: temperatures, fractions, strains, stresses in MPa, contractions, tensions and
//! the joint), and the next step is scaled by `0.9 err^(-1/3)` within [0.2, 4]; otherwise the
//! step is repeated shorter. Per system: in lanes too, each system keeps its own control.
//!
//! Events: steps end on the drive's PWM edges and the load's breakpoints, and a step in which a
//! wire starts to transform (its branch's angle crosses its frontier) is cut to end just past the
//! crossing, found by linear interpolation of the angle over the step
//! ([`BrinsonLaw::beyond_front`]): the kink of the transformation's start then falls on a step's
//! end instead of inside a step, where it would cost the step its order.

use super::control::{Ask, Control, Trial, TrialMut};
use super::BrinsonWire;
use crate::integrate::{
    error_scale, factors, next_break, tiny, Job, Method, Outcome, Status, SysDrive, CANCEL_EVERY,
};
use crate::physics::brinson::{BrinsonState, Mechanism};
use crate::system::SystemCtx;
use crate::topology::wv;
use std::sync::atomic::{AtomicBool, Ordering};

/// Attempts at landing one step on a transformation's start before the step is taken as it is
/// (the angle's interpolation is exact where it is linear in time; three secant-like passes
/// reach a curved crossing closely enough).
const LANDINGS: u32 = 3;
/// A start within this fraction of the step's end is already on it.
const LANDED: f64 = 0.95;
/// A start within this fraction of the step's beginning is the step's own start (the previous
/// step landed on it).
const EARLY: f64 = 1e-3;

/// Where one system's error-controlled integration stands (see the module), as a resumable
/// [`Control`].
pub(super) struct Doubling<'s> {
    rtol: f64,
    atol: f64,
    max_steps: u64,
    h_min: f64,
    h_max: f64,
    /// The error weights of the state's values.
    scale: Vec<f64>,
    breaks: &'s [f64],
    /// The system's accepted state and where the solver's next step is kept.
    y: &'s mut [f64],
    disc: &'s mut [f64],
    phases: &'s mut [BrinsonState],
    last_h: &'s mut f64,
    to: f64,
    /// The whole step's and the two halves' trial states.
    whole: TrialState,
    half: TrialState,
    /// Power factors of the current segment.
    factor: Vec<f64>,
    t: f64,
    h: f64,
    attempts: u64,
    landings: u32,
    /// The end of the current segment (the next break), once it is open.
    segment_end: Option<f64>,
    /// The attempt in progress: its step, its end and midpoint, and which of its steps is out.
    hs: f64,
    t1: f64,
    tm: f64,
    stage: Stage,
    out: Outcome,
}

/// A trial state: values, discrete memory and phases.
struct TrialState {
    y: Vec<f64>,
    disc: Vec<f64>,
    phases: Vec<BrinsonState>,
}

impl TrialState {
    fn of(y: &[f64], disc: &[f64], phases: &[BrinsonState]) -> Self {
        TrialState {
            y: y.to_vec(),
            disc: disc.to_vec(),
            phases: phases.to_vec(),
        }
    }

    fn set(&mut self, y: &[f64], disc: &[f64], phases: &[BrinsonState]) {
        self.y.copy_from_slice(y);
        self.disc.copy_from_slice(disc);
        self.phases.copy_from_slice(phases);
    }
}

/// Which step of an attempt is out.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    /// None: the next attempt is to be set up.
    Between,
    Whole,
    FirstHalf,
    SecondHalf,
}

impl<'s> Doubling<'s> {
    pub(super) fn new(
        ctx: &SystemCtx<'s>,
        job: Job<'s>,
        phases: &'s mut [BrinsonState],
        method: Method,
    ) -> Self {
        let Method::Adaptive {
            rtol,
            atol,
            max_steps,
            h_min,
            h_max,
        } = method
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
        let h = if *last_h > 0.0 { *last_h } else { 1e-4 }.min(h_max);
        Doubling {
            rtol,
            atol,
            max_steps,
            h_min,
            h_max,
            scale: error_scale(ctx.topo.wires(), ctx.topo.n_state()),
            breaks: ctx.load.breakpoints(),
            whole: TrialState::of(y, disc, phases),
            half: TrialState::of(y, disc, phases),
            y,
            disc,
            phases,
            last_h,
            to,
            factor: vec![0.0; ctx.topo.channels()],
            t: from,
            h,
            attempts: 0,
            landings: 0,
            segment_end: None,
            hs: 0.0,
            t1: from,
            tm: from,
            stage: Stage::Between,
            out: Outcome {
                status: Status::Ok,
                steps: 0,
                rejected: 0,
                time: from,
            },
        }
    }
}

impl Control for Doubling<'_> {
    fn trial(&mut self, which: Trial) -> TrialMut<'_> {
        let s = match which {
            Trial::Whole => &mut self.whole,
            Trial::Half => &mut self.half,
        };
        TrialMut {
            y: &mut s.y,
            disc: &mut s.disc,
            phases: &mut s.phases,
            factor: &self.factor,
        }
    }

    fn outcome(&self) -> Outcome {
        self.out
    }

    fn resume(
        &mut self,
        stepped: Option<bool>,
        wires: &[BrinsonWire],
        drive: &SysDrive,
        cancel: &AtomicBool,
    ) -> Option<Ask> {
        if let Some(ok) = stepped {
            if let Some(ask) = self.took(ok, wires) {
                return Some(ask);
            }
        }
        loop {
            let tb = match self.segment_end {
                Some(tb) => tb,
                None => {
                    if self.to - self.t <= tiny(self.to) {
                        self.out.time = self.to;
                        return None;
                    }
                    let tb = next_break(self.t, self.to, drive, self.breaks);
                    factors(0.5 * (self.t + tb), drive, &mut self.factor);
                    self.landings = 0;
                    self.segment_end = Some(tb);
                    tb
                }
            };
            if tb - self.t <= tiny(tb) {
                self.segment_end = None;
                continue;
            }
            if self.attempts >= self.max_steps {
                self.out.status = Status::StepBudget;
                self.out.time = self.t;
                return None;
            }
            self.attempts += 1;
            if self.attempts.is_multiple_of(CANCEL_EVERY) && cancel.load(Ordering::Relaxed) {
                self.out.time = self.t;
                return None;
            }
            // A step that would leave a sliver before the break takes it whole.
            let t = self.t;
            let hs = self.h.min(self.h_max);
            let t1 = if t + 1.01 * hs >= tb { tb } else { t + hs };
            let hs = t1 - t;
            if (hs < self.h_min && t1 < tb) || hs <= tiny(t1) {
                self.out.status = Status::StepTooSmall;
                self.out.time = t;
                return None;
            }
            (self.hs, self.t1, self.tm) = (hs, t1, 0.5 * (t + t1));
            self.whole.set(self.y, self.disc, self.phases);
            self.stage = Stage::Whole;
            return Some(Ask {
                trial: Trial::Whole,
                span: (t, t1),
                held_for: hs,
            });
        }
    }
}

impl Doubling<'_> {
    /// The step of the attempt in progress came back (finite or not): the attempt's next step,
    /// or `None` once the attempt is over (accepted or rejected).
    fn took(&mut self, ok: bool, wires: &[BrinsonWire]) -> Option<Ask> {
        let (t, hs, t1, tm) = (self.t, self.hs, self.t1, self.tm);
        let stage = std::mem::replace(&mut self.stage, Stage::Between);
        if !ok {
            self.out.rejected += 1;
            self.h = 0.25 * hs;
            return None;
        }
        match stage {
            Stage::Whole => {
                // A transformation that starts inside the step: end the step just past its
                // start.
                if self.landings < LANDINGS {
                    let start = transformation_start(
                        wires,
                        self.phases,
                        self.y,
                        &self.whole.phases,
                        &self.whole.y,
                    );
                    if start > EARLY && start < LANDED && start * hs >= self.h_min {
                        self.landings += 1;
                        self.h = hs * (start + 1e-6);
                        return None;
                    }
                }
                // Two halves.
                self.half.set(self.y, self.disc, self.phases);
                self.stage = Stage::FirstHalf;
                Some(Ask {
                    trial: Trial::Half,
                    span: (t, tm),
                    held_for: 0.5 * hs,
                })
            }
            Stage::FirstHalf => {
                self.stage = Stage::SecondHalf;
                Some(Ask {
                    trial: Trial::Half,
                    span: (tm, t1),
                    held_for: 0.5 * hs,
                })
            }
            Stage::SecondHalf => {
                self.judge(t1);
                None
            }
            Stage::Between => unreachable!("no step was asked for"),
        }
    }

    /// Both halves are in: keep them if their error is within the tolerance, and size the next
    /// step.
    fn judge(&mut self, t1: f64) {
        let (hs, rtol, atol) = (self.hs, self.rtol, self.atol);
        let err = self
            .half
            .y
            .iter()
            .zip(&self.whole.y)
            .zip(&self.scale)
            .filter(|(_, &s)| s > 0.0)
            .map(|((&a, &b), &s)| (a - b).abs() / 3.0 / (atol * s + rtol * a.abs()))
            .fold(0.0_f64, f64::max);
        let grow = if err > 0.0 {
            (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 4.0)
        } else {
            4.0
        };
        if !err.is_finite() || err > 1.0 {
            self.out.rejected += 1;
            self.h = hs * grow.min(0.9);
            return;
        }
        self.y.copy_from_slice(&self.half.y);
        self.disc.copy_from_slice(&self.half.disc);
        self.phases.copy_from_slice(&self.half.phases);
        self.t = t1;
        self.out.steps += 1;
        self.landings = 0;
        // A step cut by a break or a landing does not shrink the next.
        let tb = self.segment_end.unwrap_or(f64::NAN);
        self.h = (hs * grow).max(if t1 == tb { self.h } else { 0.0 });
        *self.last_h = self.h;
    }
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
