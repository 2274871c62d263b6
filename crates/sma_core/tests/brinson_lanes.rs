//! `brinson` systems in lane groups: at every instruction set, on 1 and 2 threads, every system
//! of a bank gets the bits it gets in a bank of its own (never in a lane group), and the lane
//! path is the one a bank takes (the scalar path, `use_lanes(false)`, gives the same bits).
//! The scenarios move every branch: heating recovers the martensite (reverse), cooling under
//! load forms it again (thermal and detwinning), with per-system wire diameters, loads and
//! drives, several SDSs in series with several wires each, silicone, chain-wise loads and the
//! ankle's joint (two antagonistic chains). The lanes whose systems each keep their own time and
//! step (the adaptive solver with averaged and resolved PWM, fixed steps with resolved PWM, and
//! a prescribed temperature) give every system the scalar path's bits too, also when some
//! systems exhaust their step budget. One test, because
//! it switches the process's instruction set.
mod common;
use common::*;
use sma_core::dispatch::{self, SimdLevel};
use sma_core::topology::wv;
use sma_core::*;
use std::sync::atomic::AtomicBool;

/// 11 systems: lane groups of 2 x 2 (SSE2), 4 or 8 take the first of them; the rest go alone.
const N: usize = 11;

/// The loads the lanes take.
fn loads() -> [Load; 4] {
    [
        Load::Joint(Joint {
            moment_arm: 0.014,
            inertia: 1.7e-4,
            damping: 0.02,
            tendon_stiffness: 2e4,
            tendon_preload: 0.5,
            gravity_torque: 0.025,
            load_torque: 0.01,
            load_torque_slope: 0.0,
        }),
        Load::Constant { force: 3.0 },
        Load::Spring {
            stiffness: 400.0,
            preload: 0.5,
        },
        Load::Tabulated {
            x: vec![0.0, 2e-3, 5e-3],
            force: vec![2.0, 3.0, 5.0],
        },
    ]
}

/// Systems `which` as one bank: per chain 2 SDSs of 2 channels of 2 strands, scattered
/// diameters and load scales, silicone.
fn bank(which: &[usize], load: &Load) -> Bank {
    let mut sp = spec(which.len(), 2, load.clone());
    sp.topology = Topology::new(load.chains(), 2, 2, 2).unwrap();
    sp.silicone_stiffness = 30.0;
    sp.load_scale = which.iter().map(|&s| 0.8 + 0.05 * s as f64).collect();
    let w = sp.topology.wires();
    let d = sp.params.get(P::Diameter);
    sp.overrides = vec![(
        P::Diameter as usize,
        which
            .iter()
            .flat_map(|&s| (0..w).map(move |i| d * (1.0 + 0.01 * ((s * 7 + i * 3) % 5) as f64)))
            .collect(),
    )];
    sp.constitutive = Constitutive::Brinson(BrinsonSetup::default());
    Bank::new(sp).unwrap()
}

/// Heat (each channel at its own current and duty; on a joint the second chain less), cool,
/// heat through, cool, with fixed steps of 0.2 ms: every state value and readout of every
/// system, as bits.
fn run(which: &[usize], load: &Load, threads: usize) -> Vec<Vec<u64>> {
    run_with(which, load, threads, rk4(2e-4), None, false)
}

/// The adaptive solver at `rtol = atol = 1e-4` with a budget of `max_steps` attempts per call.
fn adaptive(max_steps: u64) -> Method {
    Method::Adaptive {
        rtol: 1e-4,
        atol: 1e-4,
        max_steps,
        h_min: 1e-12,
        h_max: 1.0,
    }
}

/// [`run`] with `method`, PWM resolved at `period` (or averaged) and (`held`) each wire's
/// temperature prescribed, ramped to its own target in each call (40-95 C, through the bands
/// and back); the rejected steps and the statuses go into the bits too.
fn run_with(
    which: &[usize],
    load: &Load,
    threads: usize,
    method: Method,
    period: Option<f64>,
    held: bool,
) -> Vec<Vec<u64>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut bank = bank(which, load);
    let n = which.len();
    let channels = bank.topology().channels();
    let share = [1.0, 1.2, 0.9, 1.1, 0.3, 0.4, 0.35, 0.3];
    let w = bank.topology().wires();
    for (k, (gain, dur)) in [(1.0, 0.25), (0.0, 0.4), (1.3, 0.3), (0.0, 0.6)]
        .into_iter()
        .enumerate()
    {
        let lv: Vec<f64> = which
            .iter()
            .flat_map(|&s| {
                let a = gain * (0.55 + 0.02 * s as f64);
                share[..channels].iter().map(move |k| k * a)
            })
            .collect();
        let du: Vec<f64> = which
            .iter()
            .flat_map(|&s| {
                (0..channels).map(move |c| [1.0, 0.7 + 0.02 * s as f64, 0.9, 1.0][c % 4])
            })
            .collect();
        let drive = current_rows(&lv, &du, n, channels, period);
        let targets: Vec<f64> = which
            .iter()
            .flat_map(|&s| (0..w).map(move |i| 40.0 + 5.0 * ((s * 5 + i * 3 + k * 7) % 12) as f64))
            .collect();
        let temperature = Broadcast {
            data: &targets,
            rows: n,
            cols: w,
        };
        let cancel = AtomicBool::new(false);
        pool.install(|| match held {
            false => bank.advance(dur, &drive, method, &cancel),
            true => {
                let options = CallOptions::default();
                bank.advance_prescribed(dur, &drive, &temperature, method, options, &cancel)
            }
        })
        .unwrap();
        if held {
            // A system that ran to the end stands at its targets, exactly.
            let (t, status) = (bank.wire_var(wv::T).unwrap(), bank.status().unwrap());
            for (s, _) in status.iter().enumerate().filter(|(_, &st)| st == 0) {
                assert_eq!(t[s * w..(s + 1) * w], targets[s * w..(s + 1) * w]);
            }
        }
    }
    let (sds, chains) = (bank.topology().sds(), bank.topology().chains);
    (0..n)
        .map(|s| {
            let wires = |v: Vec<f64>| v[s * w..(s + 1) * w].to_vec();
            let values: Vec<f64> = (0..wv::N)
                .flat_map(|v| wires(bank.wire_var(v).unwrap()))
                .chain(wires(bank.peak_temperature().unwrap()))
                .chain(wires(bank.branch().unwrap()))
                .chain(wires(bank.detwinned_fraction().unwrap()))
                .chain(wires(bank.twinned_fraction().unwrap()))
                .chain(
                    bank.sds_contraction().unwrap()[s * sds..(s + 1) * sds]
                        .iter()
                        .copied(),
                )
                .chain(
                    bank.chain_force().unwrap()[s * chains..(s + 1) * chains]
                        .iter()
                        .copied(),
                )
                .collect();
            bits_with_counts(&bank, s, values)
        })
        .collect()
}

#[test]
fn brinson_lanes_give_the_bits_of_each_system_alone() {
    let all: Vec<usize> = (0..N).collect();
    let levels: Vec<SimdLevel> = SimdLevel::ALL
        .into_iter()
        .filter(|l| l.supported())
        .collect();
    for load in loads() {
        let alone: Vec<Vec<u64>> = all.iter().map(|&s| run(&[s], &load, 1).remove(0)).collect();
        assert_ne!(alone[0], alone[1], "the systems differ from each other");
        // The scenario moves the wires through their bands: the first heating recovers some of
        // the martensite (about half under the chain-wise loads, a seventh on the joint).
        let mut b = bank(&[0], &load);
        current(&mut b, 0.25, 0.7, rk4(2e-4));
        let xi_hot = b.wire_var(wv::XI).unwrap();
        assert!(
            xi_hot[..8].iter().all(|&x| x < 0.95),
            "{load:?}: {xi_hot:?}"
        );
        for &l in &levels {
            dispatch::force(l).unwrap();
            for threads in [1, 2] {
                let bits = run(&all, &load, threads);
                for s in 0..N {
                    assert_eq!(
                        bits[s],
                        alone[s],
                        "{load:?}, {} lanes, {threads} threads: system {s} differs from it alone",
                        l.name()
                    );
                }
            }
        }
        dispatch::force(dispatch::detected()).unwrap();
        dispatch::use_lanes(false);
        assert_eq!(run(&all, &load, 1), alone, "{load:?}: the scalar path");
        dispatch::use_lanes(true);
    }
    own_time_lanes_give_the_scalar_bits(&levels);
}

/// Lanes on each system's own time: at every instruction set and on 1 and 2 threads, each
/// system gets the scalar path's bits, step and rejection counts and status; under the adaptive
/// solver the systems need different numbers of steps (lanes retire and are refilled at
/// different passes), under resolved PWM their steps end at their own edges.
fn own_time_lanes_give_the_scalar_bits(levels: &[SimdLevel]) {
    let all: Vec<usize> = (0..N).collect();
    let [joint, _, spring, table] = loads();
    let joint_again = || loads()[0].clone();
    let cases = [
        (spring.clone(), None, adaptive(1_000_000), false),
        (joint, Some(5e-3), adaptive(1_000_000), false),
        (table, None, adaptive(1_000_000), false),
        // A budget that some systems exhaust in some call and others not.
        (spring.clone(), None, adaptive(60), false),
        // Fixed steps between each system's own PWM edges.
        (spring.clone(), Some(2e-3), rk4(2e-4), false),
        (joint_again(), Some(5e-3), rk4(2e-4), false),
        // A prescribed temperature: each system on its own ramps, fixed steps and adaptive.
        (spring, None, rk4(2e-4), true),
        (joint_again(), None, adaptive(1_000_000), true),
    ];
    for (load, period, method, held) in cases {
        dispatch::use_lanes(false);
        let scalar = run_with(&all, &load, 1, method, period, held);
        dispatch::use_lanes(true);
        let (steps, status): (Vec<u64>, Vec<u64>) = scalar
            .iter()
            .map(|b| (b[b.len() - 3], b[b.len() - 1]))
            .unzip();
        if matches!(method, Method::Adaptive { .. }) {
            assert!(
                steps.iter().min() < steps.iter().max(),
                "{load:?}: {steps:?}"
            );
        }
        let failed = status.iter().filter(|&&s| s != 0).count();
        match method {
            Method::Adaptive { max_steps: 60, .. } => {
                assert!(0 < failed && failed < N, "{load:?}: {status:?}")
            }
            _ => assert_eq!(failed, 0, "{load:?}: {status:?}"),
        }
        for &l in levels {
            dispatch::force(l).unwrap();
            for threads in [1, 2] {
                let bits = run_with(&all, &load, threads, method, period, held);
                for s in 0..N {
                    assert_eq!(
                        bits[s],
                        scalar[s],
                        "{load:?} {period:?} {method:?} held {held}, {} lanes, {threads} threads: system {s}",
                        l.name()
                    );
                }
            }
        }
        dispatch::force(dispatch::detected()).unwrap();
    }
}
