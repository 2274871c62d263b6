//! Validated wire parameters (SI units, temperatures in degrees Celsius).
//!
//! A [`WireParams`] is a fixed array of named values so that a bank can hold one per wire
//! (Monte Carlo scatter) and Python can address any of them by name. [`FIELDS`] is the single
//! home of every parameter's name, unit, meaning and allowed range.

use crate::error::{Result, SmaError};
use crate::num::{LaneVec, Real};
use crate::physics::convection::{AirCooling, Convection, WireLossOf};

/// How a parameter's value is bounded.
#[derive(Debug, Clone, Copy)]
pub struct FieldSpec {
    /// Name used in Python, TOML and error messages.
    pub name: &'static str,
    /// SI unit (temperatures in degrees Celsius).
    pub unit: &'static str,
    /// What the parameter is.
    pub doc: &'static str,
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// Whether `min` itself is excluded (strictly positive sizes).
    pub min_exclusive: bool,
}

macro_rules! fields {
    ($( $idx:ident = $name:literal, $unit:literal, $min:expr, $max:expr, $excl:expr, $doc:literal; )*) => {
        /// Index of each parameter inside [`WireParams::values`].
        #[allow(non_camel_case_types, missing_docs)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[repr(usize)]
        pub enum P { $( $idx, )* }
        /// Every parameter, in index order.
        pub const FIELDS: &[FieldSpec] = &[ $( FieldSpec { name: $name, unit: $unit, doc: $doc, min: $min, max: $max, min_exclusive: $excl }, )* ];
    };
}

fields! {
    Diameter = "diameter", "m", 0.0, 5e-3, true, "wire diameter d";
    Length = "length", "m", 0.0, 10.0, true, "wire length L0 (stretched, fully martensitic)";
    Density = "density", "kg/m^3", 0.0, 2e4, true, "density rho";
    SpecificHeat = "specific_heat", "J/(kg K)", 0.0, 1e4, true, "specific heat c";
    LatentHeat = "latent_heat", "J/kg", 0.0, 1e6, false, "latent heat of transformation H";
    H0 = "h0", "W/(m^2 K)", 0.0, 1e6, true, "heat transfer coefficient h(T) = h0 + h2*T^2";
    H2 = "h2", "W/(m^2 K^3)", 0.0, 1e3, false, "quadratic heat transfer coefficient h2";
    Ambient = "ambient_temperature", "C", -100.0, 300.0, false, "ambient temperature T_0";
    As = "a_s", "C", -150.0, 400.0, false, "austenite start temperature A_s";
    Af = "a_f", "C", -150.0, 400.0, false, "austenite finish temperature A_f";
    Ms = "m_s", "C", -150.0, 400.0, false, "martensite start temperature M_s";
    Mf = "m_f", "C", -150.0, 400.0, false, "martensite finish temperature M_f";
    Ca = "c_a", "Pa/K", 0.0, 1e9, true, "stress influence on austenite temperatures C_A";
    Cm = "c_m", "Pa/K", 0.0, 1e9, true, "stress influence on martensite temperatures C_M";
    Ea = "e_a", "Pa", 1e8, 1e12, false, "Young's modulus of austenite E_A";
    Em = "e_m", "Pa", 1e8, 1e12, false, "Young's modulus of martensite E_M";
    EpsR = "eps_r", "-", 0.0, 0.1, true, "maximum recoverable strain eps_r";
    ResPerLength = "resistance_per_length", "ohm/m", 0.0, 1e5, true, "martensite resistance per metre at the reference temperature";
    RhoARatio = "austenite_resistivity_ratio", "-", 0.1, 10.0, false, "rho_A / rho_M";
    AlphaM = "alpha_m", "1/K", -1e-2, 1e-1, false, "temperature coefficient of martensite resistivity";
    AlphaA = "alpha_a", "1/K", -1e-2, 1e-1, false, "temperature coefficient of austenite resistivity";
    RefTemp = "resistivity_reference_temperature", "C", -100.0, 300.0, false, "temperature at which resistance_per_length holds";
    BearingStress = "bearing_stress", "Pa", 0.0, 1e10, true, "stress limit sigma_lim above which transformation strain turns unrecoverable";
    TripCoefficient = "trip_coefficient", "-", 0.0, 1e3, false, "unrecoverable fraction of the stroke per unit of (sigma/sigma_lim - 1)";
    FatigueCoefficient = "fatigue_coefficient", "-", 0.0, 1.0, false, "unrecoverable fraction of every recovery (functional fatigue)";
    DetwinStart = "detwin_start_stress", "Pa", 0.0, 1e10, false, "critical stress where detwinning starts s_s (constitutive='brinson')";
    DetwinFinish = "detwin_finish_stress", "Pa", 0.0, 1e10, true, "critical stress where detwinning finishes s_f (constitutive='brinson')";
}

/// Number of parameters of a wire.
pub const N_PARAMS: usize = FIELDS.len();

/// Names of every parameter, in index order.
pub fn field_names() -> Vec<&'static str> {
    FIELDS.iter().map(|f| f.name).collect()
}

/// Index of a parameter by name.
pub fn field_index(name: &str) -> Result<usize> {
    FIELDS
        .iter()
        .position(|f| f.name == name)
        .ok_or_else(|| SmaError::UnknownParameter {
            name: name.to_string(),
        })
}

/// One wire's parameters. Build with a preset and [`WireParams::with`], then [`WireParams::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WireParams {
    /// Values in the order of [`FIELDS`].
    pub values: [f64; N_PARAMS],
}

impl WireParams {
    /// The paper's Table A1 (Jia et al.), with `h0 = 100 W/(m^2 K)` (not in the table; docs/model.md,
    /// Convection: natural convection around a bare 0.15 mm wire gives 90-118) and the resistance
    /// defaults of docs/model.md, Resistance.
    pub fn table_a1() -> Self {
        let mut v = [0.0; N_PARAMS];
        let mut set = |p: P, x: f64| v[p as usize] = x;
        set(P::Diameter, 0.15e-3);
        set(P::Length, 0.080);
        set(P::Density, 6450.0);
        set(P::SpecificHeat, 837.0);
        set(P::LatentHeat, 24.2e3);
        set(P::H0, 100.0);
        set(P::H2, 0.0);
        set(P::Ambient, 25.0);
        set(P::As, 71.5);
        set(P::Af, 79.7);
        set(P::Ms, 54.5);
        set(P::Mf, 41.4);
        set(P::Ca, 12e6);
        set(P::Cm, 10e6);
        set(P::Ea, 83e9);
        set(P::Em, 28e9);
        set(P::EpsR, 0.05);
        set(P::ResPerLength, 57.0);
        set(P::RhoARatio, 0.93);
        set(P::AlphaM, 1.0e-3);
        set(P::AlphaA, 2.0e-4);
        set(P::RefTemp, 25.0);
        // 12 N over one 0.15 mm wire's section (paper section 3.2, Fig. 4).
        set(
            P::BearingStress,
            12.0 / (std::f64::consts::PI * 0.15e-3 * 0.15e-3 / 4.0),
        );
        set(P::TripCoefficient, 4.0);
        set(P::FatigueCoefficient, 0.0);
        // Flexinol's detwinning stresses (docs/physics.md, "Parameters and installation").
        set(
            P::DetwinStart,
            crate::physics::brinson::FLEXINOL_DETWIN_START,
        );
        set(
            P::DetwinFinish,
            crate::physics::brinson::FLEXINOL_DETWIN_FINISH,
        );
        WireParams { values: v }
    }

    /// Dynalloy Flexinol LT, 0.006 in (0.15 mm): vendor transformation temperatures 68/78/52/42 C
    /// and 1.3 ohm/in (51 ohm/m); the rest as [`WireParams::table_a1`] (docs/model.md, Parameters).
    pub fn flexinol_lt_006() -> Self {
        Self::table_a1()
            .with(P::As, 68.0)
            .with(P::Af, 78.0)
            .with(P::Ms, 52.0)
            .with(P::Mf, 42.0)
            .with(P::ResPerLength, 1.3 / 0.0254)
    }

    /// A copy with one value replaced (not validated; call [`WireParams::validate`]).
    pub fn with(mut self, p: P, value: f64) -> Self {
        self.values[p as usize] = value;
        self
    }

    /// A value by index.
    #[inline]
    pub fn get(&self, p: P) -> f64 {
        self.values[p as usize]
    }

    /// Check every value and the relations between them. `wire` is reported in the error.
    pub fn validate_at(&self, wire: Option<usize>) -> Result<()> {
        for (spec, &value) in FIELDS.iter().zip(self.values.iter()) {
            let below = if spec.min_exclusive {
                value <= spec.min
            } else {
                value < spec.min
            };
            if !value.is_finite() || below || value > spec.max {
                let lo = if spec.min_exclusive { "<" } else { "<=" };
                return Err(SmaError::InvalidParameter {
                    field: spec.name,
                    value,
                    allowed: format!(
                        "finite, {} {lo} {} <= {} {}",
                        spec.min, spec.name, spec.max, spec.unit
                    ),
                    wire,
                });
            }
        }
        let rel = |field: &'static str, value: f64, ok: bool, allowed: String| -> Result<()> {
            if ok {
                Ok(())
            } else {
                Err(SmaError::InvalidParameter {
                    field,
                    value,
                    allowed,
                    wire,
                })
            }
        };
        let (a_s, a_f, m_s, m_f) = (
            self.get(P::As),
            self.get(P::Af),
            self.get(P::Ms),
            self.get(P::Mf),
        );
        rel("a_s", a_s, a_s < a_f, format!("a_s < a_f = {a_f} C"))?;
        rel("m_f", m_f, m_f < m_s, format!("m_f < m_s = {m_s} C"))?;
        rel(
            "m_s",
            m_s,
            m_s < a_f,
            format!("m_s < a_f = {a_f} C (the hysteresis loop must open)"),
        )?;
        rel(
            "m_f",
            m_f,
            m_f < a_s,
            format!("m_f < a_s = {a_s} C (the hysteresis loop must open)"),
        )?;
        let (s_s, s_f) = (self.get(P::DetwinStart), self.get(P::DetwinFinish));
        rel(
            "detwin_finish_stress",
            s_f,
            s_f > s_s,
            format!("detwin_finish_stress > detwin_start_stress = {s_s} Pa"),
        )?;
        Ok(())
    }

    /// Cross-section area, m^2.
    pub fn area(&self) -> f64 {
        WireConsts::new(self).area
    }

    /// Resistance of the wire at the reference temperature, stretched and fully martensitic, ohm.
    pub fn resistance(&self) -> f64 {
        WireConsts::new(self).r_m
    }

    /// [`WireParams::validate_at`] without a wire index.
    pub fn validate(&self) -> Result<()> {
        self.validate_at(None)
    }
}

impl Default for WireParams {
    fn default() -> Self {
        Self::table_a1()
    }
}

/// Quantities derived once per wire from its parameters, used in the hot loop.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WireConstsOf<R> {
    /// Cross-section A_0, m^2.
    pub area: R,
    /// Length L0, m.
    pub length: R,
    /// Surface S = pi d L0, m^2.
    pub surface: R,
    /// Heat capacity rho c V, J/K.
    pub heat_capacity: R,
    /// H / c, K (latent heat over specific heat).
    pub latent_over_c: R,
    /// rho V H, J (latent heat of the full transformation).
    pub latent_energy: R,
    /// h0, h2, ambient temperature.
    pub h0: R,
    /// h2.
    pub h2: R,
    /// T_0.
    pub ambient: R,
    /// a_A = pi/(A_f - A_s) and b_A = -a_A/C_A.
    pub a_a: R,
    /// b_A.
    pub b_a: R,
    /// a_M = pi/(M_s - M_f) and b_M = -a_M/C_M.
    pub a_m: R,
    /// b_M.
    pub b_m: R,
    /// A_s, M_f (band origins).
    pub a_s: R,
    /// M_f.
    pub m_f: R,
    /// E_A and E_M - E_A.
    pub e_a: R,
    /// E_M - E_A.
    pub de: R,
    /// eps_r.
    pub eps_r: R,
    /// Martensite resistance of the wire at the reference temperature and length L0, ohm.
    pub r_m: R,
    /// Austenite resistance at the reference temperature and length L0, ohm.
    pub r_a: R,
    /// alpha_M, alpha_A, reference temperature.
    pub alpha_m: R,
    /// alpha_A.
    pub alpha_a: R,
    /// Reference temperature of the resistivities.
    pub t_ref: R,
    /// 1 / sigma_lim.
    pub inv_bearing: R,
    /// TRIP coefficient.
    pub trip: R,
    /// Functional-fatigue coefficient.
    pub fatigue: R,
    /// 1 / (rho c V), 1/(J/K) (the hot loop multiplies instead of dividing).
    pub inv_heat_capacity: R,
    /// 1 / L0, 1/m.
    pub inv_length: R,
    /// A_0 / L0, m.
    pub area_over_length: R,
    /// Prescribed temperature rate, K/s: 0, unless the wire's temperature is prescribed for a
    /// call ([`WireConstsOf::held`]).
    pub ramp: R,
    /// Whether the heat loss is other than `(h0 + h2 T^2) S (T - T_0)` (the same for every wire
    /// of a bank: [`crate::physics::AirCooling::beyond_linear`]).
    pub beyond_linear: bool,
    /// Natural convection in place of `h0 + h2 T^2` (with `beyond_linear`).
    pub natural: bool,
    /// The constants of that loss.
    pub loss: WireLossOf<R>,
}

/// The constants of one wire as `f64` (one system).
pub(crate) type WireConsts = WireConstsOf<f64>;

impl<R: Real> WireConstsOf<R> {
    /// The cooling branch's band angle `psi = a_M (T - M_f) + b_M sigma`, rad (docs/model.md,
    /// Liang-Rogers): 0 at the band's martensite end, pi at its start.
    #[inline(always)] // inlined into each instruction set of crate::dispatch
    pub(crate) fn psi(&self, t: R, sigma: R) -> R {
        self.a_m * (t - self.m_f) + self.b_m * sigma
    }

    /// The heating branch's band angle `phi = a_A (T - A_s) + b_A sigma`, rad: 0 at the band's
    /// start, pi at its austenite end.
    #[inline(always)] // inlined into each instruction set of crate::dispatch
    pub(crate) fn phi(&self, t: R, sigma: R) -> R {
        self.a_a * (t - self.a_s) + self.b_a * sigma
    }

    /// The constants of one wire of each of `N` systems, one per lane.
    pub(crate) fn from_lanes<const N: usize>(c: [&WireConsts; N]) -> Self
    where
        R: LaneVec<N>,
    {
        WireConstsOf {
            area: R::from_fn(|l| c[l].area),
            length: R::from_fn(|l| c[l].length),
            surface: R::from_fn(|l| c[l].surface),
            heat_capacity: R::from_fn(|l| c[l].heat_capacity),
            latent_over_c: R::from_fn(|l| c[l].latent_over_c),
            latent_energy: R::from_fn(|l| c[l].latent_energy),
            h0: R::from_fn(|l| c[l].h0),
            h2: R::from_fn(|l| c[l].h2),
            ambient: R::from_fn(|l| c[l].ambient),
            a_a: R::from_fn(|l| c[l].a_a),
            b_a: R::from_fn(|l| c[l].b_a),
            a_m: R::from_fn(|l| c[l].a_m),
            b_m: R::from_fn(|l| c[l].b_m),
            a_s: R::from_fn(|l| c[l].a_s),
            m_f: R::from_fn(|l| c[l].m_f),
            e_a: R::from_fn(|l| c[l].e_a),
            de: R::from_fn(|l| c[l].de),
            eps_r: R::from_fn(|l| c[l].eps_r),
            r_m: R::from_fn(|l| c[l].r_m),
            r_a: R::from_fn(|l| c[l].r_a),
            alpha_m: R::from_fn(|l| c[l].alpha_m),
            alpha_a: R::from_fn(|l| c[l].alpha_a),
            t_ref: R::from_fn(|l| c[l].t_ref),
            inv_bearing: R::from_fn(|l| c[l].inv_bearing),
            trip: R::from_fn(|l| c[l].trip),
            fatigue: R::from_fn(|l| c[l].fatigue),
            inv_heat_capacity: R::from_fn(|l| c[l].inv_heat_capacity),
            inv_length: R::from_fn(|l| c[l].inv_length),
            area_over_length: R::from_fn(|l| c[l].area_over_length),
            ramp: R::from_fn(|l| c[l].ramp),
            beyond_linear: c[0].beyond_linear,
            natural: c[0].natural,
            loss: WireLossOf {
                diameter: R::from_fn(|l| c[l].loss.diameter),
                emissive_area: R::from_fn(|l| c[l].loss.emissive_area),
            },
        }
    }
}

impl WireConstsOf<f64> {
    /// Derive the constants of a validated parameter set.
    pub(crate) fn new(p: &WireParams) -> Self {
        use std::f64::consts::PI;
        let d = p.get(P::Diameter);
        let l0 = p.get(P::Length);
        let area = PI * d * d / 4.0;
        let volume = area * l0;
        let a_a = PI / (p.get(P::Af) - p.get(P::As));
        let a_m = PI / (p.get(P::Ms) - p.get(P::Mf));
        let r_m = p.get(P::ResPerLength) * l0;
        let heat_capacity = p.get(P::Density) * p.get(P::SpecificHeat) * volume;
        WireConsts {
            area,
            length: l0,
            surface: PI * d * l0,
            heat_capacity,
            latent_over_c: p.get(P::LatentHeat) / p.get(P::SpecificHeat),
            latent_energy: p.get(P::Density) * volume * p.get(P::LatentHeat),
            h0: p.get(P::H0),
            h2: p.get(P::H2),
            ambient: p.get(P::Ambient),
            a_a,
            b_a: -a_a / p.get(P::Ca),
            a_m,
            b_m: -a_m / p.get(P::Cm),
            a_s: p.get(P::As),
            m_f: p.get(P::Mf),
            e_a: p.get(P::Ea),
            de: p.get(P::Em) - p.get(P::Ea),
            eps_r: p.get(P::EpsR),
            r_m,
            r_a: r_m * p.get(P::RhoARatio),
            alpha_m: p.get(P::AlphaM),
            alpha_a: p.get(P::AlphaA),
            t_ref: p.get(P::RefTemp),
            inv_bearing: 1.0 / p.get(P::BearingStress),
            trip: p.get(P::TripCoefficient),
            fatigue: p.get(P::FatigueCoefficient),
            inv_heat_capacity: 1.0 / heat_capacity,
            inv_length: 1.0 / l0,
            area_over_length: area / l0,
            ramp: 0.0,
            beyond_linear: false,
            natural: false,
            loss: WireLossOf {
                diameter: d,
                emissive_area: 0.0,
            },
        }
    }

    /// These constants with the bank's surface loss of a bare wire: a constant convection
    /// replaces `h0` and `h2`, natural convection the whole `h0 + h2 T^2`, and an emissivity
    /// adds radiation.
    pub(crate) fn cooled(mut self, cooling: &AirCooling) -> Self {
        match cooling.convection {
            None => {}
            Some(Convection::Constant { h }) => {
                self.h0 = h;
                self.h2 = 0.0;
            }
            Some(Convection::Natural { .. }) => {
                self.natural = true;
            }
        }
        self.loss.emissive_area = cooling.emissivity * self.surface;
        self.beyond_linear = cooling.beyond_linear();
        self
    }

    /// The constants of this wire while its temperature is prescribed to change at `rate` K/s
    /// (a chamber holds it on a ramp): the heat balance no longer moves its temperature
    /// (`1/(rho c V)` taken as 0, so the net heating rate is the ramp) and neither does latent
    /// heat (`H/c` as 0). The kinetics, the stress coupling, the resistance, the Joule power and
    /// the latent-heat counter run unchanged; the caller books the heat the chamber supplies.
    pub(crate) fn held(&self, rate: f64) -> Self {
        WireConsts {
            inv_heat_capacity: 0.0,
            latent_over_c: 0.0,
            ramp: rate,
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate() {
        WireParams::table_a1().validate().unwrap();
        WireParams::flexinol_lt_006().validate().unwrap();
    }

    #[test]
    fn rejects_nan_and_order() {
        let e = WireParams::table_a1()
            .with(P::Diameter, f64::NAN)
            .validate()
            .unwrap_err();
        assert!(e.to_string().contains("diameter"), "{e}");
        let e = WireParams::table_a1()
            .with(P::As, 90.0)
            .validate()
            .unwrap_err();
        assert!(e.to_string().contains("a_s < a_f"), "{e}");
        let e = WireParams::table_a1()
            .with(P::Mf, 60.0)
            .validate()
            .unwrap_err();
        assert!(e.to_string().contains("m_f"), "{e}");
        let e = WireParams::table_a1()
            .with(P::Length, 0.0)
            .validate()
            .unwrap_err();
        assert!(e.to_string().contains("length"), "{e}");
    }
}
