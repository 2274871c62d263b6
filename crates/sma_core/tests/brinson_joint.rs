//! The total-form law with two martensites on the ankle joint (docs/physics.md, "Two
//! martensites in the bank", "On the joint"): two antagonistic chains whose cold wires detwin
//! when the other side pulls, with a soft tendon lump or a stiff line.

mod common;
use common::*;
use sma_core::physics::brinson::InitialMartensite;
use sma_core::topology::wv;
use sma_core::*;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

const AREA: f64 = PI * 0.15e-3 * 0.15e-3 / 4.0;

fn joint(tendon_stiffness: f64) -> Joint {
    Joint {
        moment_arm: 0.014,
        inertia: 1.7e-4,
        damping: 0.02,
        tendon_stiffness,
        tendon_preload: 0.5,
        gravity_torque: 0.025,
        load_torque: 0.0,
        load_torque_slope: 0.0,
    }
}

fn bank(j: Joint, kind: InitialMartensite) -> Bank {
    let mut s = spec(1, 1, Load::Joint(j));
    // The heated agonist ends near 690 MPa, beyond the bearing stress: without unrecoverable
    // strain, so that its length is the law's elastic one (tested in `brinson_plastic.rs`).
    s.params = WireParams::table_a1().with(P::TripCoefficient, 0.0);
    s.constitutive = Constitutive::Brinson(BrinsonSetup {
        initial_martensite: kind,
        ..BrinsonSetup::default()
    });
    Bank::new(s).unwrap()
}

/// Chain 0's channel at `amps`, chain 1's off, for `duration` in steps of `dt`.
fn pull(bank: &mut Bank, duration: f64, amps: [f64; 2], dt: f64) {
    let du = [1.0];
    let d = Drive {
        kind: DriveKind::Current,
        level: Broadcast {
            data: &amps,
            rows: 1,
            cols: 2,
        },
        duty: Broadcast {
            data: &du,
            rows: 1,
            cols: 1,
        },
        resolved_period: None,
    };
    bank.advance(duration, &d, rk4(dt), &AtomicBool::new(false))
        .unwrap();
    assert_eq!(bank.status().unwrap(), vec![0]);
}

fn one(v: Result<Vec<f64>>, i: usize) -> f64 {
    v.unwrap()[i]
}

/// Undriven, the joint stays where it was installed: at rest at theta = 0 with the tendons'
/// pretensions, nothing moving over 5,000 steps, with the soft lump and the stiff line.
#[test]
fn joint_at_rest_does_not_drift() {
    for (k, kind) in [
        (500.0, InitialMartensite::Twinned),
        (1e5, InitialMartensite::Detwinned),
    ] {
        let j = joint(k);
        let mut b = bank(j.clone(), kind);
        let xi_s = b.detwinned_fraction().unwrap();
        pull(&mut b, 0.5, [0.0, 0.0], 1e-4);
        let (a, w) = b.joint().unwrap();
        assert!(a[0].abs() < 1e-12 && w[0].abs() < 1e-10, "{a:?} {w:?}");
        let f = b.chain_force().unwrap();
        let pre = [
            j.tendon_preload + j.gravity_torque / j.moment_arm,
            j.tendon_preload,
        ];
        for c in 0..2 {
            assert!((f[c] - pre[c]).abs() < 1e-9, "{f:?}");
        }
        assert_eq!(b.detwinned_fraction().unwrap(), xi_s);
    }
}

/// Chain 0 heated to austenite pulls the cold antagonist past `detwin_start_stress`: the
/// antagonist detwins on Brinson's branch below `M_s`, `xi_S = (1 - cos(pi u))/2` with
/// `u = (sigma - s_s)/(s_f - s_s)` at the stress it carries (rising to the end of the run, so
/// the present stress is the branch's frontier), and its length is the law's,
/// `L_A (1 + eps_L xi_S + sigma/E(xi))` from its twinned installation at the preload.
/// Through the soft 500 N/m lump the antagonist barely reaches the band; through a stiff line
/// it takes most of the agonist's stroke as detwinning.
#[test]
fn antagonist_detwins_past_the_critical_stress() {
    let (s_s, s_f) = (70e6, 120e6);
    let mut detwinned = vec![];
    for k in [500.0, 1e5] {
        let j = joint(k);
        let mut b = bank(j.clone(), InitialMartensite::Twinned);
        // Installed at 0.5 N (28 MPa, below s_s): twinned; the agonist at 2.29 N detwins.
        assert_eq!(one(b.detwinned_fraction(), 1), 0.0);
        assert_eq!(one(b.twinned_fraction(), 1), 1.0);
        assert_eq!(one(b.detwinned_fraction(), 0), 1.0);
        let duration = if k < 1e3 { 0.9 } else { 0.5 };
        pull(&mut b, duration, [0.6, 0.0], 1e-4);
        let (a, w) = b.joint().unwrap();
        assert!(a[0] > 0.0 && w[0] > 0.0, "still dorsiflexing: {a:?} {w:?}");
        let sigma = one(b.wire_var(wv::SIG), 1);
        assert!(sigma > s_s, "{sigma}");
        let u = ((sigma - s_s) / (s_f - s_s)).min(1.0);
        let xi_s = one(b.detwinned_fraction(), 1);
        let closed = 0.5 * (1.0 - (PI * u).cos());
        eprintln!(
            "k {k}: sigma {sigma:.4e} Pa, xi_S {xi_s:.6} (closed form {closed:.6}), theta {a:?}"
        );
        assert!((xi_s - closed).abs() < 1e-9, "{xi_s} vs {closed}");
        // Detwinned martensite comes from the twinned only (cold: no austenite).
        assert!((xi_s + one(b.twinned_fraction(), 1) - 1.0).abs() < 1e-12);
        let l_a = 0.08 / (1.0 + 0.5 / AREA / 28e9);
        let length = l_a * (1.0 + 0.05 * xi_s + sigma / 28e9);
        let x1 = one(b.sds_contraction(), 1);
        assert!(
            (x1 - (0.08 - length)).abs() < 1e-12,
            "{x1} vs {}",
            0.08 - length
        );
        detwinned.push(xi_s);
    }
    assert!(detwinned[0] > 0.01 && detwinned[0] < 0.2, "{detwinned:?}");
    assert!(detwinned[1] > 0.5, "{detwinned:?}");
}

/// The agonist heated to full austenite (strain `sigma/E_A` whatever its temperature) against a
/// detwinned antagonist (elastic at `xi_S = 1`, strain `eps_L + sigma/E_M`) through a 1e4 N/m
/// line settles where the torques balance. By hand: each chain's tension is linear in the angle,
/// `F_c (1 + k L_A,c/(A E_c)) = P_c + k (L0 - L_A,c (1 + eps_c) -/+ r theta)`, and
/// `r (F_0 - F_1) = tau_g cos(theta)` is solved by Newton.
#[test]
fn equilibrium_angle_matches_the_static_balance() {
    let k = 1e4;
    let j = joint(k);
    let mut b = bank(j.clone(), InitialMartensite::Detwinned);
    pull(&mut b, 1.6, [0.6, 0.0], 2e-4);
    assert!(one(b.wire_var(wv::XI), 0) == 0.0 && one(b.detwinned_fraction(), 1) == 1.0);
    let (a, w) = b.joint().unwrap();
    let (l0, e_a, e_m, eps_l, r) = (0.08, 83e9, 28e9, 0.05, j.moment_arm);
    let p = [j.tendon_preload + j.gravity_torque / r, j.tendon_preload];
    let l_a = [
        l0 / (1.0 + eps_l + p[0] / AREA / e_m),
        l0 / (1.0 + eps_l + p[1] / AREA / e_m),
    ];
    let force = |theta: f64| -> [f64; 2] {
        [
            (p[0] + k * (l0 - l_a[0] - r * theta)) / (1.0 + k * l_a[0] / (AREA * e_a)),
            (p[1] + k * (l0 - l_a[1] * (1.0 + eps_l) + r * theta))
                / (1.0 + k * l_a[1] / (AREA * e_m)),
        ]
    };
    let residual = |theta: f64| {
        let f = force(theta);
        r * (f[0] - f[1]) - j.gravity_torque * theta.cos()
    };
    let mut theta = 0.0;
    for _ in 0..50 {
        let d = (residual(theta + 1e-7) - residual(theta - 1e-7)) / 2e-7;
        theta -= residual(theta) / d;
    }
    let f = force(theta);
    eprintln!(
        "theta {} (hand {theta}), omega {}, F {:?} (hand {f:?})",
        a[0],
        w[0],
        b.chain_force().unwrap()
    );
    assert!(f[0] > 0.0 && f[1] > 0.0);
    assert!(theta > 0.1, "{theta}");
    assert!((a[0] - theta).abs() < 1e-11, "{} vs {theta}", a[0]);
    assert!(w[0].abs() < 1e-8, "{w:?}");
    let fm = b.chain_force().unwrap();
    assert!((fm[0] - f[0]).abs() < 1e-7 && (fm[1] - f[1]).abs() < 1e-7);
}

/// Energy of the mechanism, from the state after every step: the work the chains' contraction
/// does against their tensions, `sum_c int F_c dX_c`, is the joint's kinetic energy, the
/// tendons' elastic energy `F^2/(2 k)`, the damping's loss `int c omega^2 dt` and the foot's
/// potential `tau_g sin(theta)`, to the quadrature's O(h^2) (trapezoidal in the samples).
#[test]
fn work_of_the_chains_balances_the_joints_energy() {
    let k = 1e4;
    let j = joint(k);
    let mut b = bank(j.clone(), InitialMartensite::Twinned);
    let dt = 1e-4;
    let state = |b: &Bank| {
        let (a, w) = b.joint().unwrap();
        let f = b.chain_force().unwrap();
        let x = b.chain_contraction().unwrap();
        (a[0], w[0], [f[0], f[1]], [x[0], x[1]])
    };
    let tendon = |f: [f64; 2]| (f[0] * f[0] + f[1] * f[1]) / (2.0 * k);
    let (mut prev, start) = (state(&b), state(&b));
    let (mut work, mut damping) = (0.0, 0.0);
    for n in 0..6000 {
        let amps = if n < 5000 { [0.6, 0.0] } else { [0.0, 0.0] };
        pull(&mut b, dt, amps, dt);
        let now = state(&b);
        for c in 0..2 {
            assert!(now.2[c] > 0.0, "taut tendons");
            work += 0.5 * (now.2[c] + prev.2[c]) * (now.3[c] - prev.3[c]);
        }
        damping += j.damping * (0.5 * (now.1 + prev.1)).powi(2) * dt;
        prev = now;
    }
    let (theta, omega, f, _) = prev;
    let kinetic = 0.5 * j.inertia * omega * omega;
    let stored = tendon(f) - tendon(start.2);
    let potential = j.gravity_torque * (theta.sin() - start.0.sin());
    let balance = work - kinetic - stored - damping - potential;
    eprintln!("theta {theta}, work {work:e} J: kinetic {kinetic:e}, tendons {stored:e}, damping {damping:e}, gravity {potential:e}; residual {balance:e}");
    assert!(theta > 0.1 && damping > 0.1 * work, "{theta} {damping}");
    assert!(balance.abs() < 1e-7 * work, "{balance:e} of {work:e}");
}

/// A joint the brinson bank cannot run names its parameter.
#[test]
fn bad_joint_inputs_name_the_parameter() {
    let name = |j: Joint| {
        let mut s = spec(1, 1, Load::Joint(j));
        s.constitutive = Constitutive::Brinson(BrinsonSetup::default());
        Bank::new(s).unwrap_err().field().map(str::to_string)
    };
    let mut j = joint(1e4);
    j.moment_arm = 0.0;
    assert_eq!(name(j).as_deref(), Some("joint.moment_arm"));
    let mut j = joint(1e4);
    j.tendon_stiffness = f64::NAN;
    assert_eq!(name(j).as_deref(), Some("joint.tendon_stiffness"));
    let mut j = joint(1e4);
    j.inertia = -1.0;
    assert_eq!(name(j).as_deref(), Some("joint.inertia"));
}
