//! Lanes whose systems each keep their own time and step (the adaptive solver; RK4 with resolved
//! PWM, a prescribed load or a joint; lanes that finish are refilled) give every system the bits,
//! step counts and statuses of the scalar path, at every instruction set, for every load law,
//! averaged and resolved PWM, and systems that fail.
mod common;
use common::*;
use sma_core::dispatch::{self, SimdLevel};
use sma_core::*;
use std::sync::atomic::AtomicBool;

/// More systems than two lane groups of 8 (the last group part-filled), scattered so that they
/// need different numbers of steps and lanes retire at different passes.
const N: usize = 19;

fn adaptive(max_steps: u64) -> Method {
    Method::Adaptive {
        rtol: 1e-6,
        atol: 1e-6,
        max_steps,
        h_min: 1e-12,
        h_max: 1.0,
    }
}

fn joint() -> Load {
    Load::Joint(Joint {
        moment_arm: 0.01,
        inertia: 2e-4,
        damping: 5e-3,
        tendon_stiffness: 2e4,
        tendon_preload: 2.0,
        gravity_torque: 0.02,
        load_torque: 0.01,
        load_torque_slope: 0.05,
    })
}

/// Every state value, readout, counter and status of every system, as bits, after heating,
/// cooling and a partial re-heat (`load`, PWM period or averaged, step budget per call).
fn run(load: Load, period: Option<f64>, method: Method) -> Vec<Vec<u64>> {
    let mut sp = spec(N, 4, load);
    sp.topology = Topology::new(sp.load.chains(), 2, 4, 1).unwrap();
    sp.load_scale = (0..N)
        .map(|s| 0.7 + 0.6 * ((s * 7) % N) as f64 / N as f64)
        .collect();
    let mut bank = Bank::new(sp).unwrap();
    let channels = bank.topology().channels();
    let cols = channels;
    let (mut steps, mut rejected) = (vec![0u64; N], vec![0u64; N]);
    for (gain, dur) in [(1.0, 0.3), (0.0, 0.25), (0.8, 0.2), (0.4, 0.15)] {
        let lv: Vec<f64> = (0..N * cols)
            .map(|i| gain * (0.7 + 0.5 * ((i * 5) % 11) as f64 / 11.0))
            .collect();
        let du: Vec<f64> = (0..N * cols)
            .map(|i| 0.5 + 0.5 * ((i * 3) % 7) as f64 / 7.0)
            .collect();
        let drive = Drive {
            kind: DriveKind::Current,
            level: Broadcast {
                data: &lv,
                rows: N,
                cols,
            },
            duty: Broadcast {
                data: &du,
                rows: N,
                cols,
            },
            resolved_period: period,
        };
        bank.advance(dur, &drive, method, &AtomicBool::new(false))
            .unwrap();
        // Counters are per call: summed over the calls.
        let (st, rj) = bank.steps().unwrap();
        for s in 0..N {
            steps[s] += st[s];
            rejected[s] += rj[s];
        }
    }
    let w = bank.topology().wires();
    let (time, status, fail) = (
        bank.time().unwrap(),
        bank.status().unwrap(),
        bank.fail_time().unwrap(),
    );
    let (angle, omega) = bank.joint().unwrap();
    let chains = bank.topology().chains;
    let sds = bank.topology().sds();
    (0..N)
        .map(|s| {
            let mut out: Vec<u64> = (0..8)
                .flat_map(|v| bank.wire_var(v).unwrap()[s * w..(s + 1) * w].to_vec())
                .chain(bank.peak_temperature().unwrap()[s * w..(s + 1) * w].to_vec())
                .chain(bank.sds_contraction().unwrap()[s * sds..(s + 1) * sds].to_vec())
                .chain(bank.chain_force().unwrap()[s * chains..(s + 1) * chains].to_vec())
                .chain(bank.branch().unwrap()[s * w..(s + 1) * w].to_vec())
                .chain(bank.taut().unwrap()[s * w..(s + 1) * w].to_vec())
                .chain([time[s], fail[s], angle[s], omega[s]])
                .map(f64::to_bits)
                .collect();
            out.extend([steps[s], rejected[s], status[s] as u64]);
            out
        })
        .collect()
}

/// `run` on the scalar path, then through the lanes at every level this CPU has: the same bits.
fn lanes_match_scalar(load: Load, period: Option<f64>, method: Method) -> Vec<Vec<u64>> {
    dispatch::use_lanes(false);
    let scalar = run(load.clone(), period, method);
    dispatch::use_lanes(true);
    for level in SimdLevel::ALL.into_iter().filter(|l| l.supported()) {
        dispatch::force(level).unwrap();
        let lanes = run(load.clone(), period, method);
        for (s, (a, b)) in scalar.iter().zip(&lanes).enumerate() {
            assert_eq!(
                a,
                b,
                "{load:?} {period:?} {method:?}: system {s}, {}",
                level.name()
            );
        }
    }
    dispatch::force(dispatch::detected()).unwrap();
    scalar
}

// One test (the lane switch and the level are process-wide): every case in turn.
fn prescribed() -> Load {
    Load::Prescribed {
        t: vec![0.0, 0.2, 0.45, 0.7],
        x: vec![0.0, 1.5e-3, 2.5e-3, 0.5e-3],
    }
}

#[test]
fn lanes_on_their_own_time_give_the_scalar_bits() {
    let spring = Load::Spring {
        stiffness: 500.0,
        preload: 1.0,
    };
    let cases = [
        (spring.clone(), None, 1_000_000),
        (spring.clone(), Some(2e-3), 1_000_000),
        (Load::Constant { force: 3.0 }, None, 1_000_000),
        (
            Load::Tabulated {
                x: vec![0.0, 1e-3, 3e-3],
                force: vec![1.0, 2.5, 6.0],
            },
            Some(5e-3),
            1_000_000,
        ),
        (Load::Blocked, None, 1_000_000),
        (joint(), None, 1_000_000),
        (joint(), Some(2e-3), 1_000_000),
        (prescribed(), None, 1_000_000),
        (prescribed(), Some(2e-3), 1_000_000),
    ];
    let rk4_cases = [
        (spring.clone(), Some(2e-3)),
        (Load::Blocked, Some(5e-3)),
        (joint(), None),
        (joint(), Some(2e-3)),
        (prescribed(), None),
        (prescribed(), Some(5e-3)),
    ];
    let all = cases
        .into_iter()
        .map(|(load, period, budget)| (load, period, adaptive(budget)))
        .chain(
            rk4_cases
                .into_iter()
                .map(|(load, period)| (load, period, rk4(1e-4))),
        );
    for (load, period, method) in all {
        let bits = lanes_match_scalar(load.clone(), period, method);
        // The systems differ (the scattered drive did something), and none failed.
        assert_ne!(bits[0], bits[1], "{load:?}");
        assert!(bits.iter().all(|b| b[b.len() - 1] == 0), "{load:?}");
        let steps: Vec<u64> = bits.iter().map(|b| b[b.len() - 3]).collect();
        if matches!(method, Method::Adaptive { .. }) {
            // Lanes retire at different passes.
            assert!(
                steps.iter().min() < steps.iter().max(),
                "{load:?}: {steps:?}"
            );
        }
    }
    // A budget some systems exhaust and others not: the failed ones retire from their lanes
    // with the scalar path's status, time and state, and their lanes are refilled.
    let bits = lanes_match_scalar(spring, None, adaptive(140));
    let failed = bits.iter().filter(|b| b[b.len() - 1] == 1).count();
    assert!(
        failed > 0 && failed < N,
        "{failed} of {N} exhausted the budget"
    );
}
