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
