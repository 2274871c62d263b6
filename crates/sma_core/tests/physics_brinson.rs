//! The total-form Brinson law with two martensites: isothermal loops below M_s and above A_f,
//! constant-stress thermal cycles, no drift, invariants under pseudo-random drives, the
//! consistent tangent and the installation helpers.

use sma_core::physics::brinson::{
    BrinsonLaw, BrinsonParams, BrinsonState, InitialMartensite, Mechanism, ModulusRule,
    FLEXINOL_DETWIN_FINISH, FLEXINOL_DETWIN_START,
};
use std::f64::consts::PI;

fn law() -> BrinsonLaw {
    BrinsonLaw::new(BrinsonParams::table_a1()).unwrap()
}

const SS: f64 = FLEXINOL_DETWIN_START;
const SF: f64 = FLEXINOL_DETWIN_FINISH;

/// Strain-controlled ramp from the state's present strain to `to` in `n` steps at `t`; returns
/// (strain, stress, xi_s, xi_t) after each step.
fn ramp_strain(
    law: &BrinsonLaw,
    s: &mut BrinsonState,
    from: f64,
    to: f64,
    t: f64,
    n: usize,
) -> Vec<(f64, f64, f64, f64)> {
    (1..=n)
        .map(|k| {
            let e = from + (to - from) * k as f64 / n as f64;
            let r = law.solve_strain(s, e, t).unwrap();
            assert!(
                r.slack || (law.strain(r.sigma, t, r.phases.xi_s, r.phases.xi_t) - e).abs() < 1e-11,
                "residual {} at eps {e}",
                r.residual
            );
            law.commit(s, &r.phases, t, r.sigma);
            (e, r.sigma, s.xi_s, s.xi_t)
        })
        .collect()
}

#[test]
fn detwinning_plateau_and_residual_strain_below_ms() {
    let law = law();
    let t = 25.0;
    let mut s = law
        .initial_state(InitialMartensite::Twinned, t, 0.0)
        .unwrap();
    assert_eq!((s.xi_s, s.xi_t), (0.0, 1.0));
    let path = ramp_strain(&law, &mut s, 0.0, 0.07, t, 2000);
    let mut plateau = 0;
    for &(e, sig, xs, xt) in &path {
        assert!((xs + xt - 1.0).abs() < 1e-12, "all martensite below M_f");
        if xs == 0.0 {
            // Elastic, twinned: E_M.
            assert!(
                (sig - 28e9 * e).abs() < 1e-3,
                "elastic below s_s: {sig} at {e}"
            );
            assert!(sig <= SS + 1e-3);
        } else if xs < 1.0 {
            plateau += 1;
            assert!(
                (SS - 1e-3..=SF + 1e-3).contains(&sig),
                "plateau stress {sig}"
            );
            // Brinson's full detwinning branch.
            let expect = 0.5 * (1.0 - (PI * (sig - SS) / (SF - SS)).cos());
            assert!((xs - expect).abs() < 1e-9, "xi_S {xs} vs {expect}");
        } else {
            assert!(sig >= SF - 1e-3);
            assert!((sig - 28e9 * (e - 0.05)).abs() < 1e-3);
        }
    }
    assert!(plateau > 100, "the plateau is resolved ({plateau} points)");
    assert_eq!(s.xi_s, 1.0);
    // Unload: nothing transforms below A_s; the residual strain is eps_L.
    let r = law.solve_strain(&s, 0.05, t).unwrap();
    assert!(r.sigma.abs() < 1e-3 && r.phases.xi_s == 1.0);
    let back = ramp_strain(&law, &mut s, 0.07, 0.05, t, 200);
    assert!(back.iter().all(|p| p.2 == 1.0));
    assert!((law.strain(0.0, t, s.xi_s, s.xi_t) - 0.05).abs() < 1e-15);
    // Heating at zero stress recovers it completely.
    for k in 0..=1000 {
        law.update_stress(&mut s, t + 0.1 * k as f64, 0.0);
    }
    assert_eq!((s.xi_s, s.xi_t), (0.0, 0.0));
    assert_eq!(law.strain(0.0, 125.0, s.xi_s, s.xi_t), 0.0);
}

#[test]
fn superelastic_loop_above_af_with_shifted_plateaus() {
    let law = law();
    let t = 99.7; // A_f + 20
    let mut s = law
        .initial_state(InitialMartensite::Austenite, t, 0.0)
        .unwrap();
    assert_eq!(s.xi_s + s.xi_t, 0.0);
    let start = SS + 10e6 * (t - 54.5);
    let finish = SF + 10e6 * (t - 54.5);
    let load = ramp_strain(&law, &mut s, 0.0, 0.08, t, 4000);
    let mut plateau = 0;
    for &(e, sig, xs, xt) in &load {
        assert_eq!(xt, 0.0, "no twinned martensite above M_s");
        if xs == 0.0 {
            assert!((sig - 83e9 * e).abs() < 1e-3);
        } else if xs < 1.0 {
            plateau += 1;
            assert!(sig >= start - 1e-3 && sig <= finish + 1e-3, "{sig}");
            let expect = 0.5 * (1.0 - (PI * (sig - start) / (SF - SS)).cos());
            assert!((xs - expect).abs() < 1e-9);
        }
    }
    assert!(plateau > 100);
    assert_eq!(s.xi_s, 1.0);
    let rev_start = 12e6 * (t - 71.5);
    let rev_finish = 12e6 * (t - 79.7);
    let unload = ramp_strain(&law, &mut s, 0.08, 0.0, t, 4000);
    let mut plateau = 0;
    for &(_, sig, xs, _) in &unload {
        if xs > 0.0 && xs < 1.0 {
            plateau += 1;
            assert!(sig >= rev_finish - 1e-3 && sig <= rev_start + 1e-3, "{sig}");
            let phi = PI / (79.7 - 71.5) * (t - 71.5 - sig / 12e6);
            let expect = 0.5 * (1.0 + phi.cos());
            assert!((xs - expect).abs() < 1e-9, "{xs} vs {expect}");
        }
    }
    assert!(plateau > 100);
    // The loop closes: no residual strain above A_f.
    assert_eq!(s.xi_s, 0.0);
    assert!(unload.last().unwrap().1.abs() < 1e-3);
}

/// Cool then heat under constant stress in steps of `dt` K; the temperatures where xi leaves 0,
/// reaches 1 (cooling) and leaves 1, reaches 0 (heating).
fn thermal_cycle(law: &BrinsonLaw, sigma: f64, dt: f64) -> ([f64; 4], BrinsonState) {
    let mut s = law
        .initial_state(InitialMartensite::Austenite, 130.0, sigma)
        .unwrap();
    assert_eq!(s.xi_s + s.xi_t, 0.0);
    let (mut t, mut marks) = (130.0, [f64::NAN; 4]);
    while t > 20.0 {
        t -= dt;
        let before = s.xi_s + s.xi_t;
        law.update_stress(&mut s, t, sigma);
        let xi = s.xi_s + s.xi_t;
        assert!(xi >= before, "monotone on cooling");
        if before == 0.0 && xi > 0.0 {
            marks[0] = t;
        }
        if before < 1.0 && xi >= 1.0 - 1e-12 {
            marks[1] = t;
        }
    }
    let cooled = s;
    while t < 130.0 {
        t += dt;
        let before = s.xi_s + s.xi_t;
        law.update_stress(&mut s, t, sigma);
        let xi = s.xi_s + s.xi_t;
        assert!(xi <= before, "monotone on heating");
        if before >= 1.0 - 1e-12 && xi < 1.0 - 1e-12 {
            marks[2] = t;
        }
        if before > 0.0 && xi == 0.0 {
            marks[3] = t;
        }
    }
    (marks, cooled)
}

#[test]
fn constant_stress_thermal_cycle_shifts_the_transformation_temperatures() {
    let law = law();
    let dt = 0.01;
    // Zero stress: twinned martensite between M_s and M_f; recovery between A_s and A_f.
    let (m, cooled) = thermal_cycle(&law, 0.0, dt);
    assert_eq!((cooled.xi_s, cooled.xi_t), (0.0, 1.0));
    for (got, want) in m.iter().zip([54.5, 41.4, 71.5, 79.7]) {
        assert!((got - want).abs() <= 1.5 * dt, "{m:?}");
    }
    // 150 MPa (above s_f): stress-induced martensite from M_s + (sigma - s_s)/C_M to
    // M_s + (sigma - s_f)/C_M, all detwinned; recovery shifted by sigma/C_A.
    let sigma = 150e6;
    let (m, cooled) = thermal_cycle(&law, sigma, dt);
    assert_eq!((cooled.xi_s, cooled.xi_t), (1.0, 0.0));
    let want = [
        54.5 + (sigma - SS) / 10e6,
        54.5 + (sigma - SF) / 10e6,
        71.5 + sigma / 12e6,
        79.7 + sigma / 12e6,
    ];
    for (got, want) in m.iter().zip(want) {
        assert!((got - want).abs() <= 1.5 * dt, "{m:?} vs {want}");
    }
    // Inside the detwinning band (90 MPa): partly detwinned, all martensite at 20 C, and the
    // share is the blend of the module docs.
    let sigma = 90e6;
    let (_, cooled) = thermal_cycle(&law, sigma, dt);
    let w = 0.5 * (1.0 - (PI * (sigma - SS) / (SF - SS)).cos());
    assert!((cooled.xi_s + cooled.xi_t - 1.0).abs() < 1e-12);
    assert!(
        (cooled.xi_s - (w + (1.0 - w) * w)).abs() < 1e-9,
        "{cooled:?}"
    );
}

#[test]
fn no_drift_the_strain_is_a_function_of_stress_temperature_and_phases() {
    let law = law();
    let (t, e_end) = (25.0, 0.052);
    // A: twinned, stretched to 6.5 %, relaxed to 5.2 %.
    let mut a = law
        .initial_state(InitialMartensite::Twinned, t, 0.0)
        .unwrap();
    ramp_strain(&law, &mut a, 0.0, 0.065, t, 500);
    let ra = ramp_strain(&law, &mut a, 0.065, e_end, t, 100);
    // B: austenite at 100 C stretched superelastically to 8 %, cooled at that strain, relaxed.
    let mut b = law
        .initial_state(InitialMartensite::Austenite, 100.0, 0.0)
        .unwrap();
    ramp_strain(&law, &mut b, 0.0, 0.08, 100.0, 1000);
    for k in 1..=750 {
        let tk = 100.0 - 0.1 * k as f64;
        let r = law.solve_strain(&b, 0.08, tk).unwrap();
        law.commit(&mut b, &r.phases, tk, r.sigma);
    }
    let rb = ramp_strain(&law, &mut b, 0.08, e_end, t, 100);
    // C: detwinned, thermal cycle under 150 MPa (stress control), then to 5.2 % (strain).
    let mut c = law
        .initial_state(InitialMartensite::Detwinned, t, 0.0)
        .unwrap();
    for k in 0..=1000 {
        law.update_stress(&mut c, t + 0.1 * k as f64, 150e6);
    }
    assert_eq!(c.xi_s + c.xi_t, 0.0);
    for k in 0..=1000 {
        law.update_stress(&mut c, 125.0 - 0.1 * k as f64, 150e6);
    }
    let e_c = law.strain(150e6, t, c.xi_s, c.xi_t);
    let rc = ramp_strain(&law, &mut c, e_c, e_end, t, 100);
    for (s, r) in [(&a, ra), (&b, rb), (&c, rc)] {
        assert_eq!((s.xi_s, s.xi_t), (1.0, 0.0));
        let sig = r.last().unwrap().1;
        // Same stress for the same strain: strain difference below 1e-9.
        assert!((law.strain(sig, t, 1.0, 0.0) - e_end).abs() < 1e-9, "{sig}");
        assert!((sig - 28e9 * (e_end - 0.05)).abs() < 28.0);
    }
}

/// xorshift64*: reproducible pseudo-random numbers without a dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn check_bounds(s: &BrinsonState) {
    assert!((0.0..=1.0).contains(&s.xi_s), "{s:?}");
    assert!((0.0..=1.0).contains(&s.xi_t), "{s:?}");
    assert!(s.xi_s + s.xi_t <= 1.0 + 1e-12, "{s:?}");
}

#[test]
fn invariants_under_pseudo_random_stress_and_temperature_drives() {
    for rule in [ModulusRule::Linear, ModulusRule::Reuss] {
        let law = BrinsonLaw::new(BrinsonParams {
            modulus: rule,
            ..BrinsonParams::table_a1()
        })
        .unwrap();
        let a = law.params();
        let max_angle_rate = PI / (a.a_f - a.a_s)
            + PI / (a.m_s - a.m_f)
            + PI * a.c_m / (a.detwin_finish_stress - a.detwin_start_stress);
        let max_stress_rate =
            PI / (a.detwin_finish_stress - a.detwin_start_stress) + PI / (a.a_f - a.a_s) / a.c_a;
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for run in 0..40 {
            let kind = [
                InitialMartensite::Twinned,
                InitialMartensite::Detwinned,
                InitialMartensite::Austenite,
            ][run % 3];
            let (mut t, mut sig) = (20.0 + 110.0 * rng.next(), 200e6 * rng.next());
            let mut s = law.initial_state(kind, t, sig).unwrap();
            check_bounds(&s);
            for _ in 0..3000 {
                let (dt, ds) = (2.0 * (rng.next() - 0.5), 4e6 * (rng.next() - 0.5));
                let (t1, s1) = ((t + dt).clamp(10.0, 140.0), (sig + ds).clamp(0.0, 300e6));
                let before = s;
                let ph = law.phases(&s, t1, s1);
                // Continuity: a small change of the inputs moves the fractions a little.
                let near = law.phases(&s, t1 + 1e-3, s1 + 1e3);
                let bound = 2.0 * (max_angle_rate * 1e-3 + max_stress_rate * 1e3);
                assert!((near.xi_s - ph.xi_s).abs() <= bound, "{near:?} {ph:?}");
                assert!((near.xi_t - ph.xi_t).abs() <= bound, "{near:?} {ph:?}");
                let step_bound =
                    2.0 * (max_angle_rate * (t1 - t).abs() + max_stress_rate * (s1 - sig).abs());
                law.commit(&mut s, &ph, t1, s1);
                check_bounds(&s);
                let (dxs, dxt) = (s.xi_s - before.xi_s, s.xi_t - before.xi_t);
                assert!(dxs.abs() <= step_bound + 1e-12 && dxt.abs() <= step_bound + 1e-12);
                // Monotone on each branch.
                match ph.mechanism {
                    Mechanism::Reverse => assert!(dxs <= 0.0 && dxt <= 0.0),
                    // below M_s the thermal branch may form (twinned) martensite in the
                    // same move, after the detwinning; xi to rounding
                    Mechanism::Detwin => assert!(
                        dxs >= 0.0 && dxs + dxt >= -1e-15 && (dxt <= 0.0 || t1 < a.m_s),
                        "{dxs} {dxt} at {t1} C"
                    ),
                    Mechanism::Thermal => assert!(dxs >= 0.0 && dxt >= 0.0),
                    Mechanism::None => assert_eq!((dxs, dxt), (0.0, 0.0)),
                }
                // Monotone in the stress at fixed temperature and memory.
                let lo = law.phases(&s, t1, 0.8 * s1);
                let hi = law.phases(&s, t1, 1.2 * s1 + 1e6);
                assert!(lo.xi_s <= hi.xi_s + 1e-15 && lo.xi() <= hi.xi() + 1e-15);
                (t, sig) = (t1, s1);
            }
        }
    }
}

#[test]
fn strain_driven_solve_is_consistent_under_pseudo_random_drives() {
    let law = law();
    let mut rng = Rng(12345);
    for run in 0..20 {
        let kind = [InitialMartensite::Twinned, InitialMartensite::Detwinned][run % 2];
        let mut t = 25.0;
        let mut s = law.initial_state(kind, t, 0.0).unwrap();
        let mut eps = law.strain(0.0, t, s.xi_s, s.xi_t);
        for _ in 0..2000 {
            t = (t + 3.0 * (rng.next() - 0.5)).clamp(15.0, 140.0);
            eps = (eps + 2e-3 * (rng.next() - 0.5)).clamp(-0.01, 0.08);
            let r = law.solve_strain(&s, eps, t).unwrap();
            assert!(r.sigma >= 0.0 && r.sigma.is_finite());
            law.commit(&mut s, &r.phases, t, r.sigma);
            check_bounds(&s);
            if r.slack {
                assert!(eps <= law.strain(0.0, t, s.xi_s, s.xi_t) + 1e-15);
            } else {
                assert!(
                    (law.strain(r.sigma, t, s.xi_s, s.xi_t) - eps).abs() < 1e-11,
                    "{r:?}"
                );
            }
        }
    }
}

#[test]
fn tangent_matches_finite_differences_on_the_active_branch() {
    let law = law();
    // Inside the detwinning plateau at 25 C, and inside the superelastic plateau at 100 C.
    for (kind, t, e0) in [
        (InitialMartensite::Twinned, 25.0, 0.02),
        (InitialMartensite::Austenite, 100.0, 0.03),
        (InitialMartensite::Twinned, 25.0, 0.001),
    ] {
        let mut s = law.initial_state(kind, t, 0.0).unwrap();
        ramp_strain(&law, &mut s, 0.0, e0, t, 400);
        let r = law.solve_strain(&s, e0 + 1e-6, t).unwrap();
        let (h, ht) = (1e-7, 1e-4);
        let up = law.solve_strain(&s, e0 + 1e-6 + h, t).unwrap();
        let fd = (up.sigma - r.sigma) / h;
        assert!(
            (fd - r.dsigma_deps).abs() <= 1e-4 * r.dsigma_deps.abs(),
            "{fd} vs {}",
            r.dsigma_deps
        );
        let up = law.solve_strain(&s, e0 + 1e-6, t + ht).unwrap();
        let fd_t = (up.sigma - r.sigma) / ht;
        assert!(
            (fd_t - r.dsigma_dt).abs() <= 1e-3 * r.dsigma_dt.abs().max(1e3),
            "{fd_t} vs {}",
            r.dsigma_dt
        );
    }
}

#[test]
fn installation_gives_the_austenite_length() {
    let law = law();
    let l0 = 0.080;
    let sigma = 14e6;
    let inst = law
        .install(InitialMartensite::Detwinned, l0, sigma, 25.0, None)
        .unwrap();
    let eps = 0.05 + sigma / 28e9;
    assert!((inst.strain - eps).abs() < 1e-15);
    assert!((inst.austenite_length - l0 / (1.0 + eps)).abs() < 1e-15);
    // A twinned wire under 100 MPa detwins partly; a pre-stretch to 6 % detwins it fully.
    let inst = law
        .install(InitialMartensite::Twinned, l0, 100e6, 25.0, None)
        .unwrap();
    let w = 0.5 * (1.0 - (PI * (100e6 - SS) / (SF - SS)).cos());
    assert!((inst.state.xi_s - w).abs() < 1e-9);
    let inst = law
        .install(InitialMartensite::Twinned, l0, sigma, 25.0, Some(0.06))
        .unwrap();
    assert_eq!(inst.state.xi_s, 1.0);
    assert!((inst.strain - eps).abs() < 1e-12);
}

#[test]
fn bad_parameters_are_refused_with_their_name() {
    let p = BrinsonParams::table_a1();
    let cases = [
        (BrinsonParams { e_a: -1.0, ..p }, "e_a"),
        (BrinsonParams { eps_l: 0.0, ..p }, "eps_l"),
        (BrinsonParams { m_s: 40.0, ..p }, "m_s"),
        (BrinsonParams { a_s: 50.0, ..p }, "a_s"),
        (BrinsonParams { a_f: f64::NAN, ..p }, "a_f"),
        (
            BrinsonParams {
                detwin_finish_stress: 60e6,
                ..p
            },
            "detwin_finish_stress",
        ),
    ];
    for (bad, name) in cases {
        match BrinsonLaw::new(bad) {
            Err(sma_core::SmaError::InvalidArgument { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let law = law();
    let s = law
        .initial_state(InitialMartensite::Twinned, 25.0, 0.0)
        .unwrap();
    assert!(law.solve_strain(&s, f64::NAN, 25.0).is_err());
    assert!(law.state(0.7, 0.7, 25.0, 0.0).is_err());
}
