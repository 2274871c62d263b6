//! Sheathed systems in the lane kernel: every instruction set gives the same bits, a system in a
//! lane group gets the bits it gets alone, and both match a bank with one system, on any number
//! of threads; with the sheath's own `outer_h` and with natural convection and radiation from
//! its free surface (a coefficient per wire and interval). A sheathed `brinson` bank (one system
//! at a time, in blocks spread over the threads) gives each system's bits alone too. One test,
//! because it switches the process's instruction set.
mod common;
use common::*;
use sma_core::dispatch::{self, SimdLevel};
use sma_core::physics::convection::{AirCooling, Convection, Orientation};
use sma_core::physics::Sheath;
use sma_core::topology::wv;
use sma_core::*;
use std::sync::atomic::AtomicBool;

/// 9 systems of 4 wires: lanes of 4 take 0..8 in two groups and of 8 in one; system 8 is always
/// alone and repeats system 5 (its wires, drive and load scale).
const N: usize = 9;
const WIRES: usize = 4;

const AMPS: [f64; 8] = [1.50, 1.40, 1.65, 1.35, 1.55, 1.45, 1.60, 1.52];
const DUTY: [f64; 8] = [1.0, 0.8, 0.9, 1.0, 0.7, 0.95, 0.85, 1.0];
const SCALE: [f64; 8] = [1.0, 0.7, 1.3, 0.9, 1.1, 0.8, 1.2, 0.95];

/// The system of the 9 that bank system `s` is.
fn twin(s: usize) -> usize {
    if s == 8 {
        5
    } else {
        s
    }
}

/// How the cast loses heat, and its law.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Case {
    /// The sheath's own constant `outer_h`.
    OwnCoefficient,
    /// Natural convection from a vertical sheet and grey-body radiation.
    Natural,
    /// The total-form law, natural convection.
    Brinson,
}

/// Systems `which` of the 9, as one bank: scattered wire diameters (so every lane has its own
/// cells), a 4-shell sheath with a finite contact conductance.
fn bank(which: &[usize], case: Case) -> Bank {
    let mut sp = spec(
        which.len(),
        WIRES,
        Load::Spring {
            stiffness: 500.0,
            preload: 1.0,
        },
    );
    sp.load_scale = which.iter().map(|&s| SCALE[twin(s)]).collect();
    let d = sp.params.get(P::Diameter);
    let diameters = which
        .iter()
        .flat_map(|&s| {
            (0..WIRES).map(move |w| d * (1.0 + 0.01 * ((twin(s) * 7 + w * 3) % 5) as f64))
        })
        .collect();
    sp.overrides = vec![(P::Diameter as usize, diameters)];
    let cast = Sheath::ecoflex_00_30(2.4e-3, 25e-3, 8, 0.15e-3, Some(4)).unwrap();
    sp.sheath = Some(Sheath {
        contact_conductance: 2e4,
        ..cast
    });
    if case != Case::OwnCoefficient {
        sp.cooling = AirCooling {
            convection: Some(Convection::Natural {
                orientation: Orientation::Vertical,
                length: None,
            }),
            emissivity: 0.9,
        };
    }
    if case == Case::Brinson {
        sp.constitutive = Constitutive::Brinson(BrinsonSetup::default());
    }
    Bank::new(sp).unwrap()
}

/// Heat part-way, cool a little, heat through (re-heated wires reach their frontier), cool,
/// heat again, at
/// `threads` threads: every state value, counter and readout of every system, as bits, and the
/// steps of every system over the calls.
fn run(which: &[usize], case: Case, threads: usize) -> (Vec<Vec<u64>>, Vec<u64>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut bank = bank(which, case);
    let n = which.len();
    let mut steps = vec![0; n];
    for (gain, dur) in [(1.0, 0.08), (0.0, 0.05), (1.0, 0.1), (0.0, 0.3), (1.0, 0.1)] {
        let lv: Vec<f64> = which.iter().map(|&s| AMPS[twin(s)] * gain).collect();
        let du: Vec<f64> = which.iter().map(|&s| DUTY[twin(s)]).collect();
        let drive = Drive {
            kind: DriveKind::Current,
            level: Broadcast {
                data: &lv,
                rows: n,
                cols: 1,
            },
            duty: Broadcast {
                data: &du,
                rows: n,
                cols: 1,
            },
            resolved_period: None,
        };
        pool.install(|| bank.advance(dur, &drive, rk4(1e-4), &AtomicBool::new(false)))
            .unwrap();
        for (total, s) in steps.iter_mut().zip(bank.steps().unwrap().0) {
            *total += s;
        }
    }
    let w = bank.topology().wires();
    let shells = bank.sheath_temperature().unwrap();
    let ns = bank.sheath_shells();
    let sheath_heat = bank.sheath_stored_heat().unwrap();
    let bits = (0..n)
        .map(|s| {
            let wires = |v: Vec<f64>| v[s * w..(s + 1) * w].to_vec();
            let values: Vec<f64> = (0..wv::N)
                .flat_map(|v| wires(bank.wire_var(v).unwrap()))
                .chain(wires(bank.peak_temperature().unwrap()))
                .chain(wires(bank.branch().unwrap()))
                .chain(wires(sheath_heat.clone()))
                .chain(shells[s * w * ns..(s + 1) * w * ns].iter().copied())
                .chain(bank.sds_contraction().unwrap()[s..s + 1].iter().copied())
                .chain(bank.chain_force().unwrap()[s..s + 1].iter().copied())
                .collect();
            bits_with_counts(&bank, s, values)
        })
        .collect();
    (bits, steps)
}

/// Every system of `case` in one bank, at every level and 1 and 2 threads, against each
/// system in a bank of its own; returns the first system alone.
fn check(case: Case) -> Vec<u64> {
    let all: Vec<usize> = (0..N).collect();
    // Each system in a bank of its own: never in a lane group.
    let alone: Vec<Vec<u64>> = all
        .iter()
        .map(|&s| run(&[s], case, 1).0.remove(0))
        .collect();
    assert_eq!(alone[8], alone[5]);
    assert_ne!(alone[0], alone[1], "the systems differ from each other");
    let levels: Vec<SimdLevel> = SimdLevel::ALL
        .into_iter()
        .filter(|l| l.supported())
        .collect();
    for &l in &levels {
        dispatch::force(l).unwrap();
        for threads in [1, 2] {
            let (bits, steps) = run(&all, case, threads);
            for s in 0..N {
                assert_eq!(
                    bits[s],
                    alone[s],
                    "{case:?}, {} lanes, {threads} threads: system {s} differs from it alone",
                    l.name()
                );
            }
            // 0.63 s at 1e-4 is 6300 intervals of at least one step each.
            assert!(steps[..8].iter().all(|&n| n >= 6300), "{steps:?}");
            if case != Case::Brinson {
                // The wires that reached their frontier inside a step ended it there (the lane
                // left the kernel for it, then rejoined): more steps than intervals, in the lane
                // groups too.
                assert!(steps[..8].iter().any(|&n| n > 6300), "{steps:?}");
            }
        }
    }
    dispatch::force(dispatch::detected()).unwrap();
    alone.into_iter().next().unwrap()
}

#[test]
fn sheathed_lanes_give_the_bits_of_each_system_alone() {
    let own = check(Case::OwnCoefficient);
    let natural = check(Case::Natural);
    assert_ne!(own, natural, "the convection law reaches the cast");
    check(Case::Brinson);
    // The cast did its work: the heat sits in the shells, which are warmer than ambient.
    for case in [Case::OwnCoefficient, Case::Natural, Case::Brinson] {
        let mut b = bank(&[0], case);
        current(&mut b, 0.3, AMPS[0], rk4(1e-4));
        let (q, e_el) = (
            b.sheath_stored_heat().unwrap()[0],
            b.wire_var(wv::E_EL).unwrap()[0],
        );
        assert!(q > 0.1 * e_el, "{case:?}: {q} J of {e_el} J in the cast");
    }
}
