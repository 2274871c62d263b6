//! Convection correlations against their closed forms and hand calculations with the air
//! properties of Incropera and DeWitt's Table A.4 (interpolated linearly between 300 and 350 K
//! by hand).

use sma_core::physics::convection::{
    radiation_coefficient, Air, AirCooling, Convection, Orientation, PlateOrientation, Surface,
    KELVIN, STEFAN_BOLTZMANN,
};

/// Incropera and DeWitt, Table A.4 (air, 1 atm): `c_p`, J/(kg K), at 200, 250, ..., 1000 K.
const CP_TABLE: [f64; 17] = [
    1007.0, 1006.0, 1007.0, 1009.0, 1014.0, 1021.0, 1030.0, 1040.0, 1051.0, 1063.0, 1075.0, 1087.0,
    1099.0, 1110.0, 1121.0, 1131.0, 1141.0,
];

#[test]
fn air_properties_match_the_table() {
    // (K, nu m^2/s, k W/(m K), alpha m^2/s, Pr): Incropera and DeWitt, Table A.4.
    // Within 2 % up to 350 K (the wire's film temperatures), 2.5 % at 400 K (the diffusivity,
    // 2.05 % low: Sutherland's k 0.6 % low, the ideal gas 1.3 % dense), 3 % at 500 K.
    for (tk, nu, k, alpha, pr, tol) in [
        (300.0, 15.89e-6, 26.3e-3, 22.5e-6, 0.707, 0.02),
        (350.0, 20.92e-6, 30.0e-3, 29.9e-6, 0.700, 0.02),
        (400.0, 26.41e-6, 33.8e-3, 38.3e-6, 0.690, 0.025),
        (500.0, 38.79e-6, 40.7e-3, 56.7e-6, 0.684, 0.03),
    ] {
        let a = Air::at_celsius(tk - KELVIN);
        for (got, want) in [
            (a.kinematic_viscosity(), nu),
            (a.conductivity, k),
            (a.diffusivity(), alpha),
            (a.prandtl(), pr),
        ] {
            assert!((got - want).abs() <= tol * want, "{tk} K: {got} vs {want}");
        }
    }
    // The specific heat's fit: within 0.82 J/(kg K) of every row.
    for (i, &cp) in CP_TABLE.iter().enumerate() {
        let tk = 200.0 + 50.0 * i as f64;
        let got = Air::at_celsius(tk - KELVIN).specific_heat;
        assert!((got - cp).abs() <= 0.82, "{tk} K: {got} vs {cp}");
    }
    // Held at the ends of 200-1000 K.
    assert_eq!(Air::at_celsius(2000.0), Air::at_celsius(1000.0 - KELVIN));
    assert_eq!(Air::at_celsius(-150.0), Air::at_celsius(200.0 - KELVIN));
}

/// Churchill and Chu's closed form with `powf`.
fn churchill_chu(ra: f64, pr: f64, c0: f64, cp: f64) -> f64 {
    let f = (1.0 + (cp / pr).powf(9.0 / 16.0)).powf(8.0 / 27.0);
    let n = c0 + 0.387 * ra.powf(1.0 / 6.0) / f;
    n * n
}

#[test]
fn churchill_chu_nusselt_numbers_are_the_closed_forms() {
    // The coefficient over a cylinder of diameter d is Nu k/d with Ra and Pr of the film; the
    // module's root-and-polynomial evaluation against powf, from a thin wire barely above
    // ambient (Ra ~ 1e-9) to a pipe (Ra ~ 1e9).
    for (d, ts, ta) in [
        (0.025e-3, 25.001, 25.0),
        (0.15e-3, 80.0, 25.0),
        (0.25e-3, 600.0, 25.0),
        (0.15e-3, -20.0, 25.0),
        (0.1, 165.0, 23.0),
    ] {
        let air = Air::at_celsius(0.5 * (ts + ta));
        let ra = air.rayleigh(ts - ta, d);
        let want = churchill_chu(ra, air.prandtl(), 0.60, 0.559) * air.conductivity / d;
        let got = Surface::HorizontalCylinder { diameter: d }.coefficient(ts, ta);
        assert!(
            (got - want).abs() <= 5e-11 * want,
            "{d} {ts}: {got} vs {want}"
        );
        let want = churchill_chu(ra, air.prandtl(), 0.825, 0.492) * air.conductivity / d;
        let got = Surface::Plate {
            length: d,
            orientation: PlateOrientation::Vertical,
        }
        .coefficient(ts, ta);
        assert!(
            (got - want).abs() <= 5e-11 * want,
            "{d} {ts}: {got} vs {want}"
        );
    }
    // The conduction limit of the cylinder: Nu -> 0.36 as Ra -> 0 (at the floor Ra = 1e-30,
    // 0.36 + 3.9e-6).
    let air = Air::at_celsius(25.0);
    let h = Surface::HorizontalCylinder { diameter: 1e-3 }.coefficient(25.0, 25.0);
    let nu = h * 1e-3 / air.conductivity;
    assert!(nu > 0.36 && nu - 0.36 < 5e-6, "{nu}");
}

#[test]
fn churchill_chu_for_the_bare_015_mm_wire() {
    // Hand calculation, Churchill-Chu with the table's properties at the film temperature:
    // (surface C, h W/(m^2 K)) in still air at 25 C.
    let wire = Surface::HorizontalCylinder { diameter: 0.15e-3 };
    for (ts, want) in [(60.0, 101.59), (80.0, 106.47), (100.0, 110.54)] {
        let h = wire.coefficient(ts, 25.0);
        assert!((h - want).abs() <= 0.02 * want, "{ts} C: {h} vs {want}");
        assert!((90.0..=118.0).contains(&h));
    }
    // Rises with the temperature difference, falls with the diameter.
    assert!(wire.coefficient(150.0, 25.0) > wire.coefficient(100.0, 25.0));
    let thick = Surface::HorizontalCylinder { diameter: 0.5e-3 };
    assert!(thick.coefficient(80.0, 25.0) < wire.coefficient(80.0, 25.0));
}

#[test]
fn plate_correlations() {
    // Vertical 95 mm sheet at 45 C in air at 25 C: hand calculation 5.10 W/(m^2 K).
    let sheet = Surface::Plate {
        length: 0.095,
        orientation: PlateOrientation::Vertical,
    };
    let h = sheet.coefficient(45.0, 25.0);
    assert!((h - 5.104).abs() <= 0.02 * 5.104, "{h}");
    // A hot face up sheds more than a hot face down; a cold face up behaves as a hot face down.
    let up = Surface::Plate {
        length: 0.01,
        orientation: PlateOrientation::FacingUp,
    };
    let down = Surface::Plate {
        length: 0.01,
        orientation: PlateOrientation::FacingDown,
    };
    assert!(up.coefficient(60.0, 25.0) > down.coefficient(60.0, 25.0));
    assert!((up.coefficient(25.0, 60.0) - down.coefficient(60.0, 25.0)).abs() < 0.05);
    // The horizontal sheet is the mean of its two faces.
    let cooling = AirCooling {
        convection: Some(Convection::Natural {
            orientation: Orientation::Horizontal,
            length: Some(0.01),
        }),
        emissivity: 0.0,
    };
    let mean = 0.5 * (up.coefficient(60.0, 25.0) + down.coefficient(60.0, 25.0));
    assert_eq!(cooling.sheet_coefficient(10.0, 0.08, 60.0, 25.0), mean);
}

#[test]
fn radiation_is_the_grey_body_law() {
    let (eps, t, t0) = (0.9, 45.0, 25.0);
    let (a, b) = (t + KELVIN, t0 + KELVIN);
    let direct = eps * STEFAN_BOLTZMANN * (a.powi(4) - b.powi(4)) / (t - t0);
    assert!((radiation_coefficient(eps, t, t0) - direct).abs() < 1e-12 * direct);
    assert!((direct - 5.979).abs() < 1e-3);
    let cooling = AirCooling {
        convection: Some(Convection::Constant { h: 5.0 }),
        emissivity: eps,
    };
    let h = cooling.sheet_coefficient(10.0, 0.08, t, t0);
    assert!((h - (5.0 + direct)).abs() < 1e-12);
    // Without a law the sheath's own coefficient.
    let own = AirCooling::default();
    assert_eq!(own.sheet_coefficient(10.0, 0.08, t, t0), 10.0);
}

#[test]
fn errors_name_the_parameter() {
    let bad = |c: AirCooling, sheathed: bool, name: &str| {
        let e = c.validate(sheathed).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    };
    let natural = |orientation, length| {
        Some(Convection::Natural {
            orientation,
            length,
        })
    };
    bad(
        AirCooling {
            convection: None,
            emissivity: 1.5,
        },
        false,
        "emissivity",
    );
    bad(
        AirCooling {
            convection: Some(Convection::Constant { h: f64::NAN }),
            emissivity: 0.0,
        },
        false,
        "convection.h",
    );
    let vertical_wire = AirCooling {
        convection: natural(Orientation::Vertical, None),
        emissivity: 0.0,
    };
    bad(vertical_wire, false, "convection.orientation");
    assert!(vertical_wire.validate(true).is_ok());
    bad(
        AirCooling {
            convection: natural(Orientation::Horizontal, None),
            emissivity: 0.0,
        },
        true,
        "convection.length",
    );
    bad(
        AirCooling {
            convection: natural(Orientation::Horizontal, Some(0.01)),
            emissivity: 0.0,
        },
        false,
        "convection.length",
    );
    bad(
        AirCooling {
            convection: natural(Orientation::Vertical, Some(-1.0)),
            emissivity: 0.0,
        },
        true,
        "convection.length",
    );
    assert!(Surface::HorizontalCylinder { diameter: 0.0 }
        .validated()
        .is_err());
}
