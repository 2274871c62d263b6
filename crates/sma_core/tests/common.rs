#![allow(dead_code, missing_docs)]
use sma_core::*;
use std::sync::atomic::AtomicBool;

pub fn spec(n_systems: usize, channels: usize, load: Load) -> BankSpec {
    BankSpec {
        n_systems,
        topology: Topology::new(load.chains(), 1, channels, 1).unwrap(),
        params: WireParams::table_a1(),
        overrides: vec![],
        load,
        load_scale: vec![],
        silicone_stiffness: 0.0,
        circuit: Circuit {
            sampling_resistance: 1.0,
            lead_resistance: 0.0,
        },
        initial_temperature: None,
        sheath: None,
        constitutive: Constitutive::LiangRogers,
        cooling: Default::default(),
    }
}

/// A current drive of `rows` systems x `cols` channels (row-major levels and duties), PWM
/// resolved at `period` or cycle-averaged.
pub fn current_rows<'a>(
    level: &'a [f64],
    duty: &'a [f64],
    rows: usize,
    cols: usize,
    period: Option<f64>,
) -> Drive<'a> {
    Drive {
        kind: DriveKind::Current,
        level: Broadcast {
            data: level,
            rows,
            cols,
        },
        duty: Broadcast {
            data: duty,
            rows,
            cols,
        },
        resolved_period: period,
    }
}

/// System `s`'s `values` as bits, then its time, step and rejection counts and status: what
/// the lane tests compare between paths.
pub fn bits_with_counts(bank: &Bank, s: usize, values: impl IntoIterator<Item = f64>) -> Vec<u64> {
    let mut out: Vec<u64> = values
        .into_iter()
        .chain([bank.time().unwrap()[s]])
        .map(f64::to_bits)
        .collect();
    let (steps, rejected) = bank.steps().unwrap();
    out.extend([steps[s], rejected[s], bank.status().unwrap()[s] as u64]);
    out
}

/// One call on a one-system bank whose single level (A or V) drives every channel at full duty.
pub fn drive(bank: &mut Bank, duration: f64, kind: DriveKind, level: f64, method: Method) {
    drive_at(bank, duration, kind, level, 1.0, method);
}

/// One call on a one-system bank whose single level (A or V) drives every channel at `duty`
/// (cycle-averaged PWM).
pub fn drive_at(
    bank: &mut Bank,
    duration: f64,
    kind: DriveKind,
    level: f64,
    duty: f64,
    method: Method,
) {
    let lv = [level];
    let du = [duty];
    let drive = Drive {
        kind,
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
    bank.advance(duration, &drive, method, &AtomicBool::new(false))
        .unwrap();
}

pub fn current(bank: &mut Bank, duration: f64, amps: f64, method: Method) {
    drive(bank, duration, DriveKind::Current, amps, method);
}

pub fn voltage(bank: &mut Bank, duration: f64, volts: f64, method: Method) {
    drive(bank, duration, DriveKind::Voltage, volts, method);
}

pub fn rk4(dt: f64) -> Method {
    Method::Rk4 { dt }
}
