//! Heat loss of a surface in still air (docs/physics.md, "Convection"): a constant coefficient,
//! or natural convection of a horizontal cylinder (Churchill and Chu 1975b) for the bare wire,
//! of a vertical plate (Churchill and Chu 1975a) or a horizontal plate (Incropera et al., eq.
//! 9.30-9.32) for the sheet's faces, with air properties at the film temperature; optional
//! grey-body radiation to surroundings at the ambient temperature.
//!
//! Air at 1 atm: viscosity and conductivity from Sutherland's law with White's constants
//! (F. M. White, Viscous Fluid Flow, 3rd ed., Table 1-2: `mu_0 = 1.716e-5 Pa s`, `S = 110.4 K`;
//! `k_0 = 0.0241 W/(m K)`, `S = 194 K`, both at 273.15 K), ideal-gas density, `beta = 1/T`, and
//! `c_p` from a cubic fit to Incropera and DeWitt's Table A.4 (200-1000 K every 50 K, within
//! 0.81 J/(kg K) of every row). Within 2 % of that table at 300-350 K, 2.5 % at 400 K and 3 % at 500 K
//! (tested); outside 200-1000 K the film temperature is held at the nearest end of that range.
//!
//! The cylinder's coefficient is evaluated inside every right-hand side of the wire's heat
//! balance, on `f64` and on the lane types alike (the same IEEE operations, so a lane gives the
//! bits of a system alone), and cheaply: no libm, one square root (Sutherland's `T^(3/2)`) and three
//! divisions. `Ra^(1/6)` is a polynomial guess after an exact scaling by powers of two and one
//! Halley step; the Prandtl factor `1/[1 + (c/Pr)^(9/16)]^(8/27)` is a degree-5 polynomial in
//! `Pr` over the range air's `Pr` takes (0.68-0.75), within 1e-11 of the closed form (tested).

use crate::error::{Result, SmaError};
use crate::num::Real;

/// Standard gravity, m/s^2.
pub const GRAVITY: f64 = 9.806_65;
/// Stefan-Boltzmann constant, W/(m^2 K^4) (CODATA 2018, exact in SI).
pub const STEFAN_BOLTZMANN: f64 = 5.670_374_419e-8;
/// 0 C in kelvin.
pub const KELVIN: f64 = 273.15;
const GAS_CONSTANT_AIR: f64 = 287.05;
const PRESSURE: f64 = 101_325.0;
/// Film temperatures (K) the air properties are held within.
pub const FILM_RANGE: (f64, f64) = (200.0, 1000.0);
/// Rayleigh numbers are held within these: `Ra^(1/6)` has no finite slope at 0 (a surface at
/// ambient), and below 1e-30 its share of `Nu` is under 1e-5 of the constant term (a temperature
/// difference of that order loses no heat); above 1e30 lies no surface of this model.
const RA_RANGE: (f64, f64) = (1e-30, 1e30);

/// `z^(1/6)` for `1 <= z <= 2`: Chebyshev least squares of degree 5 in `u = 2 (z - 1.5)`
/// (ascending powers; relative error 1.2e-6, the start of one Halley step).
const SIXTH_ROOT_FIT: [f64; 6] = [
    1.069_912_209_938_445,
    0.059_440_599_664_580_73,
    -0.008_238_072_576_905_071,
    0.001_673_996_502_071_609_2,
    -0.000_442_088_645_682_553,
    0.000_116_281_412_119_991,
];

/// `c_p` of air, J/(kg K): least-squares cubic in `x = (T - 600 K)/400 K` through Incropera and
/// DeWitt's Table A.4 at 200, 250, ..., 1000 K (ascending powers).
const CP_FIT: [f64; 4] = [
    1050.913312693499,
    90.28930168558662,
    22.976264189887132,
    -23.865153078775535,
];

/// Range of `Pr` the Prandtl factors are fitted over (air at 200-1000 K takes 0.685-0.747).
const PR_RANGE: (f64, f64) = (0.68, 0.75);
/// `1/[1 + (0.559/Pr)^(9/16)]^(8/27)` (the cylinder's), Chebyshev least squares of degree 5 in
/// `u = (Pr - 0.715)/0.035`, ascending powers.
const CYLINDER_PR: [f64; 6] = [
    0.830_626_348_294_474_8,
    0.003_154_152_574_391_755_4,
    -9.442_377_486_047_399e-5,
    3.296_633_222_202_583e-6,
    -1.248_535_829_952_291_2e-7,
    4.954_596_357_637_24e-9,
];
/// The same for `0.492/Pr` (the vertical plate's).
const PLATE_PR: [f64; 6] = [
    0.838_734_501_685_200_7,
    0.003_063_029_628_748_260_6,
    -9.266_980_130_257_847e-5,
    3.257_142_788_889_460_7e-6,
    -1.239_350_068_926_697_9e-7,
    4.935_023_697_229_019e-9,
];

/// `sqrt(x)` lane by lane (one `sqrtsd`/`vsqrtpd` instruction, correctly rounded: no libm).
#[inline(always)]
pub(crate) fn sqrt<R: Real>(x: R) -> R {
    R::from_fn(|l| x.lane(l).sqrt())
}

/// `x^(1/6)` for `x` held within [`RA_RANGE`]: `x 2^128` scaled into [1, 2) by powers of two
/// (exact), the polynomial [`SIXTH_ROOT_FIT`] there times the scaling's root, then one Halley
/// step on `y^6 = x` (cubic convergence: from 1.2e-6 to rounding). Within 4 eps of
/// `x.sqrt().cbrt()` over the whole range (tested).
#[inline(always)]
pub(crate) fn sixth_root<R: Real>(x: R) -> R {
    let s = R::splat;
    let x = x.max(s(RA_RANGE.0)).min(s(RA_RANGE.1));
    let mut z = x * s(2f64.powi(128));
    let mut g = s(2f64.powf(-128.0 / 6.0));
    for k in [128, 64, 32, 16, 8, 4, 2, 1] {
        let big = z.ge(s(2f64.powi(k)));
        z = R::select(big, z * s(2f64.powi(-k)), z);
        g = R::select(big, g * s(2f64.powf(f64::from(k) / 6.0)), g);
    }
    let y = g * poly((z - s(1.5)) * s(2.0), &SIXTH_ROOT_FIT);
    let y2 = y * y;
    let y6 = y2 * y2 * y2;
    y * (s(5.0) * y6 + s(7.0) * x) / (s(7.0) * y6 + s(5.0) * x)
}

#[inline(always)]
fn poly<R: Real>(x: R, c: &[f64]) -> R {
    let mut p = R::splat(c[c.len() - 1]);
    for &k in c[..c.len() - 1].iter().rev() {
        p = p * x + R::splat(k);
    }
    p
}

/// Churchill and Chu's Prandtl factor from its fit (Pr held within [`PR_RANGE`]).
#[inline(always)]
fn prandtl_factor<R: Real>(pr: R, fit: &[f64; 6]) -> R {
    let (lo, hi) = PR_RANGE;
    let u = (pr.max(R::splat(lo)).min(R::splat(hi)) - R::splat(0.5 * (lo + hi)))
        * R::splat(2.0 / (hi - lo));
    poly(u, fit)
}

/// Properties of air at one temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air {
    /// Temperature, K.
    pub temperature: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Dynamic viscosity, Pa s.
    pub viscosity: f64,
    /// Thermal conductivity, W/(m K).
    pub conductivity: f64,
    /// Specific heat at constant pressure, J/(kg K).
    pub specific_heat: f64,
}

/// Sutherland's constants (White, Table 1-2): `mu = MU_0 r^(3/2) (T_0 + S_MU)/(T + S_MU)`,
/// the same for `k`, `r = T/T_0`, `T_0 = 273.15 K`.
const MU_0: f64 = 1.716e-5;
const S_MU: f64 = 110.4;
const K_0: f64 = 0.0241;
const S_K: f64 = 194.0;

/// The film's temperature terms, with one division for the three reciprocals.
#[derive(Clone, Copy)]
struct Film<R> {
    tk: R,
    /// `T + S_mu`, `T + S_k`.
    u: R,
    v: R,
    inv_t: R,
    inv_u: R,
    inv_v: R,
    /// `(T/T_0)^(3/2)`.
    r15: R,
    cp: R,
}

impl<R: Real> Film<R> {
    #[inline(always)]
    fn at(t: R) -> Self {
        let s = R::splat;
        let tk = (t + s(KELVIN)).max(s(FILM_RANGE.0)).min(s(FILM_RANGE.1));
        let (u, v) = (tk + s(S_MU), tk + s(S_K));
        let q = s(1.0) / (tk * u * v);
        let r = tk * s(1.0 / KELVIN);
        Film {
            tk,
            u,
            v,
            inv_t: q * u * v,
            inv_u: q * tk * v,
            inv_v: q * tk * u,
            r15: r * sqrt(r),
            cp: poly((tk - s(600.0)) * s(1.0 / 400.0), &CP_FIT),
        }
    }

    #[inline(always)]
    fn conductivity(&self) -> R {
        R::splat(K_0 * (KELVIN + S_K)) * self.r15 * self.inv_v
    }

    /// `mu c_p / k`.
    #[inline(always)]
    fn prandtl(&self) -> R {
        let c = MU_0 * (KELVIN + S_MU) / (K_0 * (KELVIN + S_K));
        R::splat(c) * self.cp * self.v * self.inv_u
    }

    /// `g |dT| l^3 rho^2 c_p / (T mu k)` with `rho = p/(R_air T)`: all of it but `|dT| l^3 c_p`
    /// is `const (T + S_mu)(T + S_k) / T^6`.
    #[inline(always)]
    fn rayleigh(&self, delta_t: R, l: R) -> R {
        let c = GRAVITY * (PRESSURE / GAS_CONSTANT_AIR).powi(2) * KELVIN.powi(3)
            / (MU_0 * (KELVIN + S_MU) * K_0 * (KELVIN + S_K));
        let dt = delta_t.max(R::splat(0.0) - delta_t);
        let i2 = self.inv_t * self.inv_t;
        let i6 = i2 * i2 * i2;
        R::splat(c) * dt * l * l * l * self.cp * self.u * self.v * i6
    }
}

impl Air {
    /// Air at 1 atm and `t` degrees Celsius (held within 200-1000 K, see the module docs).
    pub fn at_celsius(t: f64) -> Air {
        let f = Film::at(t);
        Air {
            temperature: f.tk,
            density: PRESSURE / GAS_CONSTANT_AIR * f.inv_t,
            viscosity: MU_0 * (KELVIN + S_MU) * f.r15 * f.inv_u,
            conductivity: f.conductivity(),
            specific_heat: f.cp,
        }
    }

    fn film(&self) -> Film<f64> {
        Film::at(self.temperature - KELVIN)
    }

    /// Kinematic viscosity, m^2/s.
    pub fn kinematic_viscosity(&self) -> f64 {
        self.viscosity / self.density
    }

    /// Thermal diffusivity, m^2/s.
    pub fn diffusivity(&self) -> f64 {
        self.conductivity / (self.density * self.specific_heat)
    }

    /// Prandtl number.
    pub fn prandtl(&self) -> f64 {
        self.film().prandtl()
    }

    /// Rayleigh number `g beta |dT| L^3 / (nu alpha)` over a length `l` (m), `beta = 1/T`.
    pub fn rayleigh(&self, delta_t: f64, l: f64) -> f64 {
        self.film().rayleigh(delta_t, l)
    }
}

/// Nusselt number of a horizontal cylinder in free convection, Churchill and Chu (1975b, eq.
/// 4): `Nu = {0.60 + 0.387 Ra^(1/6) / [1 + (0.559/Pr)^(9/16)]^(8/27)}^2`, for
/// `1e-5 <= Ra <= 1e12` (the Rayleigh number on the diameter).
#[inline(always)]
pub(crate) fn cylinder_nusselt<R: Real>(ra: R, pr: R) -> R {
    let s = R::splat;
    let n = s(0.60) + s(0.387) * sixth_root(ra) * prandtl_factor(pr, &CYLINDER_PR);
    n * n
}

/// Nusselt number of a vertical plate in free convection, Churchill and Chu (1975a, eq. 6):
/// `Nu = {0.825 + 0.387 Ra^(1/6) / [1 + (0.492/Pr)^(9/16)]^(8/27)}^2`, all `Ra` (the Rayleigh
/// number on the height).
#[inline(always)]
pub(crate) fn vertical_plate_nusselt<R: Real>(ra: R, pr: R) -> R {
    let s = R::splat;
    let n = s(0.825) + s(0.387) * sixth_root(ra) * prandtl_factor(pr, &PLATE_PR);
    n * n
}

/// Coefficient (W/(m^2 K)) of a horizontal cylinder of diameter `diameter` (m) at `t_surface`
/// in air at `t_ambient` (C): the bare wire's natural convection, evaluated in every
/// right-hand side.
#[inline(always)]
pub(crate) fn cylinder_coefficient<R: Real>(t_surface: R, t_ambient: R, diameter: R) -> R {
    let film = Film::at(R::splat(0.5) * (t_surface + t_ambient));
    let ra = film.rayleigh(t_surface - t_ambient, diameter);
    cylinder_nusselt(ra, film.prandtl()) * film.conductivity() / diameter
}

/// Which face of a flat plate, and how it hangs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlateOrientation {
    /// Vertical plate; the length is its height.
    Vertical,
    /// Horizontal plate, the face looking up; the length is area over perimeter.
    FacingUp,
    /// Horizontal plate, the face looking down; the length is area over perimeter.
    FacingDown,
}

/// A surface with its geometry, for the coefficient of natural convection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// A horizontal cylinder (the bare wire) of this diameter, m.
    HorizontalCylinder {
        /// Diameter, m.
        diameter: f64,
    },
    /// One face of a flat plate.
    Plate {
        /// Characteristic length, m: the height of a vertical plate, area/perimeter of a
        /// horizontal one.
        length: f64,
        /// Orientation.
        orientation: PlateOrientation,
    },
}

impl Surface {
    /// Validated: diameter or length a finite value `> 0`.
    pub fn validated(self) -> Result<Self> {
        let (name, v) = match self {
            Surface::HorizontalCylinder { diameter } => ("diameter", diameter),
            Surface::Plate { length, .. } => ("length", length),
        };
        if v.is_finite() && v > 0.0 {
            Ok(self)
        } else {
            Err(SmaError::arg(name, v, "a finite value > 0 m"))
        }
    }

    /// Coefficient of natural convection, W/(m^2 K), of the surface at `t_surface` in still
    /// air at `t_ambient` (C).
    pub fn coefficient(&self, t_surface: f64, t_ambient: f64) -> f64 {
        match *self {
            Surface::HorizontalCylinder { diameter } => {
                cylinder_coefficient(t_surface, t_ambient, diameter)
            }
            Surface::Plate {
                length,
                orientation,
            } => {
                let air = Air::at_celsius(0.5 * (t_surface + t_ambient));
                let ra = air.rayleigh(t_surface - t_ambient, length);
                // A cold face looking up behaves as a hot face looking down, and vice versa.
                let hot = t_surface >= t_ambient;
                let nu = match (orientation, hot) {
                    (PlateOrientation::Vertical, _) => vertical_plate_nusselt(ra, air.prandtl()),
                    (PlateOrientation::FacingUp, true) | (PlateOrientation::FacingDown, false) => {
                        // Incropera et al. eq. 9.30-9.31 (Lloyd and Moran 1974): 0.54 Ra^(1/4)
                        // up to 1e7, 0.15 Ra^(1/3) above (30.4 and 32.3 at 1e7); extrapolated
                        // below 1e4.
                        if ra <= 1e7 {
                            0.54 * ra.sqrt().sqrt()
                        } else {
                            0.15 * ra.cbrt()
                        }
                    }
                    // Incropera et al. eq. 9.32 (Radziemska and Lewandowski 2001), 1e4-1e9.
                    _ => 0.52 * ra.powf(0.2),
                };
                nu * air.conductivity / length
            }
        }
    }
}

/// Linearised grey-body radiation coefficient `eps sigma_SB (T^4 - T0^4) / (T - T0)`,
/// W/(m^2 K) (temperatures in C; at `T = T0`, its limit `4 eps sigma_SB T^3`).
pub fn radiation_coefficient(emissivity: f64, t_surface: f64, t_ambient: f64) -> f64 {
    radiation_of(emissivity, t_surface, t_ambient)
}

#[inline(always)]
pub(crate) fn radiation_of<R: Real>(emissivity_sigma: R, t_surface: R, t_ambient: R) -> R {
    let (a, b) = (t_surface + R::splat(KELVIN), t_ambient + R::splat(KELVIN));
    let e = emissivity_sigma * R::splat(STEFAN_BOLTZMANN);
    e * (a * a + b * b) * (a + b)
}

/// How the wire's surface is oriented, or the sheet's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orientation {
    /// A horizontal wire (Churchill and Chu's cylinder); a horizontal sheet (both faces: the
    /// mean of the face looking up and the face looking down).
    Horizontal,
    /// A vertical sheet (Churchill and Chu's plate; not for a bare wire, whose correlation is
    /// for horizontal cylinders).
    Vertical,
}

/// How the surface in air loses heat by convection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Convection {
    /// A constant coefficient, W/(m^2 K).
    Constant {
        /// Coefficient, W/(m^2 K).
        h: f64,
    },
    /// Natural convection in still air at the wire's ambient temperature.
    Natural {
        /// Orientation of the wire or the sheet.
        orientation: Orientation,
        /// A plate's characteristic length, m (the sheet only): `None` takes the wire's length
        /// for a vertical sheet (its height along the wires); a horizontal sheet needs it
        /// (area over perimeter).
        length: Option<f64>,
    },
}

/// How the surface in contact with air loses heat: the bare wire's, or with a sheath the
/// sheet's free surface (docs/physics.md, "Convection in the bank").
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AirCooling {
    /// Convection (`None`: the wires' own `h0 + h2 T^2`, or the sheath's `outer_h`).
    pub convection: Option<Convection>,
    /// Grey-body emissivity of that surface in [0, 1], radiating to surroundings at the
    /// ambient temperature (0: no radiation).
    pub emissivity: f64,
}

impl AirCooling {
    /// Check the values; `sheathed` says whether the surface is a sheath's (plate
    /// correlations) or the bare wire's (the horizontal cylinder).
    pub fn validate(&self, sheathed: bool) -> Result<()> {
        let e = self.emissivity;
        if !(e.is_finite() && (0.0..=1.0).contains(&e)) {
            return Err(SmaError::arg("emissivity", e, "a value in [0, 1]"));
        }
        match self.convection {
            None => Ok(()),
            Some(Convection::Constant { h }) => {
                if h.is_finite() && h >= 0.0 {
                    Ok(())
                } else {
                    Err(SmaError::arg(
                        "convection.h",
                        h,
                        "a finite value >= 0 W/(m^2 K)",
                    ))
                }
            }
            Some(Convection::Natural {
                orientation,
                length,
            }) => {
                if let Some(l) = length {
                    if !(l.is_finite() && l > 0.0) {
                        return Err(SmaError::arg(
                            "convection.length",
                            l,
                            "a finite value > 0 m, or None",
                        ));
                    }
                    if !sheathed {
                        return Err(SmaError::arg(
                            "convection.length",
                            l,
                            "None for a bare wire (its diameter is the length)",
                        ));
                    }
                }
                match (orientation, sheathed, length) {
                    (Orientation::Vertical, false, _) => Err(SmaError::arg(
                        "convection.orientation",
                        "vertical",
                        "'horizontal' for a bare wire (Churchill and Chu's cylinder; a vertical \
                         thin wire is not covered)",
                    )),
                    (Orientation::Horizontal, true, None) => Err(SmaError::arg(
                        "convection.length",
                        "None",
                        "the horizontal sheet's area over perimeter, m (given by \
                         Sheath.ecoflex_00_30)",
                    )),
                    _ => Ok(()),
                }
            }
        }
    }

    /// Whether a bare wire's heat loss is other than `(h0 + h2 T^2) S (T - T_0)`.
    pub fn beyond_linear(&self) -> bool {
        matches!(self.convection, Some(Convection::Natural { .. })) || self.emissivity > 0.0
    }

    /// The coefficient (convection and radiation, W/(m^2 K)) of a sheath's free surface at
    /// `t_surface` in air at `t_ambient` (C): `outer_h` without a convection law; `length` is
    /// the wire's, for a vertical sheet without its own.
    pub fn sheet_coefficient(
        &self,
        outer_h: f64,
        length: f64,
        t_surface: f64,
        t_ambient: f64,
    ) -> f64 {
        let h = match self.convection {
            None => outer_h,
            Some(Convection::Constant { h }) => h,
            Some(Convection::Natural {
                orientation: Orientation::Vertical,
                length: l,
            }) => Surface::Plate {
                length: l.unwrap_or(length),
                orientation: PlateOrientation::Vertical,
            }
            .coefficient(t_surface, t_ambient),
            Some(Convection::Natural {
                orientation: Orientation::Horizontal,
                length: l,
            }) => {
                let l = l.unwrap_or(length);
                let face = |orientation| {
                    Surface::Plate {
                        length: l,
                        orientation,
                    }
                    .coefficient(t_surface, t_ambient)
                };
                0.5 * (face(PlateOrientation::FacingUp) + face(PlateOrientation::FacingDown))
            }
        };
        if self.emissivity > 0.0 {
            h + radiation_coefficient(self.emissivity, t_surface, t_ambient)
        } else {
            h
        }
    }
}

/// Per-wire constants of a bare wire's heat loss beyond `h0 + h2 T^2` (see
/// [`AirCooling::beyond_linear`]).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WireLossOf<R> {
    /// Diameter, m (natural convection's length).
    pub diameter: R,
    /// `eps S`, m^2 (radiation, times `sigma_SB` in [`radiation_of`]).
    pub emissive_area: R,
}

/// Heat loss of a bare wire, W, at `t` (C) beyond the linear law: natural convection of the
/// horizontal cylinder (or `h0 + h2 T^2` when `natural` is false) and grey-body radiation.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn wire_loss<R: Real>(
    natural: bool,
    loss: &WireLossOf<R>,
    h0: R,
    h2: R,
    surface: R,
    t: R,
    ambient: R,
) -> R {
    let h = if natural {
        cylinder_coefficient(t, ambient, loss.diameter)
    } else {
        h0 + h2 * t * t
    };
    let rad = radiation_of(loss.emissive_area, t, ambient);
    (h * surface + rad) * (t - ambient)
}

/// A bound on `|d loss/d T|`, W/K, for the stability limit of fixed steps: `2 h S` for the
/// convection (the Nusselt number's elasticity in the temperature difference is at most 1/3 for
/// the cylinder and the film properties' below 2/3 over 200-1000 K; for `h0 + h2 T^2` the exact
/// slope) plus the radiation's `4 eps sigma_SB S T^3`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn wire_loss_slope<R: Real>(
    natural: bool,
    loss: &WireLossOf<R>,
    h0: R,
    h2: R,
    surface: R,
    t: R,
    ambient: R,
) -> R {
    let s = R::splat;
    let conv = if natural {
        s(2.0) * cylinder_coefficient(t, ambient, loss.diameter)
    } else {
        let c = h0 + h2 * t * t + s(2.0) * h2 * t * (t - ambient);
        c.max(s(0.0) - c)
    };
    let tk = t + s(KELVIN);
    conv * surface + s(4.0 * STEFAN_BOLTZMANN) * loss.emissive_area * tk * tk * tk
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::Lanes;

    #[test]
    fn sixth_root_to_a_few_ulp() {
        let mut x = RA_RANGE.0;
        while x < RA_RANGE.1 {
            let samples = [x, x * 1.000_000_001, 2f64.powi((x.log2().ceil()) as i32)];
            for x in samples.into_iter().filter(|&x| x <= RA_RANGE.1) {
                // powf(x, 1.0/6.0) is off by ln(x) times the rounding of 1/6 (6e-16 at 1e-28).
                let (got, want) = (sixth_root(x), x.sqrt().cbrt());
                let rel = (got - want).abs() / want;
                assert!(
                    rel <= 4.0 * f64::EPSILON,
                    "{x:e}: {got:e} vs {want:e} ({rel:e})"
                );
            }
            x *= 1.37;
        }
        assert_eq!(sixth_root(0.0), sixth_root(RA_RANGE.0));
    }

    #[test]
    fn prandtl_factors_match_the_closed_form() {
        let mut pr = PR_RANGE.0;
        while pr <= PR_RANGE.1 {
            for (c, fit) in [(0.559, &CYLINDER_PR), (0.492, &PLATE_PR)] {
                let want = 1.0 / (1.0 + (c / pr).powf(9.0 / 16.0)).powf(8.0 / 27.0);
                let got = prandtl_factor(pr, fit);
                assert!((got - want).abs() <= 1e-11 * want, "{pr}: {got} vs {want}");
            }
            pr += 1e-4;
        }
    }

    #[test]
    fn lanes_compute_what_each_wire_computes_alone() {
        let t = [25.0, 60.0, 250.0, -40.0];
        let d = [0.15e-3, 0.025e-3, 0.25e-3, 0.1e-3];
        let lanes = cylinder_coefficient(
            Lanes::<4>::from_fn(|l| t[l]),
            Lanes::<4>::splat(25.0),
            Lanes::<4>::from_fn(|l| d[l]),
        );
        for l in 0..4 {
            assert_eq!(lanes.lane(l), cylinder_coefficient(t[l], 25.0, d[l]));
        }
    }
}
