//! The adaptive solver and fixed-step RK4 converge to the same solution in the middle of the
//! heating transformation, on the lane path and the scalar path alike. The adaptive solver
//! lands on a band entry it extrapolates from the step's start; a heated wire's temperature
//! rises ever faster (its resistance grows with it), so the extrapolation put the entry beyond
//! a long step, which passed it: the step's error estimate did not see the transformation it
//! left out, and xi stayed 2.5e-4 high (0.99 um of contraction, 8.75e-3 K) at every tolerance
//! from 1e-6 to 1e-10. A step that passes an entry is now redone landing on it.
mod common;
use common::*;
use sma_core::dispatch;
use sma_core::topology::wv;
use sma_core::*;

/// The paper's SDS: eight wires in parallel against the 500 N/m bias spring, 1.2 A each.
fn sds() -> Bank {
    Bank::new(spec(
        1,
        8,
        Load::Spring {
            stiffness: 500.0,
            preload: 0.0,
        },
    ))
    .unwrap()
}

fn adaptive(tol: f64) -> Method {
    Method::Adaptive {
        rtol: tol,
        atol: tol,
        max_steps: 1_000_000,
        h_min: 1e-12,
        h_max: 1.0,
    }
}

/// Contraction (m), first wire's temperature (C) and martensite fraction after the calls
/// `(duration, amps)`.
fn run(calls: &[(f64, f64)], method: Method) -> (f64, f64, f64) {
    let mut bank = sds();
    for &(duration, amps) in calls {
        current(&mut bank, duration, amps, method);
    }
    assert_eq!(bank.status().unwrap(), vec![0]);
    (
        bank.sds_contraction().unwrap()[0],
        bank.wire_var(wv::T).unwrap()[0],
        bank.wire_var(wv::XI).unwrap()[0],
    )
}

#[test]
fn adaptive_and_rk4_agree_mid_transformation() {
    // Heated 75 ms in one call (xi about 0.53, the transformation half done), and heated,
    // paused and re-heated past its frontier.
    let heated: &[(f64, f64)] = &[(0.075, 1.2)];
    let reheated: &[(f64, f64)] = &[(0.065, 1.2), (0.01, 0.0), (0.012, 1.2)];
    for calls in [heated, reheated] {
        let reference = run(calls, rk4(1.5e-6));
        let half = run(calls, rk4(3e-6));
        // RK4 converged: it reaches the band's edge between steps, where the rate kinks in its
        // derivative (second order there).
        assert!(
            (half.0 - reference.0).abs() < 1e-10,
            "{half:?} {reference:?}"
        );
        assert!(0.3 < reference.2 && reference.2 < 0.7, "{reference:?}");
        for tol in [1e-6, 1e-8, 1e-10] {
            let mut paths = vec![];
            for lanes in [true, false] {
                dispatch::use_lanes(lanes);
                let a = run(calls, adaptive(tol));
                // Before: 9.9e-7 m, 8.7e-3 K and 2.5e-4 at every tolerance.
                let (dx, dt, dxi) = (
                    (a.0 - reference.0).abs(),
                    (a.1 - reference.1).abs(),
                    (a.2 - reference.2).abs(),
                );
                assert!(
                    dx < 1e-8 && dt < 1e-4 && dxi < 3e-6,
                    "rtol {tol}, lanes {lanes}: dx {dx:e} m, dT {dt:e} K, dxi {dxi:e}"
                );
                paths.push(a);
            }
            dispatch::use_lanes(true);
            assert_eq!(paths[0], paths[1], "lanes against the scalar path");
        }
    }
}
