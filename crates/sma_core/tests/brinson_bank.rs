//! The total-form law with two martensites in the bank (docs/physics.md, "Two martensites in
//! the bank"): the paper's "n sets the force, m the stroke" with one of three wires heated, no
//! drift over a load-transfer cycle, the isothermal loops below M_s and above A_f, the
//! constant-stress thermal cycle, the energy balance bare and cast, and the refused inputs.

mod common;
use common::*;
use sma_core::physics::Sheath;
use sma_core::topology::wv;
use sma_core::*;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

const AREA: f64 = PI * 0.15e-3 * 0.15e-3 / 4.0;
const L0: f64 = 0.080;
const E_A: f64 = 83e9;
const E_M: f64 = 28e9;
const EPS_L: f64 = 0.05;

fn with_law(mut s: BankSpec, setup: BrinsonSetup) -> Bank {
    s.constitutive = Constitutive::Brinson(setup);
    Bank::new(s).unwrap()
}

fn zero_drive<'a>(lv: &'a [f64; 1], du: &'a [f64; 1]) -> Drive<'a> {
    Drive {
        kind: DriveKind::Current,
        level: Broadcast {
            data: lv,
            rows: 1,
            cols: 1,
        },
        duty: Broadcast {
            data: du,
            rows: 1,
            cols: 1,
        },
        resolved_period: None,
    }
}

/// Every wire on a linear ramp to `temps` (C, one per wire) over `duration`, without current.
fn ramp(bank: &mut Bank, duration: f64, temps: &[f64], dt: f64) {
    let (lv, du) = ([0.0], [1.0]);
    let t = Broadcast {
        data: temps,
        rows: 1,
        cols: temps.len(),
    };
    let options = CallOptions::default();
    bank.advance_prescribed(
        duration,
        &zero_drive(&lv, &du),
        &t,
        rk4(dt),
        options,
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(bank.status().unwrap(), vec![0]);
}

fn one(bank: &Bank, read: fn(&Bank) -> Result<Vec<f64>>) -> f64 {
    read(bank).unwrap()[0]
}

/// One of three parallel wires heated to austenite under 10 N, against a lone wire under the
/// same 10 N: the closed form of each stroke is `L0 - L_A (1 + sigma/E_A)` with
/// `L_A = L0/(1 + eps_L + sigma_install/E_M)` (the cold wires go slack), so the strokes differ
/// by the cold wires' elastic stretch only. The rate form loses transformation strain instead.
#[test]
fn one_of_three_wires_strokes_like_a_lone_wire() {
    let force = 10.0;
    let stroke = |law: Constitutive, channels: usize| -> f64 {
        let mut s = spec(1, channels, Load::Constant { force });
        s.constitutive = law;
        let mut bank = Bank::new(s).unwrap();
        let mut temps = vec![25.0; channels];
        temps[0] = 160.0;
        ramp(&mut bank, 1.0, &temps, 1e-4);
        if law != Constitutive::LiangRogers {
            assert!(one(&bank, |b| b.wire_var(wv::XI)) < 1e-12);
        }
        bank.sds_contraction().unwrap()[0]
    };
    let brinson = Constitutive::Brinson(BrinsonSetup::default());
    let (lone, three) = (stroke(brinson, 1), stroke(brinson, 3));
    let sigma = force / AREA;
    let closed = |installed: f64| L0 - L0 / (1.0 + EPS_L + installed / E_M) * (1.0 + sigma / E_A);
    eprintln!("brinson: lone {lone:.6e} m, one of three {three:.6e} m");
    assert!((lone - closed(sigma)).abs() < 1e-12, "{lone}");
    assert!((three - closed(sigma / 3.0)).abs() < 1e-12, "{three}");
    // About 1 mm apart, all of it the cold wires' elastic stretch (566 vs 189 MPa over E_M).
    assert!((lone - three - 0.96e-3).abs() < 0.01e-3, "{}", lone - three);
    let (lr_lone, lr_three) = (
        stroke(Constitutive::LiangRogers, 1),
        stroke(Constitutive::LiangRogers, 3),
    );
    eprintln!("liang_rogers: lone {lr_lone:.6e} m, one of three {lr_three:.6e} m");
    // The rate form loses transformation strain in the load transfer instead (docs/model.md,
    // "Second edition"): 4.0 against 3.18 mm.
    assert!((lr_lone - 4.0e-3).abs() < 2e-6 && (lr_three - 3.18e-3).abs() < 0.01e-3);
}

/// Two histories ending at the same fractions, stress and temperature end at the same strain:
/// one of three wires heated to austenite and cooled back (its load goes to it alone and back
/// to all three) against three wires left alone.
#[test]
fn no_drift_over_a_load_transfer_cycle() {
    let setup = BrinsonSetup::default();
    let mut cycled = with_law(spec(1, 3, Load::Constant { force: 10.0 }), setup);
    let still = with_law(spec(1, 3, Load::Constant { force: 10.0 }), setup);
    ramp(&mut cycled, 1.0, &[160.0, 25.0, 25.0], 1e-4);
    ramp(&mut cycled, 1.0, &[25.0, 25.0, 25.0], 1e-4);
    let (a, b) = (
        cycled.wire_var(wv::EPS).unwrap(),
        still.wire_var(wv::EPS).unwrap(),
    );
    for ((ea, eb), (xa, xb)) in a.iter().zip(&b).zip(
        cycled
            .detwinned_fraction()
            .unwrap()
            .iter()
            .zip(&still.detwinned_fraction().unwrap()),
    ) {
        assert_eq!((*xa, *xb), (1.0, 1.0));
        assert!((ea - eb).abs() < 1e-9, "{ea} {eb}");
    }
    let (sa, sb) = (
        cycled.wire_var(wv::SIG).unwrap(),
        still.wire_var(wv::SIG).unwrap(),
    );
    for (x, y) in sa.iter().zip(&sb) {
        assert!((x - y).abs() < 1e-9 * y, "{x} {y}");
    }
}

/// Stress and strain (from `L_A`) of a one-wire bank whose contraction is prescribed.
fn loop_points(bank: &mut Bank, t_end: f64, temp: f64, steps: usize) -> Vec<(f64, f64, f64)> {
    let la = L0 / (1.0 + bank_strain0(bank));
    let mut out = Vec::new();
    for _ in 0..steps {
        ramp(bank, t_end / steps as f64, &[temp], 1e-3);
        let x = one(bank, |b| b.sds_contraction());
        out.push(((L0 - x) / la - 1.0, one(bank, |b| b.wire_var(wv::SIG)), x));
    }
    out
}

/// Installed strain from `L_A` of a fresh wire at zero stress: eps_L if detwinned, 0 otherwise.
fn bank_strain0(bank: &Bank) -> f64 {
    EPS_L * one(bank, |b| b.detwinned_fraction())
}

#[test]
fn isothermal_loop_below_m_s_detwins_and_keeps_its_strain() {
    let load = Load::Prescribed {
        t: vec![0.0, 1.0, 2.0],
        x: vec![0.0, -0.06 * L0, 0.0],
    };
    let setup = BrinsonSetup {
        initial_martensite: sma_core::physics::brinson::InitialMartensite::Twinned,
        ..BrinsonSetup::default()
    };
    let mut bank = with_law(spec(1, 1, load), setup);
    assert_eq!(one(&bank, |b| b.twinned_fraction()), 1.0);
    let pts = loop_points(&mut bank, 2.0, 25.0, 200);
    let (s_s, s_f) = (70e6, 120e6);
    for &(eps, sigma, _) in &pts[..100] {
        if eps < s_s / E_M - 1e-12 {
            // Elastic twinned martensite.
            assert!(
                (sigma - E_M * eps).abs() < 1e-3 * E_M * eps.abs() + 1.0,
                "{eps} {sigma}"
            );
        } else if eps > 0.005 && eps < 0.045 {
            // The plateau between the critical stresses.
            assert!(sigma > s_s && sigma < s_f, "{eps} {sigma}");
        }
    }
    // Fully detwinned at the largest stretch: elastic from eps_L.
    let (eps, sigma, _) = pts[99];
    assert!((eps - 0.06).abs() < 1e-9, "{:?}", &pts[95..100]);
    assert!((sigma - E_M * (eps - EPS_L)).abs() < 1.0, "{sigma}");
    assert_eq!(one(&bank, |b| b.detwinned_fraction()), 1.0);
    // Unloaded: the wire keeps its detwinned strain (the chain is slack at the start
    // position; the SDS hangs on the straight wire at zero stress, up to rounding).
    assert!(one(&bank, |b| b.wire_var(wv::SIG)).abs() < 1e-3);
    assert_eq!(one(&bank, |b| b.chain_force()), 0.0);
    let residual = -one(&bank, |b| b.wire_contraction());
    assert!((residual - EPS_L * L0).abs() < 1e-12, "{residual}");
}

#[test]
fn superelastic_loop_above_a_f_with_shifted_plateaus() {
    let t = 100.0;
    let load = Load::Prescribed {
        t: vec![0.0, 1.0, 2.0],
        x: vec![0.0, -0.07 * L0, 0.0],
    };
    let mut s = spec(1, 1, load);
    s.initial_temperature = Some(t);
    let mut bank = with_law(s, BrinsonSetup::default());
    assert_eq!(one(&bank, |b| b.wire_var(wv::XI)), 0.0); // installed above A_f: austenite
    let pts = loop_points(&mut bank, 2.0, t, 400);
    let forward = (70e6 + 10e6 * (t - 54.5), 120e6 + 10e6 * (t - 54.5));
    let reverse = (12e6 * (t - 79.7), 12e6 * (t - 71.5));
    for (k, &(eps, sigma, _)) in pts.iter().enumerate() {
        let loading = k < 200;
        if eps > 0.012 && eps < 0.045 {
            let (lo, hi) = if loading { forward } else { reverse };
            assert!(sigma > lo && sigma < hi, "{k} {eps} {sigma} {lo} {hi}");
        }
        if loading && eps < forward.0 / E_A - 1e-6 {
            assert!((sigma - E_A * eps).abs() < 1.0, "{eps} {sigma}");
        }
    }
    // Back to austenite at the start length: no residual strain.
    assert_eq!(one(&bank, |b| b.wire_var(wv::XI)), 0.0);
    assert!(one(&bank, |b| b.sds_contraction()).abs() < 1e-12);
}

/// Under a constant 200 MPa (above the detwinning band), heating recovers on the cosine of
/// `a_A (T - A_s - sigma/C_A)` and cooling forms detwinned martensite between
/// `M_s + (sigma - s_f)/C_M` and `M_s + (sigma - s_s)/C_M`.
#[test]
fn constant_stress_thermal_cycle_with_shifted_temperatures() {
    let sigma = 200e6;
    let mut bank = with_law(
        spec(
            1,
            1,
            Load::Constant {
                force: sigma * AREA,
            },
        ),
        BrinsonSetup::default(),
    );
    let (a_s, a_f) = (71.5 + sigma / 12e6, 79.7 + sigma / 12e6);
    let (m_f, m_s) = (54.5 + (sigma - 120e6) / 10e6, 54.5 + (sigma - 70e6) / 10e6);
    let mut t = 25.0;
    let mut worst: f64 = 0.0;
    for k in 0..=200 {
        let next = 25.0 + 100.0 * k as f64 / 200.0;
        if next > t {
            ramp(&mut bank, 0.01, &[next], 1e-3);
        }
        t = next;
        let expect = if t <= a_s {
            1.0
        } else if t >= a_f {
            0.0
        } else {
            0.5 * (1.0 + (PI * (t - a_s) / (a_f - a_s)).cos())
        };
        worst = worst.max((one(&bank, |b| b.wire_var(wv::XI)) - expect).abs());
    }
    assert!(worst < 1e-9, "heating {worst}");
    assert!(
        (one(&bank, |b| b.sds_contraction())
            - (EPS_L + sigma / E_M - sigma / E_A) / (1.0 + EPS_L + sigma / E_M) * L0)
            .abs()
            < 1e-12
    );
    worst = 0.0;
    for k in 0..=200 {
        let next = 125.0 - 100.0 * k as f64 / 200.0;
        ramp(&mut bank, 0.01, &[next], 1e-3);
        let expect = if next >= m_s {
            0.0
        } else if next <= m_f {
            1.0
        } else {
            0.5 * (1.0 - (PI * (m_s - next) / (m_s - m_f)).cos())
        };
        worst = worst.max((one(&bank, |b| b.detwinned_fraction()) - expect).abs());
    }
    assert!(worst < 1e-9, "cooling {worst}");
    assert!(one(&bank, |b| b.sds_contraction()).abs() < 1e-12);
}

/// The paper's set of 2 strands (14 V, 1 ohm sampling, 2.38 ohm leads) under 10 MPa, 0.3 s on
/// and 3 s off: the energy closes to the solver's tolerance bare and to 1e-6 cast, both
/// transform and the cast wire is back to martensite.
#[test]
fn energy_closes_bare_and_cast() {
    for sheath in [
        None,
        Some(Sheath::ecoflex_00_30(2.4e-3, 25e-3, 8, 0.15e-3, Some(8)).unwrap()),
    ] {
        let mut s = spec(1, 1, Load::Constant { force: 10e6 * AREA });
        s.topology = Topology::new(1, 1, 1, 2).unwrap();
        s.circuit.lead_resistance = 2.38;
        s.sheath = sheath;
        let mut bank = with_law(s, BrinsonSetup::default());
        voltage(&mut bank, 0.3, 14.0, rk4(1e-4));
        let xi_hot = bank.wire_var(wv::XI).unwrap();
        voltage(&mut bank, 3.0, 0.0, rk4(1e-4));
        let (el, lost, lat) = (
            bank.wire_var(wv::E_EL).unwrap(),
            bank.wire_var(wv::E_LOSS).unwrap(),
            bank.wire_var(wv::E_LAT).unwrap(),
        );
        let (stored, cast) = (
            bank.stored_heat().unwrap(),
            bank.sheath_stored_heat().unwrap(),
        );
        for k in 0..2 {
            let closure = (el[k] - lost[k] - lat[k] - stored[k] - cast[k]) / el[k];
            assert!(
                closure.abs() < if sheath.is_some() { 1e-6 } else { 1e-9 },
                "{closure}"
            );
            assert!(xi_hot[k] < 0.05, "{xi_hot:?}");
        }
        if sheath.is_some() {
            assert!(bank.wire_var(wv::XI).unwrap().iter().all(|&x| x > 0.999));
        }
    }
}

#[test]
fn refused_inputs_name_the_parameter() {
    let setup = BrinsonSetup::default();
    let name = |s: BankSpec| Bank::new(s).unwrap_err().field().map(str::to_string);
    let mut s = spec(1, 1, Load::Constant { force: 1.0 });
    s.constitutive = Constitutive::Brinson(setup);
    s.params = WireParams::table_a1().with(P::DetwinFinish, 60e6);
    assert_eq!(name(s.clone()).as_deref(), Some("detwin_finish_stress"));
    s.params = WireParams::table_a1();
    s.constitutive = Constitutive::Brinson(BrinsonSetup {
        pre_strain: Some(0.5),
        ..setup
    });
    assert_eq!(name(s.clone()).as_deref(), Some("pre_strain"));
    s.constitutive = Constitutive::Brinson(setup);
    s.params = WireParams::table_a1().with(P::Ms, 75.0).with(P::Af, 90.0);
    assert_eq!(name(s.clone()).as_deref(), Some("a_s"));
}

/// A minor loop under a constant 200 MPa (heated into the band, cooled part way back, heated
/// through): the fractions move continuously, at most the steepest branch's slope times the
/// temperature step (`xi_0/2 a_A`, 0.19/K, or `a_M/2`, 0.31/K in the cooling band's
/// temperature), never by a jump.
#[test]
fn minor_loop_without_jumps() {
    let sigma = 200e6;
    let mut bank = with_law(
        spec(
            1,
            1,
            Load::Constant {
                force: sigma * AREA,
            },
        ),
        BrinsonSetup::default(),
    );
    ramp(&mut bank, 0.5, &[92.0], 1e-3);
    let (mut t, mut xi): (f64, f64) = (92.0, one(&bank, |b| b.wire_var(wv::XI)));
    assert!(xi > 0.2 && xi < 0.8, "{xi}");
    let mut worst: f64 = 0.0;
    for target in [62.0_f64, 100.0] {
        let dt_k = if target < t { -0.05 } else { 0.05 };
        while (target - t).abs() > 1e-9 {
            t += dt_k;
            ramp(&mut bank, 0.001, &[t], 1e-3);
            let now = one(&bank, |b| b.wire_var(wv::XI));
            worst = worst.max((now - xi).abs() / dt_k.abs());
            xi = now;
        }
    }
    assert!(worst < 0.32, "{worst} per K");
    assert_eq!(xi, 0.0);
}

/// Resolved PWM converges to the cycle-averaged drive as its period falls (0.5 A at half duty
/// for 0.3 s under 10 MPa, ending inside the band; steps of 10 us).
#[test]
fn resolved_pwm_converges_to_the_averaged_drive() {
    let run = |period: Option<f64>| -> (f64, f64) {
        let mut bank = with_law(
            spec(1, 1, Load::Constant { force: 10e6 * AREA }),
            BrinsonSetup::default(),
        );
        let (lv, du) = ([0.9], [0.5]);
        let drive = Drive {
            resolved_period: period,
            ..zero_drive(&lv, &du)
        };
        bank.advance(0.3, &drive, rk4(1e-5), &AtomicBool::new(false))
            .unwrap();
        (
            one(&bank, |b| b.wire_var(wv::T)),
            one(&bank, |b| b.sds_contraction()),
        )
    };
    let (t_avg, x_avg) = run(None);
    let errors: Vec<(f64, f64)> = [4e-3, 1e-3, 2.5e-4]
        .iter()
        .map(|&p| {
            let (t, x) = run(Some(p));
            ((t - t_avg).abs(), (x - x_avg).abs())
        })
        .collect();
    eprintln!("averaged T {t_avg} C, x {x_avg} m; resolved errors {errors:?}");
    assert!(x_avg > 1e-3, "the averaged drive transforms: {x_avg}");
    // First order in the period (the ripple): 0.047, 0.012, 0.003 K and 2.9, 0.72, 0.18 um.
    for w in errors.windows(2) {
        assert!(w[1].0 < 0.3 * w[0].0 && w[1].1 < 0.3 * w[0].1, "{errors:?}");
    }
    assert!(errors[2].0 < 0.005 && errors[2].1 < 3e-7, "{errors:?}");
}

/// A twinned wire pre-stretched to 6 % and unloaded before installation is detwinned at its
/// stress-free length `L_A (1 + eps_L) = L0`; unloaded and heated to austenite it recovers
/// `L0 (1 - 1/(1 + eps_L))`.
#[test]
fn installation_after_a_pre_stretch() {
    let setup = BrinsonSetup {
        initial_martensite: sma_core::physics::brinson::InitialMartensite::Twinned,
        pre_strain: Some(0.06),
        ..BrinsonSetup::default()
    };
    let mut bank = with_law(spec(1, 1, Load::Constant { force: 0.0 }), setup);
    assert_eq!(one(&bank, |b| b.detwinned_fraction()), 1.0);
    assert_eq!(one(&bank, |b| b.twinned_fraction()), 0.0);
    assert!(one(&bank, |b| b.sds_contraction()).abs() < 1e-12);
    ramp(&mut bank, 1.0, &[120.0], 1e-3);
    let stroke = one(&bank, |b| b.sds_contraction());
    assert!(
        (stroke - L0 * (1.0 - 1.0 / (1.0 + EPS_L))).abs() < 1e-12,
        "{stroke}"
    );
}

/// The step's order in dt: the averaged drive of `resolved_pwm_converges_to_the_averaged_drive`
/// (ending inside the band) with steps of 0.4, 0.2 and 0.1 ms against 12.5 us.
#[test]
fn step_converges_in_dt() {
    let run = |dt: f64| -> (f64, f64) {
        let mut bank = with_law(
            spec(1, 1, Load::Constant { force: 10e6 * AREA }),
            BrinsonSetup::default(),
        );
        let (lv, du) = ([0.9], [0.5]);
        bank.advance(0.3, &zero_drive(&lv, &du), rk4(dt), &AtomicBool::new(false))
            .unwrap();
        (
            one(&bank, |b| b.wire_var(wv::T)),
            one(&bank, |b| b.sds_contraction()),
        )
    };
    let (t_ref, x_ref) = run(1.25e-5);
    let errors: Vec<(f64, f64)> = [4e-4, 2e-4, 1e-4]
        .iter()
        .map(|&dt| {
            let (t, x) = run(dt);
            ((t - t_ref).abs(), (x - x_ref).abs())
        })
        .collect();
    // Second order: 4.2e-6, 1.6e-7, 4.0e-8 K and 3.0e-9, 1.1e-10, 2.9e-11 m (each halving
    // divides the error by 4 or more; the coarsest step also straddles the band's start).
    for w in errors.windows(2) {
        assert!(w[1].0 < w[0].0 / 3.0 && w[1].1 < w[0].1 / 3.0, "{errors:?}");
    }
    assert!(errors[2].0 < 1e-7 && errors[2].1 < 1e-10, "{errors:?}");
}
