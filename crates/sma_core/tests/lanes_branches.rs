//! A lane group whose systems are on different Liang-Rogers branches at once (some heated, some
//! cooling) gives every system the bits it gets alone, at every instruction set this CPU runs:
//! the kernel skips the branch selects only where all lanes of a wire share a branch.
mod common;
use common::*;
use sma_core::dispatch::{self, SimdLevel};
use sma_core::*;
use std::sync::atomic::AtomicBool;

/// Every value of system `s` as bits.
fn bits(bank: &Bank, s: usize) -> Vec<u64> {
    let w = bank.topology().wires();
    let mut out: Vec<f64> = Vec::new();
    for v in 0..8 {
        out.extend(&bank.wire_var(v).unwrap()[s * w..(s + 1) * w]);
    }
    out.extend(&bank.branch().unwrap()[s * w..(s + 1) * w]);
    out.extend(&bank.taut().unwrap()[s * w..(s + 1) * w]);
    out.extend(&bank.peak_temperature().unwrap()[s * w..(s + 1) * w]);
    out.push(bank.sds_contraction().unwrap()[s]);
    out.push(bank.chain_force().unwrap()[s]);
    out.iter().map(|x| x.to_bits()).collect()
}

/// 9 systems: lanes of 4 take 0-7 in two groups, lanes of 8 in one; system 8 repeats system 5's
/// drive and runs alone. After a heating pulse, every third system is switched off while the
/// others stay heated, so each lane group holds wires on both branches.
fn run() -> (Vec<u64>, Vec<u64>, usize) {
    let n = 9;
    let mut bank = Bank::new(spec(
        n,
        8,
        Load::Spring {
            stiffness: 500.0,
            preload: 0.0,
        },
    ))
    .unwrap();
    let amps = [1.2, 1.1, 1.3, 1.0, 1.25, 1.15, 1.35, 1.05, 1.15];
    let mut mixed = 0;
    for (phase, dur) in [(0, 0.15), (1, 0.08), (2, 0.1)] {
        let lv: Vec<f64> = (0..n)
            .map(|s| {
                if phase == 1 && s % 3 == 0 {
                    0.0
                } else {
                    amps[s]
                }
            })
            .collect();
        let du = [if phase == 2 { 0.4 } else { 1.0 }];
        let drive = Drive {
            kind: DriveKind::Current,
            level: Broadcast {
                data: &lv,
                rows: n,
                cols: 1,
            },
            duty: Broadcast {
                data: &du,
                rows: 1,
                cols: 1,
            },
            resolved_period: None,
        };
        bank.advance(dur, &drive, rk4(1e-4), &AtomicBool::new(false))
            .unwrap();
        if phase == 1 {
            let br = bank.branch().unwrap();
            let w = bank.topology().wires();
            mixed = (0..8).filter(|&s| br[s * w] > 0.5).count();
        }
    }
    let (steps, _) = bank.steps().unwrap();
    assert_eq!(steps[5], steps[8]);
    (bits(&bank, 5), bits(&bank, 8), mixed)
}

#[test]
fn lanes_on_different_branches_give_each_system_its_bits() {
    let mut first: Option<Vec<u64>> = None;
    for l in SimdLevel::ALL.into_iter().filter(|l| l.supported()) {
        dispatch::force(l).unwrap();
        let (in_lane, alone, cooling) = run();
        // Systems 0, 3 and 6 cool while the others heat: both branches in every group.
        assert!((1..8).contains(&cooling), "{l:?}: {cooling} of 8 cooling");
        assert_eq!(
            in_lane, alone,
            "{l:?}: a system in a mixed lane group differs from itself alone"
        );
        match &first {
            None => first = Some(in_lane),
            Some(f) => assert_eq!(f, &in_lane, "{l:?} differs from SSE2"),
        }
    }
    dispatch::force(dispatch::detected()).unwrap();
}
