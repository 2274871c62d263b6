//! Wires of the total-form law with two martensites in the bank (docs/physics.md, "Two
//! martensites in the bank"): `constitutive = Brinson`. Each wire keeps its
//! [`BrinsonState`] (fractions and branch memory) beside the bank's state vector, and its stress
//! follows from its strain, temperature and fractions ([`BrinsonLaw::solve_strain`]); nothing is
//! integrated in rate form, so no load transfer can make a wire lose strain.
//!
//! One step of `h` (RK4's `dt`, shortened to land on PWM edges and load breakpoints; in
//! `step`) is implicit in the temperature, the stresses and the phases:
//!
//! ```text
//! C (T - T_0) - rho V H (xi - xi_0) = h/2 (P_0 + P_1) - h/2 (Loss(T_0) + Loss(T))
//! sigma_w = E(xi_w) (eps_w - eps_L xi_S,w),   eps_w = (L0 - x_s)/L_A,w - 1      (taut)
//! sum_w A_w sigma_w - k_sil x_s = F   (every SDS of a chain),   F = law(sum_s x_s)
//! ```
//!
//! with the fractions from the branches at the step's end `(T, sigma)`. Per wire the enthalpy
//! equation at a given strain is monotone in `T` (heating at fixed strain only lowers `xi`,
//! cooling only raises it), per SDS the force is monotone in its contraction, per chain the
//! balance is monotone in the tension: three nested one-dimensional roots, each by Newton steps
//! kept inside a bracket. `P_1`, the Joule power at the step's end, comes from a first pass with
//! `P_1 = P_0` (a trapezoidal step, second order in `h`); the energy counters book exactly the
//! heat of the step, so `E_el - E_loss - E_lat = rho c V (T - T_init)` closes to the solver's
//! tolerance. Latent heat follows `d xi` of the step; the resistance uses the total `xi` and the
//! wire's present length, as in the Liang-Rogers mode.
//!
//! The bank's state vector keeps its meaning: `XI` is `xi_S + xi_T`, `EPS` is
//! `eps_r - (L0 - L)/L0` with `L` the wire's present length (so contraction and resistance
//! read as in the Liang-Rogers mode), `SIG` the stress. Lanes of systems take the step
//! together (`lanes`, under a constant, spring, table or joint load: lock-step groups for fixed
//! steps with averaged PWM, bare or sheathed; lanes on each system's own time for the bare
//! adaptive and resolved-PWM calls, each system under its resumable `control`), each system the
//! bits it gets alone; every other call runs this path one system at a time. A sheath couples
//! to it as to the rate form (`sheathed`).

mod adaptive;
mod control;
pub(super) mod lanes;
mod step;

use super::advance::Held;
use super::spec::{BankSpec, BrinsonSetup};
use super::Block;
use crate::error::{Result, SmaError};
use crate::integrate::{Job, Outcome, Run, SysDrive, BREAKING_STRESS};
use crate::params::{WireParams, P};
use crate::physics::brinson::{BrinsonLaw, BrinsonParams, BrinsonState, ModulusRule};
use crate::system::{DriveKind, SystemCtx};
use crate::topology::wv;
use control::{run_alone, MethodControl};
use step::System;

/// One wire's law and its stress-free austenite length `L_A`, m (fixed at installation).
#[derive(Debug, Clone, Copy)]
pub(super) struct BrinsonWire {
    law: BrinsonLaw,
    austenite_length: f64,
}

impl BrinsonWire {
    /// The wire's stress-free austenite length `L_A`, m.
    pub(super) fn austenite_length(&self) -> f64 {
        self.austenite_length
    }
}

/// The law of a wire with parameters `p`.
pub(super) fn law_of(p: &WireParams, modulus: ModulusRule) -> Result<BrinsonLaw> {
    BrinsonLaw::new(BrinsonParams {
        e_a: p.get(P::Ea),
        e_m: p.get(P::Em),
        eps_l: p.get(P::EpsR),
        c_a: p.get(P::Ca),
        c_m: p.get(P::Cm),
        m_s: p.get(P::Ms),
        m_f: p.get(P::Mf),
        a_s: p.get(P::As),
        a_f: p.get(P::Af),
        detwin_start_stress: p.get(P::DetwinStart),
        detwin_finish_stress: p.get(P::DetwinFinish),
        theta: 0.0,
        t_ref: 25.0,
        modulus,
    })
}

/// Check what the law adds to a bank spec: a load it can run with, the installation, and every
/// wire's parameters against the law's own conditions (`m_s <= a_s`).
pub(super) fn validate(spec: &BankSpec, setup: &BrinsonSetup) -> Result<()> {
    if let Some(e) = setup.pre_strain {
        if !(e.is_finite() && (0.0..=0.2).contains(&e)) {
            return Err(SmaError::arg(
                "pre_strain",
                e,
                "None or 0 <= pre_strain <= 0.2",
            ));
        }
    }
    if let Some(s) = setup.install_stress {
        if !(s.is_finite() && (0.0..=BREAKING_STRESS).contains(&s)) {
            return Err(SmaError::arg(
                "install_stress",
                s,
                format!("None or finite, 0 <= install_stress <= {BREAKING_STRESS:e} Pa"),
            ));
        }
    }
    let per_wire = !spec.overrides.is_empty();
    let wires = if per_wire { spec.n_wires() } else { 1 };
    for wire in 0..wires {
        law_of(&spec.wire_params(wire), setup.modulus).map_err(|e| match e {
            SmaError::InvalidArgument {
                name,
                value,
                allowed,
            } => SmaError::InvalidArgument {
                name,
                value,
                allowed: if per_wire {
                    format!("{allowed} with constitutive='brinson' (wire {wire})")
                } else {
                    format!("{allowed} with constitutive='brinson'")
                },
            },
            other => other,
        })?;
    }
    Ok(())
}

/// Install every wire of `block` (its systems start at bank system `first`), after the
/// Liang-Rogers initial state has set temperatures, load and stresses: each wire gets its law,
/// its installed state at its temperature and installed stress, and its austenite length so
/// that it is `L0` long as installed; then every system is brought to equilibrium with its load
/// at constant temperature, and the energy counters start at zero.
pub(super) fn install_block(
    spec: &BankSpec,
    setup: &BrinsonSetup,
    first: usize,
    block: &mut Block,
) -> Result<()> {
    let topo = spec.topology;
    let w = topo.wires();
    let n = block.n * w;
    let memory = |_| SmaError::TooLarge {
        requested: n as u128,
        what: "wires",
        allowed: "not enough memory for the wires' laws and phase states".into(),
    };
    let mut wires = Vec::new();
    wires.try_reserve_exact(n).map_err(memory)?;
    let mut phases = Vec::new();
    phases.try_reserve_exact(n).map_err(memory)?;
    for s in 0..block.n {
        let y = block.state.y.column(s);
        for i in 0..w {
            let k = s * w + i;
            let c = &block.consts[k];
            let law = law_of(&spec.wire_params((first + s) * w + i), setup.modulus)?;
            let stress = setup.install_stress.unwrap_or(y[i * wv::N + wv::SIG]);
            let t = y[i * wv::N + wv::T];
            let inst = law.install(
                setup.initial_martensite,
                c.length,
                stress,
                t,
                setup.pre_strain,
            )?;
            wires.push(BrinsonWire {
                law,
                austenite_length: inst.austenite_length,
            });
            phases.push(inst.state);
        }
    }
    block.brinson = wires;
    block.state.phases = phases;
    let drive = SysDrive {
        level: vec![0.0; topo.channels()],
        duty: vec![0.0; topo.channels()],
        resolved_period: None,
        t0: 0.0,
    };
    for s in 0..block.n {
        let ctx = SystemCtx {
            topo,
            consts: &block.consts[s * w..(s + 1) * w],
            load: &spec.load,
            load_scale: block.load_scale[s],
            silicone_stiffness: spec.silicone_stiffness,
            circuit: spec.circuit,
            kind: DriveKind::Current,
        };
        let st = &mut block.state;
        let mut y = st.y.column_mut(s);
        let mut d = st.disc.column_mut(s);
        let (y, d) = (y.as_mut_slice(), d.as_mut_slice());
        // The installed stress is taken up at once, at the installation's temperature.
        let mut sys = System::new(&ctx, &block.brinson[s * w..(s + 1) * w]);
        let held: Vec<f64> = (0..w).map(|i| y[i * wv::N + wv::T]).collect();
        let phases = &mut st.phases[s * w..(s + 1) * w];
        if !sys.step(y, d, phases, &drive, &drive.duty, Some(&held), (0.0, 0.0)) {
            return Err(SmaError::arg(
                "install_stress",
                setup.install_stress.unwrap_or(f64::NAN),
                "a state the load can be balanced with (the installation's equilibrium did not converge)",
            ));
        }
        for i in 0..w {
            for v in [wv::E_EL, wv::E_LOSS, wv::E_LAT] {
                y[i * wv::N + v] = 0.0;
            }
        }
    }
    Ok(())
}

/// Advance one system over `job` with steps of at most the method's `dt` (or error-controlled
/// steps, `adaptive`), ending steps on the drive's PWM edges and the load's breakpoints. `ramp`: prescribed temperature rates per wire,
/// K/s (the caller books the chamber's heat). On a failure the last finite state is kept.
pub(super) fn integrate(
    ctx: &SystemCtx,
    wires: &[BrinsonWire],
    phases: &mut [BrinsonState],
    job: Job,
    drive: &SysDrive,
    run: &Run,
    ramp: Option<&[f64]>,
) -> Outcome {
    let control = MethodControl::new(ctx, job, phases, run.method);
    run_alone(ctx, wires, control, drive, run, ramp)
}

/// [`integrate`] system `i` of `block` alone over `span` (the bank's scalar path) and record
/// it; `at`: the bank index of the block's first system and the steps already taken this call.
/// A prescribed temperature ramps every wire to its target, and the chamber's heat is booked as
/// for the rate form.
pub(super) fn integrate_alone(
    call: &super::advance::Call,
    block: &mut Block,
    i: usize,
    span: (f64, f64),
    sd: &SysDrive,
    at: (usize, u64),
) {
    let shared = &call.shared;
    let w = shared.topo.wires();
    let (first, steps_before) = at;
    let mut held = Held::default();
    if let Some(target) = call.temperature {
        held.add(block, i, first, target, span);
    }
    let ramp = call.temperature.map(|_| &held.rate[..]);
    let ctx = SystemCtx {
        topo: shared.topo,
        consts: &block.consts[i * w..(i + 1) * w],
        load: shared.load,
        load_scale: block.load_scale[i],
        silicone_stiffness: shared.silicone_stiffness,
        circuit: shared.circuit,
        kind: shared.kind,
    };
    let st = &mut block.state;
    let mut y = st.y.column_mut(i);
    let mut d = st.disc.column_mut(i);
    let job = Job {
        y: y.as_mut_slice(),
        disc: d.as_mut_slice(),
        last_h: &mut st.last_h[i],
        from: span.0,
        to: span.1,
    };
    let laws = &block.brinson[i * w..(i + 1) * w];
    let phases = &mut st.phases[i * w..(i + 1) * w];
    let mut out = integrate(&ctx, laws, phases, job, sd, &call.run, ramp);
    out.steps += steps_before;
    if let Some(target) = call.temperature {
        super::advance::book_chamber_heat(block, i, first, target, out.status, &held.start);
    }
    super::advance::record(block, i, out);
}

impl super::Bank {
    /// The wires' constitutive law.
    pub fn constitutive(&self) -> super::Constitutive {
        self.constitutive
    }

    /// Detwinned (stress-induced) martensite fraction `xi_S` of every wire, system-major. Under
    /// `LiangRogers`, whose martensite is always the stretched, oriented one, it is the
    /// martensite fraction.
    pub fn detwinned_fraction(&self) -> Result<Vec<f64>> {
        self.fraction(|s| s.xi_s, Some(wv::XI))
    }

    /// Twinned (temperature-induced) martensite fraction `xi_T` of every wire, system-major
    /// (0 under `LiangRogers`).
    pub fn twinned_fraction(&self) -> Result<Vec<f64>> {
        self.fraction(|s| s.xi_t, None)
    }

    /// A fraction of every wire from its phase state, or (Liang-Rogers) the state variable
    /// `var` (`None`: zero).
    fn fraction(&self, of: impl Fn(&BrinsonState) -> f64, var: Option<usize>) -> Result<Vec<f64>> {
        let w = self.topo.wires();
        let mut out = super::readout::room(self.n * w, "wire values")?;
        for b in &self.blocks {
            if b.state.phases.is_empty() {
                for s in 0..b.n {
                    let y = b.state.y.column(s);
                    out.extend((0..w).map(|i| var.map_or(0.0, |v| y[i * wv::N + v])));
                }
            } else {
                out.extend(b.state.phases.iter().map(&of));
            }
        }
        Ok(out)
    }
}
