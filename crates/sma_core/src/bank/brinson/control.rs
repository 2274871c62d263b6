//! The control of one brinson system's integration over a call, resumable: which implicit step
//! to take next (from which of its states, over which span), given whether the last one was
//! finite. Fixed steps ([`FixedSteps`]: RK4's `dt`, an even partition between PWM edges and load
//! breakpoints) and the error-controlled step doubling (`adaptive::Doubling`) are both a
//! [`Control`]; a system alone ([`run_alone`]) and the lanes whose systems keep their own time
//! (`lanes::integrate_own_time`) drive the same control ([`MethodControl`]), so a system gets
//! the same steps either way.

use super::adaptive::Doubling;
use super::step::System;
use super::BrinsonWire;
use crate::integrate::{
    factors, next_break, step_ends, tiny, Job, Method, Outcome, Run, Status, StepEnds, SysDrive,
    CANCEL_EVERY,
};
use crate::physics::brinson::BrinsonState;
use crate::system::SystemCtx;
use crate::topology::wv;
use std::sync::atomic::{AtomicBool, Ordering};

/// One system's integration over a call, a step at a time (see the module).
pub(super) trait Control {
    /// Take in whether the step asked for last was finite (`None` at the start), and ask for
    /// the next; `None` once the system is done (its [`Control::outcome`] is then final).
    fn resume(
        &mut self,
        stepped: Option<bool>,
        wires: &[BrinsonWire],
        drive: &SysDrive,
        cancel: &AtomicBool,
    ) -> Option<Ask>;

    /// The state that the step asked for advances, and the power factors of its segment.
    fn trial(&mut self, which: Trial) -> TrialMut<'_>;

    /// The outcome so far.
    fn outcome(&self) -> Outcome;
}

/// Which state a step advances: the whole step's (for fixed steps the system's own, in place)
/// or the step doubling's halves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Trial {
    Whole,
    Half,
}

/// A step a [`Control`] asks for: of which state, over which span, and how far a held wire's
/// temperature moves in it (its ramp times this, s).
#[derive(Debug, Clone, Copy)]
pub(super) struct Ask {
    pub trial: Trial,
    pub span: (f64, f64),
    pub held_for: f64,
}

/// A state to step and the power factors of its segment.
pub(super) struct TrialMut<'a> {
    pub y: &'a mut [f64],
    pub disc: &'a mut [f64],
    pub phases: &'a mut [BrinsonState],
    pub factor: &'a [f64],
}

/// One system alone under `control`, each step as [`System::step`] takes it. `ramp`: prescribed
/// temperature rates per wire, K/s (the wires held on them).
pub(super) fn run_alone(
    ctx: &SystemCtx,
    wires: &[BrinsonWire],
    mut control: MethodControl,
    drive: &SysDrive,
    run: &Run,
    ramp: Option<&[f64]>,
) -> Outcome {
    let mut sys = System::new(ctx, wires);
    let mut held = ramp.map(|r| vec![0.0; r.len()]);
    let mut stepped = None;
    while let Some(ask) = control.resume(stepped, wires, drive, run.cancel) {
        let trial = control.trial(ask.trial);
        let held = held.as_mut().zip(ramp).map(|(h, r)| {
            held_at_end(r, trial.y, ask.held_for, h);
            &h[..]
        });
        stepped = Some(sys.step(
            trial.y,
            trial.disc,
            trial.phases,
            drive,
            trial.factor,
            held,
            ask.span,
        ));
    }
    control.outcome()
}

/// Each held wire's temperature at the end of a step it is held `held_for` of, from the
/// step's start `y`, on its ramp (`rate`, K/s), into `out`.
#[inline(always)]
pub(super) fn held_at_end(rate: &[f64], y: &[f64], held_for: f64, out: &mut [f64]) {
    for ((h, &r), yw) in out.iter_mut().zip(rate).zip(y.chunks_exact(wv::N)) {
        *h = yw[wv::T] + r * held_for;
    }
}

/// Fixed steps of at most `dt`: each segment between two breaks (PWM edges, load breakpoints)
/// cut evenly, every step in place; a step that is not finite stops the system where it was.
pub(super) struct FixedSteps<'s> {
    dt: f64,
    breaks: &'s [f64],
    y: &'s mut [f64],
    disc: &'s mut [f64],
    phases: &'s mut [BrinsonState],
    to: f64,
    factor: Vec<f64>,
    t: f64,
    /// The ends of the current segment's steps still to take, once it is open.
    ends: Option<StepEnds>,
    /// The end of the step out.
    t1: f64,
    out: Outcome,
}

impl<'s> FixedSteps<'s> {
    pub(super) fn new(
        ctx: &SystemCtx<'s>,
        job: Job<'s>,
        phases: &'s mut [BrinsonState],
        dt: f64,
    ) -> Self {
        let Job {
            y, disc, from, to, ..
        } = job;
        FixedSteps {
            dt,
            breaks: ctx.load.breakpoints(),
            y,
            disc,
            phases,
            to,
            factor: vec![0.0; ctx.topo.channels()],
            t: from,
            ends: None,
            t1: from,
            out: Outcome {
                status: Status::Ok,
                steps: 0,
                rejected: 0,
                time: from,
            },
        }
    }
}

impl Control for FixedSteps<'_> {
    fn resume(
        &mut self,
        stepped: Option<bool>,
        _: &[BrinsonWire],
        drive: &SysDrive,
        cancel: &AtomicBool,
    ) -> Option<Ask> {
        if let Some(ok) = stepped {
            if !ok {
                self.out.status = Status::NonFinite;
                self.out.time = self.t;
                return None;
            }
            self.t = self.t1;
            self.out.steps += 1;
            if self.out.steps.is_multiple_of(CANCEL_EVERY) && cancel.load(Ordering::Relaxed) {
                self.out.time = self.t;
                return None;
            }
        }
        loop {
            if let Some(t1) = self.ends.as_mut().and_then(Iterator::next) {
                self.t1 = t1;
                return Some(Ask {
                    trial: Trial::Whole,
                    span: (self.t, t1),
                    held_for: t1 - self.t,
                });
            }
            if self.to - self.t <= tiny(self.to) {
                self.out.time = self.to;
                return None;
            }
            let tb = next_break(self.t, self.to, drive, self.breaks);
            factors(0.5 * (self.t + tb), drive, &mut self.factor);
            self.ends = Some(step_ends(self.t, tb, self.dt));
        }
    }

    fn trial(&mut self, _: Trial) -> TrialMut<'_> {
        TrialMut {
            y: self.y,
            disc: self.disc,
            phases: self.phases,
            factor: &self.factor,
        }
    }

    fn outcome(&self) -> Outcome {
        self.out
    }
}

/// The control a method gives a system: [`FixedSteps`] for RK4's `dt`, [`Doubling`] for the
/// adaptive solver.
#[allow(clippy::large_enum_variant)] // one per system of a call: boxing would allocate for each
pub(super) enum MethodControl<'s> {
    Fixed(FixedSteps<'s>),
    Doubling(Doubling<'s>),
}

impl<'s> MethodControl<'s> {
    pub(super) fn new(
        ctx: &SystemCtx<'s>,
        job: Job<'s>,
        phases: &'s mut [BrinsonState],
        method: Method,
    ) -> Self {
        match method {
            Method::Rk4 { dt } => MethodControl::Fixed(FixedSteps::new(ctx, job, phases, dt)),
            Method::Adaptive { .. } => {
                MethodControl::Doubling(Doubling::new(ctx, job, phases, method))
            }
        }
    }
}

impl Control for MethodControl<'_> {
    fn resume(
        &mut self,
        stepped: Option<bool>,
        wires: &[BrinsonWire],
        drive: &SysDrive,
        cancel: &AtomicBool,
    ) -> Option<Ask> {
        match self {
            MethodControl::Fixed(c) => c.resume(stepped, wires, drive, cancel),
            MethodControl::Doubling(c) => c.resume(stepped, wires, drive, cancel),
        }
    }

    fn trial(&mut self, which: Trial) -> TrialMut<'_> {
        match self {
            MethodControl::Fixed(c) => c.trial(which),
            MethodControl::Doubling(c) => c.trial(which),
        }
    }

    fn outcome(&self) -> Outcome {
        match self {
            MethodControl::Fixed(c) => c.outcome(),
            MethodControl::Doubling(c) => c.outcome(),
        }
    }
}
