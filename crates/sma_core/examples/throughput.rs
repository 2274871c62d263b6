//! Wire-steps per second of RK4 on single wires and on the 8-wire SDS (quick check, one thread).
use sma_core::*;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn main() {
    for (channels, n) in [(1usize, 20000usize), (8, 2500)] {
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
        })
        .unwrap();
        let (lv, du) = ([1.2], [1.0]);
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
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let t = Instant::now();
        pool.install(|| {
            bank.advance(
                0.02,
                &drive,
                Method::Rk4 { dt: 1e-4 },
                &AtomicBool::new(false),
            )
            .unwrap()
        });
        let ws = (n * channels * 200) as f64 / t.elapsed().as_secs_f64();
        println!("{channels} wires/system: {ws:.3e} wire-steps/s");
    }
}
