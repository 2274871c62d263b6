//! The detwinning branch below M_s does not ratchet on the noise of the stress it is given.
//! Below M_s its angle does not depend on the temperature, so under a steady load inside the
//! detwinning band it sits on its frontier while the thermal branch moves and re-anchors it
//! at every step. Anchored at the present angle, its frontier followed the stress's noise and
//! every rise of it detwinned a little more: in the bank (stresses from roots to about 1e-4
//! Pa) xi_S ended 1.8e-8 above the closed form after 10^4 steps of cooling under 95 MPa.

use sma_core::physics::brinson::{BrinsonLaw, BrinsonParams, InitialMartensite};
use std::f64::consts::PI;

#[test]
fn cooling_inside_the_band_under_a_noisy_stress_ends_on_the_closed_form() {
    let p = BrinsonParams::table_a1();
    let law = BrinsonLaw::new(p).unwrap();
    let sigma = 95e6;
    let u = (sigma - p.detwin_start_stress) / (p.detwin_finish_stress - p.detwin_start_stress);
    let above = 0.5 * (1.0 + (PI * (1.0 - u)).cos()); // detwinned at M_s: theta = pi (1 - u)
    let w = 0.5 * (1.0 - (PI * u).cos()); // the detwinned share of what forms below M_s
    let closed = above + w * (1.0 - above);
    // The stress alternates +-1e-3 Pa about 95 MPa (the law's own stress tolerance), cooling
    // from 90 C to 25 C in 40,000 steps (30,000 of them below M_s).
    for noise in [0.0, 1e-3] {
        let mut s = law
            .initial_state(InitialMartensite::Austenite, 90.0, sigma)
            .unwrap();
        let n = 40_000;
        for k in 1..=n {
            let t = 90.0 - 65.0 * k as f64 / n as f64;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            law.update_stress(&mut s, t, sigma + sign * noise);
        }
        assert!((s.xi_s + s.xi_t - 1.0).abs() < 1e-12);
        // The bound: what the noise can move once, (1 - xi_S) pi/(s_f - s_s) 2e-3 Pa < 6e-11.
        // Re-anchored at the present angle (the rule before), the same drive on the
        // independent reference's law (tests/independent_brinson.py without its 1e-9 rad
        // margin) ends 1.3e-7 high with the noise, 2e-15 without.
        assert!(
            (s.xi_s - closed).abs() < 1e-10,
            "noise {noise} Pa: xi_S {} against {closed} ({:e})",
            s.xi_s,
            s.xi_s - closed
        );
    }
}
