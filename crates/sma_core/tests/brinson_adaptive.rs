//! The error-controlled step of the total-form law (docs/physics.md, "Two martensites in the
//! bank", the adaptive step): convergence to the fine fixed step as the tolerance falls, the
//! energy balance, the band end, and the joint.

mod common;
use common::*;
use sma_core::physics::brinson::InitialMartensite;
use sma_core::topology::wv;
use sma_core::*;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

const AREA: f64 = PI * 0.15e-3 * 0.15e-3 / 4.0;

fn adaptive(rtol: f64) -> Method {
    Method::Adaptive {
        rtol,
        atol: rtol,
        max_steps: 1_000_000,
        h_min: 0.0,
        h_max: 0.05,
    }
}

fn brinson(s: BankSpec) -> Bank {
    let mut s = s;
    s.constitutive = Constitutive::Brinson(BrinsonSetup::default());
    Bank::new(s).unwrap()
}

fn averaged(bank: &mut Bank, duration: f64, amps: f64, duty: f64, method: Method) {
    drive_at(bank, duration, DriveKind::Current, amps, duty, method);
    assert_eq!(bank.status().unwrap(), vec![0]);
}

/// 0.9 A at half duty for 0.3 s under 10 MPa, ending inside the band (the fixed step's order
/// test): the adaptive result approaches the fixed step's at 12.5 us (itself within about 1e-9 K
/// of the limit) as the tolerance falls, about as `rtol^(2/3)` for a second-order step (1.3e-3,
/// 8.2e-5, 3.7e-6 K at rtol 1e-4, 1e-6, 1e-8), in far fewer steps than the fixed step.
#[test]
fn converges_to_the_fine_fixed_step_as_the_tolerance_falls() {
    let run = |method: Method| -> (f64, f64, u64) {
        let mut bank = brinson(spec(1, 1, Load::Constant { force: 10e6 * AREA }));
        averaged(&mut bank, 0.3, 0.9, 0.5, method);
        (
            bank.wire_var(wv::T).unwrap()[0],
            bank.sds_contraction().unwrap()[0],
            bank.steps().unwrap().0[0],
        )
    };
    let (t_ref, x_ref, _) = run(rk4(1.25e-5));
    let errors: Vec<(f64, f64, u64)> = [1e-4, 1e-6, 1e-8]
        .iter()
        .map(|&tol| {
            let (t, x, n) = run(adaptive(tol));
            ((t - t_ref).abs(), (x - x_ref).abs(), n)
        })
        .collect();
    eprintln!("reference T {t_ref} C, x {x_ref} m; adaptive |dT|, |dx|, steps: {errors:?}");
    assert!(x_ref > 1e-3, "inside the band: {x_ref}");
    for w in errors.windows(2) {
        assert!(w[1].0 < 0.3 * w[0].0 && w[1].1 < 0.3 * w[0].1, "{errors:?}");
    }
    let last = errors[2];
    assert!(last.0 < 1e-5 && last.1 < 1e-8, "{errors:?}");
    assert!(
        last.2 < 24_000,
        "fewer steps than the fixed step: {errors:?}"
    );
}

/// The 14 V pulse and its cooling on a set of two strands: the counters close,
/// `E_el - E_loss - E_lat = rho c V (T - T_init)`, to the solver's tolerance, at any step.
#[test]
fn energy_closes() {
    let mut s = spec(1, 1, Load::Constant { force: 10e6 * AREA });
    s.topology = Topology::new(1, 1, 1, 2).unwrap();
    s.circuit.lead_resistance = 2.38;
    let mut bank = brinson(s);
    voltage(&mut bank, 0.3, 14.0, adaptive(1e-6));
    let xi = bank.wire_var(wv::XI).unwrap();
    assert!(xi.iter().all(|&x| x < 0.05), "{xi:?}");
    voltage(&mut bank, 3.0, 0.0, adaptive(1e-6));
    let (el, lost, lat, stored) = (
        bank.wire_var(wv::E_EL).unwrap(),
        bank.wire_var(wv::E_LOSS).unwrap(),
        bank.wire_var(wv::E_LAT).unwrap(),
        bank.stored_heat().unwrap(),
    );
    for k in 0..2 {
        let closure = (el[k] - lost[k] - lat[k] - stored[k]) / el[k];
        assert!(closure.abs() < 1e-9, "{closure}");
    }
}

/// Heated through its band under 10 N, a lone wire ends exactly in austenite (`xi = 0`, no
/// step past the band end) at the closed-form length `L_A (1 + sigma/E_A)`,
/// `L_A = L0/(1 + eps_L + sigma/E_M)`; the fractions stay in [0, 1] on the way.
#[test]
fn band_end_is_exact() {
    let force = 10.0;
    let mut bank = brinson(spec(1, 1, Load::Constant { force }));
    for _ in 0..40 {
        averaged(&mut bank, 0.05, 0.8, 1.0, adaptive(1e-6));
        let (xs, xt) = (
            bank.detwinned_fraction().unwrap()[0],
            bank.twinned_fraction().unwrap()[0],
        );
        assert!((0.0..=1.0).contains(&xs) && (0.0..=1.0).contains(&xt) && xs + xt <= 1.0);
    }
    assert_eq!(bank.wire_var(wv::XI).unwrap()[0], 0.0);
    let sigma = force / AREA;
    let l0 = 0.08;
    let closed = l0 - l0 / (1.0 + 0.05 + sigma / 28e9) * (1.0 + sigma / 83e9);
    let x = bank.sds_contraction().unwrap()[0];
    assert!((x - closed).abs() < 1e-12, "{x} vs {closed}");
}

/// The joint's static balance (as in `brinson_joint.rs`: agonist in austenite, detwinned
/// antagonist, 1e4 N/m line) reached with error-controlled steps: the same angle as by hand, and
/// the steps grow once the joint has settled.
#[test]
fn joint_settles_to_the_static_balance() {
    let j = Joint {
        moment_arm: 0.014,
        inertia: 1.7e-4,
        damping: 0.02,
        tendon_stiffness: 1e4,
        tendon_preload: 0.5,
        gravity_torque: 0.025,
        load_torque: 0.0,
        load_torque_slope: 0.0,
    };
    let mut s = spec(1, 1, Load::Joint(j.clone()));
    // The agonist ends at 690 MPa, beyond the bearing stress: without unrecoverable strain, so
    // that its length is the elastic one of the hand balance.
    s.params = WireParams::table_a1().with(P::TripCoefficient, 0.0);
    s.constitutive = Constitutive::Brinson(BrinsonSetup {
        initial_martensite: InitialMartensite::Detwinned,
        ..BrinsonSetup::default()
    });
    let mut bank = Bank::new(s).unwrap();
    let amps = [0.6, 0.0];
    let du = [1.0];
    let d = Drive {
        kind: DriveKind::Current,
        level: Broadcast {
            data: &amps,
            rows: 1,
            cols: 2,
        },
        duty: Broadcast {
            data: &du,
            rows: 1,
            cols: 1,
        },
        resolved_period: None,
    };
    bank.advance(1.6, &d, adaptive(1e-7), &AtomicBool::new(false))
        .unwrap();
    let steps = bank.steps().unwrap().0[0];
    assert_eq!(bank.wire_var(wv::XI).unwrap()[0], 0.0);
    let (k, l0, e_a, e_m, eps_l, r) = (1e4, 0.08, 83e9, 28e9, 0.05, j.moment_arm);
    let p = [j.tendon_preload + j.gravity_torque / r, j.tendon_preload];
    let l_a = [
        l0 / (1.0 + eps_l + p[0] / AREA / e_m),
        l0 / (1.0 + eps_l + p[1] / AREA / e_m),
    ];
    let residual = |theta: f64| {
        let f0 = (p[0] + k * (l0 - l_a[0] - r * theta)) / (1.0 + k * l_a[0] / (AREA * e_a));
        let f1 = (p[1] + k * (l0 - l_a[1] * (1.0 + eps_l) + r * theta))
            / (1.0 + k * l_a[1] / (AREA * e_m));
        r * (f0 - f1) - j.gravity_torque * theta.cos()
    };
    let mut theta = 0.0;
    for _ in 0..50 {
        let d = (residual(theta + 1e-7) - residual(theta - 1e-7)) / 2e-7;
        theta -= residual(theta) / d;
    }
    let (a, w) = bank.joint().unwrap();
    eprintln!(
        "theta {} (hand {theta}), omega {}, {steps} steps",
        a[0], w[0]
    );
    assert!((a[0] - theta).abs() < 1e-9, "{} vs {theta}", a[0]);
    // Settled: the last 0.4 s at rest take few steps.
    bank.advance(0.4, &d, adaptive(1e-7), &AtomicBool::new(false))
        .unwrap();
    let rest = bank.steps().unwrap().0[0];
    assert!(rest < 200, "{rest} steps at rest");
}

/// Bad tolerances are refused by name.
#[test]
fn bad_tolerances_name_the_parameter() {
    let bank = brinson(spec(1, 1, Load::Constant { force: 1.0 }));
    let (lv, du) = ([0.0], [1.0]);
    let d = Drive {
        kind: DriveKind::Current,
        level: Broadcast {
            data: &lv,
            rows: 1,
            cols: 1,
        },
        duty: Broadcast {
            data: &du,
            rows: 1,
            cols: 1,
        },
        resolved_period: None,
    };
    let bad = Method::Adaptive {
        rtol: -1.0,
        atol: 1e-6,
        max_steps: 100,
        h_min: 0.0,
        h_max: 1.0,
    };
    assert_eq!(
        bank.check_call(1.0, &d, bad).unwrap_err().field(),
        Some("rtol/atol")
    );
}
