//! The lane kernel (four systems in lock-step) gives every system the bits it gets alone.
mod common;
use common::*;
use sma_core::*;
use std::sync::atomic::AtomicBool;

fn state(bank: &Bank, s: usize) -> Vec<u64> {
    let w = bank.topology().wires();
    let n = bank.n_systems();
    let mut out = Vec::new();
    for v in 0..8 {
        out.extend(
            bank.wire_var(v).unwrap()[s * w..(s + 1) * w]
                .iter()
                .map(|x| x.to_bits()),
        );
    }
    let sds = bank.topology().sds();
    out.extend(
        bank.sds_contraction().unwrap()[s * sds..(s + 1) * sds]
            .iter()
            .map(|x| x.to_bits()),
    );
    out.extend(
        bank.chain_force().unwrap()[s..s + 1]
            .iter()
            .map(|x| x.to_bits()),
    );
    let p = bank.peak_temperature().unwrap();
    out.extend(p[s * w..(s + 1) * w].iter().map(|x| x.to_bits()));
    out.extend(
        bank.branch().unwrap()[s * w..(s + 1) * w]
            .iter()
            .map(|x| x.to_bits()),
    );
    out.extend(
        bank.taut().unwrap()[s * w..(s + 1) * w]
            .iter()
            .map(|x| x.to_bits()),
    );
    assert_eq!(bank.time().unwrap().len(), n);
    out
}

/// System 4 repeats system `twin`'s drive and load. In lanes of four, systems 0..4 run in a
/// lane group and system 4 alone; in lanes of eight all five share one group with idle lanes
/// (`lanes_tail.rs` checks such a group against each system alone).
fn check(load: Load, channels: usize, levels: [f64; 4], duties: [f64; 4], twin: usize) {
    check_with(
        spec(5, channels, load),
        DriveKind::Current,
        levels,
        duties,
        twin,
    );
}

fn check_with(mut sp: BankSpec, kind: DriveKind, levels: [f64; 4], duties: [f64; 4], twin: usize) {
    sp.load_scale = vec![1.0, 0.7, 1.3, 0.9, [1.0, 0.7, 1.3, 0.9][twin]];
    let mut bank = Bank::new(sp).unwrap();
    let lv: Vec<f64> = levels.iter().chain(&[levels[twin]]).copied().collect();
    let du: Vec<f64> = duties.iter().chain(&[duties[twin]]).copied().collect();
    for (amps, dur) in [(1.0, 0.25), (0.0, 0.3), (1.0, 0.2), (0.3, 0.2)] {
        let lv: Vec<f64> = lv.iter().map(|l| l * amps).collect();
        let drive = Drive {
            kind,
            level: Broadcast {
                data: &lv,
                rows: 5,
                cols: 1,
            },
            duty: Broadcast {
                data: &du,
                rows: 5,
                cols: 1,
            },
            resolved_period: None,
        };
        bank.advance(dur, &drive, rk4(1e-4), &AtomicBool::new(false))
            .unwrap();
        assert_eq!(
            state(&bank, twin),
            state(&bank, 4),
            "after {dur} s at {amps}"
        );
        let (steps, _) = bank.steps().unwrap();
        assert_eq!(steps[twin], steps[4]);
    }
}

#[test]
fn a_system_in_a_lane_matches_itself_alone_bit_for_bit() {
    let spring = || Load::Spring {
        stiffness: 500.0,
        preload: 0.0,
    };
    for twin in 0..4 {
        check(
            spring(),
            8,
            [1.2, 1.1, 1.3, 1.0],
            [0.3, 1.0, 0.6, 0.8],
            twin,
        );
    }
    check(
        Load::Constant { force: 2.0 },
        4,
        [1.2, 1.2, 1.0, 1.3],
        [1.0; 4],
        2,
    );
    check(
        Load::Blocked,
        2,
        [1.0, 1.2, 1.1, 1.3],
        [1.0, 0.5, 0.7, 1.0],
        3,
    );
}
