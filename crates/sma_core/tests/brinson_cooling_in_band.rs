//! Cooling below M_s under a stress inside the detwinning band (docs/physics.md, "Two
//! martensites"): stress-induced martensite forms above M_s until the detwinning stops at M_s,
//! then the rest of the austenite turns to martensite on the thermal branch in the share
//! `w(sigma)`. Both forward branches are past their frontiers there; the detwinning once took
//! priority, the fractions jumped in the stress and the wire stalled with austenite below M_f.

use sma_core::physics::brinson::{BrinsonLaw, BrinsonParams, InitialMartensite};
use std::f64::consts::PI;

#[test]
fn a_wire_cooled_inside_the_detwinning_band_ends_all_martensite_in_the_closed_form_split() {
    let p = BrinsonParams::table_a1();
    let law = BrinsonLaw::new(p).unwrap();
    let sigma = 95e6;
    let mut s = law
        .initial_state(InitialMartensite::Austenite, 90.0, sigma)
        .unwrap();
    let n = 6500;
    let mut last = (0.0, 0.0);
    for k in 1..=n {
        let t = 90.0 - 65.0 * k as f64 / n as f64;
        law.update_stress(&mut s, t, sigma);
        // continuous in the stress: a step of 1 Pa either side moves nothing noticeably
        for ds in [-1.0, 1.0] {
            let ph = law.phases(&s, t, sigma + ds);
            assert!(
                (ph.xi_s - s.xi_s).abs() < 1e-6 && (ph.xi_t - s.xi_t).abs() < 1e-6,
                "T {t}"
            );
        }
        assert!(s.xi_s >= last.0 - 1e-15 && s.xi_s + s.xi_t >= last.0 + last.1 - 1e-15);
        last = (s.xi_s, s.xi_t);
    }
    let u = (sigma - p.detwin_start_stress) / (p.detwin_finish_stress - p.detwin_start_stress);
    let above = 0.5 * (1.0 + (PI * (1.0 - u)).cos()); // theta = pi (1 - u) at M_s
    let w = 0.5 * (1.0 - (PI * u).cos());
    assert!(
        (s.xi_s + s.xi_t - 1.0).abs() < 1e-12,
        "xi {}",
        s.xi_s + s.xi_t
    );
    assert!(
        (s.xi_s - (above + w * (1.0 - above))).abs() < 1e-9,
        "xi_S {}",
        s.xi_s
    );
}
