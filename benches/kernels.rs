#![allow(missing_docs)]
//! Criterion benches of the core kernels: the paper's 8-wire SDS group against its bias spring,
//! heated at 1.2 A, integrated with fixed-step RK4 (at every SIMD level this CPU runs) and with
//! the adaptive solver. Run with `cargo bench -p sma_core`; throughput is reported in
//! wire-steps (RK4) or wires. Instruction counts per wire-step: `benches/tools/instructions.py`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sma_core::dispatch::{self, SimdLevel};
use sma_core::{
    Bank, BankSpec, Broadcast, Circuit, Constitutive, Drive, DriveKind, Load, Method, Topology,
    WireParams,
};
use std::sync::atomic::AtomicBool;

fn sds_bank(n_systems: usize) -> Bank {
    sds_bank_with(n_systems, Constitutive::LiangRogers)
}

fn sds_bank_with(n_systems: usize, constitutive: Constitutive) -> Bank {
    sds_bank_loaded(n_systems, constitutive, 0.0)
}

/// The SDS against its 500 N/m bias spring with `preload`, N.
fn sds_bank_loaded(n_systems: usize, constitutive: Constitutive, preload: f64) -> Bank {
    Bank::new(BankSpec {
        n_systems,
        topology: Topology::new(1, 1, 8, 1).expect("topology"),
        params: WireParams::table_a1(),
        overrides: vec![],
        load: Load::Spring {
            stiffness: 500.0,
            preload,
        },
        load_scale: vec![],
        silicone_stiffness: 0.0,
        circuit: Circuit {
            sampling_resistance: 1.0,
            lead_resistance: 0.0,
        },
        initial_temperature: None,
        sheath: None,
        constitutive,
        cooling: Default::default(),
    })
    .expect("bank")
}

fn heat(bank: &mut Bank, duration: f64, method: Method) {
    let (level, duty) = ([1.2], [1.0]);
    let drive = Drive {
        kind: DriveKind::Current,
        level: Broadcast {
            data: &level,
            rows: 1,
            cols: 1,
        },
        duty: Broadcast {
            data: &duty,
            rows: 1,
            cols: 1,
        },
        resolved_period: None,
    };
    bank.advance(duration, &drive, method, &AtomicBool::new(false))
        .expect("advance");
}

fn rk4(c: &mut Criterion) {
    let dt = 1e-4;
    let steps = 100;
    for level in SimdLevel::ALL.into_iter().filter(|l| l.supported()) {
        dispatch::force(level).expect("supported level");
        let mut group = c.benchmark_group(format!("rk4_sds8_heating_{}", level.name()));
        for n in [16usize, 1024] {
            group.throughput(Throughput::Elements((n * 8 * steps) as u64));
            group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
                let template = sds_bank(n);
                b.iter_batched(
                    || template.clone(),
                    |mut bank| heat(&mut bank, dt * steps as f64, Method::Rk4 { dt }),
                    criterion::BatchSize::LargeInput,
                );
            });
        }
        group.finish();
    }
    dispatch::force(dispatch::detected()).expect("detected level");
}

/// Bare `liang_rogers` (lanes) against bare `brinson` (its implicit step, in lane groups and
/// one system at a time) on the same heating against the paper's bias spring (0.5 N preload),
/// in wire-steps per second.
fn constitutive(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_sds8_heating_constitutive");
    let (dt, steps, n) = (1e-4, 100, 64usize);
    group.throughput(Throughput::Elements((n * 8 * steps) as u64));
    let laws = [
        ("liang_rogers", Constitutive::LiangRogers),
        (
            "brinson",
            Constitutive::Brinson(sma_core::BrinsonSetup::default()),
        ),
    ];
    for (name, law) in laws {
        group.bench_function(name, |b| {
            let template = sds_bank_loaded(n, law, 0.5);
            b.iter_batched(
                || template.clone(),
                |mut bank| heat(&mut bank, dt * steps as f64, Method::Rk4 { dt }),
                criterion::BatchSize::LargeInput,
            );
        });
    }
    // The same brinson heating with every system on its own (the scalar path).
    dispatch::use_lanes(false);
    group.bench_function("brinson_one_system_at_a_time", |b| {
        let brinson = Constitutive::Brinson(sma_core::BrinsonSetup::default());
        let template = sds_bank_loaded(n, brinson, 0.5);
        b.iter_batched(
            || template.clone(),
            |mut bank| heat(&mut bank, dt * steps as f64, Method::Rk4 { dt }),
            criterion::BatchSize::LargeInput,
        );
    });
    dispatch::use_lanes(true);
    group.finish();
}

fn adaptive(c: &mut Criterion) {
    let mut group = c.benchmark_group("adaptive_sds8_heating_0p15s");
    let n = 256;
    group.throughput(Throughput::Elements((n * 8) as u64));
    group.bench_function("rtol1e-6", |b| {
        let template = sds_bank(n);
        let method = Method::Adaptive {
            rtol: 1e-6,
            atol: 1e-6,
            max_steps: 1_000_000,
            h_min: 1e-12,
            h_max: f64::INFINITY,
        };
        b.iter_batched(
            || template.clone(),
            |mut bank| heat(&mut bank, 0.15, method),
            criterion::BatchSize::LargeInput,
        );
    });
    group.finish();
}

criterion_group!(benches, rk4, constitutive, adaptive);
criterion_main!(benches);
