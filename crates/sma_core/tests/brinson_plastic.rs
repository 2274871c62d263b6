//! Unrecoverable strain under the total-form law (docs/physics.md, "Two martensites in the
//! bank"): above the bearing stress, and with functional fatigue, a share `g` of the strain that
//! detwinned martensite recovers stays in the wire, as in the rate form.

mod common;
use common::*;
use sma_core::topology::wv;
use sma_core::*;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

const AREA: f64 = PI * 0.15e-3 * 0.15e-3 / 4.0;
const L0: f64 = 0.08;

fn ramp(bank: &mut Bank, temp: f64) {
    let (lv, du) = ([0.0], [1.0]);
    let drive = Drive {
        kind: DriveKind::Current,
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
    let t = [temp];
    let target = Broadcast {
        data: &t,
        rows: 1,
        cols: 1,
    };
    bank.advance_prescribed(
        1.0,
        &drive,
        &target,
        rk4(1e-3),
        CallOptions::default(),
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(bank.status().unwrap(), vec![0]);
}

fn bank(force: f64, params: WireParams) -> Bank {
    let mut s = spec(1, 1, Load::Constant { force });
    s.params = params;
    s.constitutive = Constitutive::Brinson(BrinsonSetup::default());
    Bank::new(s).unwrap()
}

/// Heated to austenite under a constant 800 MPa, above the bearing stress: the share
/// `g = trip (sigma/sigma_lim - 1)` of the full recovery stays, `eps_p = eps_L g`, and the wire's
/// length is `L_A (1 + sigma/E_A + eps_p)`.
#[test]
fn above_the_bearing_stress_part_of_the_recovery_stays() {
    let sigma = 800e6;
    let p = WireParams::table_a1();
    let mut b = bank(sigma * AREA, p);
    ramp(&mut b, 200.0);
    assert_eq!(b.wire_var(wv::XI).unwrap()[0], 0.0);
    let g = p.get(P::TripCoefficient) * (sigma / p.get(P::BearingStress) - 1.0);
    assert!(g > 0.1 && g < 1.0, "{g}");
    let eps_p = 0.05 * g;
    let plastic = b.wire_var(wv::EPS_P).unwrap()[0];
    assert!((plastic - eps_p).abs() < 1e-12, "{plastic} vs {eps_p}");
    let l_a = L0 / (1.0 + 0.05 + sigma / 28e9);
    let closed = L0 - l_a * (1.0 + sigma / 83e9 + eps_p);
    let x = b.sds_contraction().unwrap()[0];
    assert!((x - closed).abs() < 1e-12, "{x} vs {closed}");
}

/// Functional fatigue at 10 MPa: the first recovery of the detwinned wire leaves
/// `eps_L fatigue`; cooled below the detwinning band it forms twinned martensite, whose
/// recovery carries no transformation strain and leaves nothing more. Below the bearing stress
/// without fatigue nothing stays.
#[test]
fn fatigue_leaves_a_share_of_each_detwinned_recovery() {
    let fatigue = 0.01;
    let p = WireParams::table_a1().with(P::FatigueCoefficient, fatigue);
    let mut b = bank(10e6 * AREA, p);
    ramp(&mut b, 120.0);
    let first = b.wire_var(wv::EPS_P).unwrap()[0];
    assert!((first - 0.05 * fatigue).abs() < 1e-15, "{first}");
    ramp(&mut b, 25.0);
    assert!(b.twinned_fraction().unwrap()[0] > 0.999);
    ramp(&mut b, 120.0);
    assert_eq!(b.wire_var(wv::EPS_P).unwrap()[0], first);
    let mut plain = bank(10e6 * AREA, WireParams::table_a1());
    ramp(&mut plain, 120.0);
    assert_eq!(plain.wire_var(wv::EPS_P).unwrap()[0], 0.0);
}
