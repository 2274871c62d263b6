//! The total-form law's implicit step solves its equations, whichever way it finds the root
//! (all unknowns of a chain at once by Newton, or the nested monotone roots where Newton gives
//! up): the stress equation's evaluation at a trial point against the law's own solve, and at
//! every step's end of the paper's SDS through heating, a hold and cooling, bare and cast, every
//! SDS's force balance and the load law.

mod common;
use common::*;
use sma_core::physics::brinson::STRESS_TOLERANCE;
use sma_core::physics::{BrinsonLaw, BrinsonParams, InitialMartensite, Sheath};
use sma_core::topology::wv;
use sma_core::*;
use std::f64::consts::PI;

const AREA: f64 = PI * 0.15e-3 * 0.15e-3 / 4.0;

/// `stress_equation` at `solve_strain`'s root: the residual within the solve's tolerance, the
/// solve's tangents `d sigma/d eps = E / r_sigma` and `d sigma/dT = -r_T / r_sigma`, and the
/// slopes `r_sigma`, `r_T` against central differences of the residual inside one branch: a
/// detwinning cold wire, a recovering hot one under stress, a frozen one.
#[test]
fn the_stress_equation_is_the_solve_s_equation() {
    let law = BrinsonLaw::new(BrinsonParams::table_a1()).unwrap();
    let cases = [
        // (installed as, at T, installed stress, strain, evaluated at T)
        (InitialMartensite::Twinned, 25.0, 0.0, 0.012, 25.0),
        (InitialMartensite::Detwinned, 25.0, 150e6, 0.052, 80.0),
        (InitialMartensite::Detwinned, 25.0, 150e6, 0.054, 30.0),
    ];
    for (kind, t0, s0, eps, t) in cases {
        let state = law.initial_state(kind, t0, s0).unwrap();
        let r = law.solve_strain_with(&state, eps, t, 0.0).unwrap();
        assert!(!r.slack && r.sigma > 0.0, "{r:?}");
        let eq = law.stress_equation(&state, eps, t, r.sigma, 0.0);
        assert_eq!(eq.phases, r.phases);
        assert!(
            eq.residual.abs() <= STRESS_TOLERANCE * eq.dr_dsigma,
            "{eq:?}"
        );
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
        assert!(
            rel(eq.modulus / eq.dr_dsigma, r.dsigma_deps) < 1e-12,
            "{eq:?} {r:?}"
        );
        assert!(
            rel(-eq.dr_dt / eq.dr_dsigma, r.dsigma_dt) < 1e-12,
            "{eq:?} {r:?}"
        );
        // Central differences, small enough to stay on the branch.
        let (ds, dt) = (1e3, 1e-5);
        let at = |tt: f64, s: f64| law.stress_equation(&state, eps, tt, s, 0.0).residual;
        let fd_s = (at(t, r.sigma + ds) - at(t, r.sigma - ds)) / (2.0 * ds);
        let fd_t = (at(t + dt, r.sigma) - at(t - dt, r.sigma)) / (2.0 * dt);
        assert!(rel(fd_s, eq.dr_dsigma) < 1e-6, "{fd_s} {}", eq.dr_dsigma);
        assert!(
            (fd_t - eq.dr_dt).abs() < 1e-6 * eq.dr_dt.abs().max(1e5),
            "{fd_t} {}",
            eq.dr_dt
        );
    }
}

/// The paper's SDS (4 sets of 2 strands, 14 V through 2.38 ohm leads and the 1 ohm sampling
/// resistor) against its 500 N/m bias spring with 0.5 N of preload, bare and in the 8-shell cast,
/// heated until half transformed, held at a duty of 0.03, then cooled for 3 s: after every step
/// the wires' pull `sum A sigma` is the chain's tension to 5e-8 N (the step's tolerance on the
/// contraction, 1e-13 m, times the SDS's stiffness, about 1.5e5 N/m, allows 1.5e-8 N) and the
/// tension is the spring's at the chain's contraction to 1e-9 N (its tolerance: 1e-10 N), and
/// cooling brings martensite back.
#[test]
fn every_step_ends_in_balance_with_the_spring() {
    let sheaths = [
        None,
        Some(Sheath::ecoflex_00_30(2.4e-3, 25e-3, 8, 0.15e-3, Some(8)).unwrap()),
    ];
    for sheath in sheaths {
        let mut s = spec(
            1,
            4,
            Load::Spring {
                stiffness: 500.0,
                preload: 0.5,
            },
        );
        s.topology = Topology::new(1, 1, 4, 2).unwrap();
        s.circuit.lead_resistance = 2.38;
        s.sheath = sheath;
        s.constitutive = Constitutive::Brinson(BrinsonSetup::default());
        let mut bank = Bank::new(s).unwrap();
        let check = |bank: &Bank| {
            let sig = bank.wire_var(wv::SIG).unwrap();
            let f = bank.chain_force().unwrap()[0];
            let x = bank.chain_contraction().unwrap()[0];
            let pull: f64 = sig.iter().map(|s| AREA * s).sum();
            assert!((pull - f).abs() < 5e-8, "pull {pull} tension {f}");
            assert!((0.5 + 500.0 * x - f).abs() < 1e-9, "{f} at {x}");
        };
        let step = |bank: &mut Bank, volts: f64, duty: f64, dt: f64| {
            drive_at(bank, dt, DriveKind::Voltage, volts, duty, rk4(dt));
            assert_eq!(bank.status().unwrap(), vec![0]);
            check(bank);
            let xi = bank.wire_var(wv::XI).unwrap();
            xi.iter().sum::<f64>() / xi.len() as f64
        };
        let mut heated = 0;
        while step(&mut bank, 14.0, 1.0, 2e-4) > 0.5 {
            heated += 1;
            assert!(heated < 5000, "not half transformed after 1 s");
        }
        let mut held = 0.0;
        for _ in 0..500 {
            held = step(&mut bank, 14.0, 0.03, 2e-4);
        }
        let mut cooled = 0.0;
        for _ in 0..3000 {
            cooled = step(&mut bank, 0.0, 1.0, 1e-3);
        }
        assert!(cooled > held + 0.1, "{held} -> {cooled}");
    }
}
