//! Instruction-count probe for callgrind: `probe <wires per system> <systems> <steps> [rk4|adaptive|pwm]`.
//! Runs one thread; compare two step counts to cancel the set-up cost.
use sma_core::*;
use std::sync::atomic::AtomicBool;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let channels: usize = a.get(1).map_or(8, |s| s.parse().unwrap());
    let n: usize = a.get(2).map_or(64, |s| s.parse().unwrap());
    let steps: usize = a.get(3).map_or(100, |s| s.parse().unwrap());
    let method = a.get(4).map_or("rk4", |s| s.as_str());
    let mut bank = Bank::new(BankSpec {
        n_systems: n,
        topology: Topology::new(1, 1, channels, 1).unwrap(),
        params: WireParams::table_a1(),
        overrides: vec![],
        load: Load::Spring {
            stiffness: 500.0,
            preload: 0.0,
        },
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
    })
    .unwrap();
    let (lv, du) = ([1.2], [if method == "pwm" { 0.3 } else { 1.0 }]);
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
    let dt = 1e-4;
    let m = match method {
        "adaptive" => Method::Adaptive {
            rtol: 1e-6,
            atol: 1e-6,
            max_steps: 1 << 40,
            h_min: 1e-12,
            h_max: f64::INFINITY,
        },
        _ => Method::Rk4 { dt },
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        bank.advance(steps as f64 * dt, &drive, m, &AtomicBool::new(false))
            .unwrap()
    });
    let (acc, rej) = bank.steps().unwrap();
    let t = bank.wire_var(0).unwrap();
    // Bit-level fingerprint of the whole state, to check that an optimisation changes nothing.
    let mut hash: u64 = 0xcbf29ce484222325;
    let mut all = bank.sds_contraction().unwrap();
    all.extend(bank.chain_force().unwrap());
    for v in 0..8 {
        all.extend(bank.wire_var(v).unwrap());
    }
    for x in all {
        hash = (hash ^ x.to_bits()).wrapping_mul(0x100000001b3);
    }
    println!(
        "hash {hash:016x} steps {} rejected {} T0 {:.6} x {:.6e}",
        acc.iter().sum::<u64>(),
        rej.iter().sum::<u64>(),
        t[0],
        bank.sds_contraction().unwrap()[0]
    );
}
