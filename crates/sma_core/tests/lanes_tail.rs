//! A block's last systems, fewer than a lane group, run in one lane group padded with copies of
//! the last of them (bare wires from two systems on, sheathed ones from three): at every
//! instruction set each of them gets the bits it gets alone, and the copies change nothing. One
//! test, because it switches the process's instruction set.
mod common;
use common::*;
use sma_core::dispatch::{self, SimdLevel};
use sma_core::physics::Sheath;
use sma_core::topology::wv;
use sma_core::*;
use std::sync::atomic::AtomicBool;

/// 11 systems in one block: lane groups of 8 (or two of 4) take the first 8, and the last 3
/// are the block's tail.
const N: usize = 11;

/// Systems `which` (each with its own drive and load scale; `cast`: 4 wires each in a 4-shell
/// sheath, otherwise 8 bare) as one bank, heated, cooled and re-heated with RK4: every state
/// value, readout and step count of each system, as bits.
fn run(which: &[usize], cast: bool) -> Vec<Vec<u64>> {
    let n = which.len();
    let mut sp = spec(
        n,
        if cast { 4 } else { 8 },
        Load::Spring {
            stiffness: 500.0,
            preload: 1.0,
        },
    );
    sp.load_scale = which.iter().map(|&s| 0.8 + 0.05 * s as f64).collect();
    if cast {
        sp.sheath = Some(Sheath::ecoflex_00_30(2.4e-3, 25e-3, 8, 0.15e-3, Some(4)).unwrap());
    }
    let mut bank = Bank::new(sp).unwrap();
    let channels = bank.topology().channels();
    // The cast heats slower: more current, near-full duty.
    let (amps, duty) = if cast { (2.0, 0.9) } else { (1.0, 0.3) };
    for (gain, dur) in [(1.0, 0.3), (0.0, 0.25), (0.8, 0.2)] {
        let lv: Vec<f64> = which
            .iter()
            .flat_map(|&s| {
                (0..channels).map(move |c| gain * amps * (1.0 + 0.03 * s as f64 + 0.01 * c as f64))
            })
            .collect();
        let du: Vec<f64> = which
            .iter()
            .flat_map(|&s| (0..channels).map(move |_| duty + 0.02 * (s % 4) as f64))
            .collect();
        let drive = current_rows(&lv, &du, n, channels, None);
        bank.advance(dur, &drive, rk4(1e-4), &AtomicBool::new(false))
            .unwrap();
    }
    let w = bank.topology().wires();
    let shells = bank.sheath_temperature().unwrap();
    let per = shells.len() / n;
    (0..n)
        .map(|s| {
            let wires = |v: Vec<f64>| v[s * w..(s + 1) * w].to_vec();
            let values = (0..wv::N)
                .flat_map(|v| wires(bank.wire_var(v).unwrap()))
                .chain(wires(bank.peak_temperature().unwrap()))
                .chain(shells[s * per..(s + 1) * per].iter().copied())
                .chain([
                    bank.sds_contraction().unwrap()[s],
                    bank.chain_force().unwrap()[s],
                ]);
            bits_with_counts(&bank, s, values)
        })
        .collect()
}

#[test]
fn a_block_s_last_systems_in_a_part_filled_lane_group_get_their_bits_alone() {
    let levels: Vec<SimdLevel> = SimdLevel::ALL
        .into_iter()
        .filter(|l| l.supported())
        .collect();
    let xi = |bits: &[u64], w: usize| f64::from_bits(bits[wv::XI * w]);
    let all: Vec<usize> = (0..N).collect();
    // A bank of one system: it goes alone at every level.
    let alone: Vec<Vec<u64>> = all.iter().map(|&s| run(&[s], false).remove(0)).collect();
    assert_ne!(alone[9], alone[10], "the systems differ from each other");
    assert!(
        xi(&alone[10], 8) < 0.9,
        "the wires transform: {}",
        xi(&alone[10], 8)
    );
    for &level in &levels {
        dispatch::force(level).unwrap();
        let bits = run(&all, false);
        for s in 0..N {
            assert_eq!(bits[s], alone[s], "{}: system {s}", level.name());
        }
        // A bank of two: one lane group, the rest of it copies.
        let two = run(&[9, 10], false);
        assert_eq!(two[0], alone[9], "{}: the first of two", level.name());
        assert_eq!(two[1], alone[10], "{}: the second of two", level.name());
    }
    // Sheathed: 5 systems are one padded group in lanes of 8, a group and one alone in lanes of 4.
    dispatch::force(dispatch::detected()).unwrap();
    let five: Vec<usize> = (0..5).collect();
    let cast_alone: Vec<Vec<u64>> = five.iter().map(|&s| run(&[s], true).remove(0)).collect();
    assert_ne!(
        cast_alone[3], cast_alone[4],
        "the cast systems differ from each other"
    );
    assert!(
        xi(&cast_alone[4], 4) < 0.9,
        "the cast wires transform: {}",
        xi(&cast_alone[4], 4)
    );
    for &level in &levels {
        dispatch::force(level).unwrap();
        let bits = run(&five, true);
        for s in 0..5 {
            assert_eq!(bits[s], cast_alone[s], "{}: cast system {s}", level.name());
        }
    }
    dispatch::force(dispatch::detected()).unwrap();
}
