//! `amm.Convection`: how the surface in air loses heat by convection (docs/physics.md,
//! "Convection in the bank").

use crate::errors::{param_error, CoreError};
use pyo3::prelude::*;
use sma_core::physics::convection::{
    radiation_coefficient, AirCooling, Convection as CoreConvection, Orientation, Surface,
};

/// How the surface in air loses heat by convection: ``Convection.constant(h)`` or
/// ``Convection.natural(orientation="horizontal", length=None)``.
///
/// Given to ``WireBank(..., convection=..., emissivity=...)`` it acts on the surface in contact
/// with air: the bare wires', or with a sheath the sheet's free surface (in place of the
/// sheath's ``outer_h``). Without it (``convection=None``) the bare wires keep their own
/// ``h0 + h2 T^2`` and a sheath its ``outer_h``.
///
/// Natural convection in still air at the wire's ``ambient_temperature``, with air properties at
/// the film temperature ``(T + T_0)/2``:
///
/// - a bare wire: a horizontal cylinder of the wire's diameter, Churchill and Chu (1975),
///   ``Nu = {0.60 + 0.387 Ra^(1/6) / [1 + (0.559/Pr)^(9/16)]^(8/27)}^2`` (``orientation`` must
///   be ``"horizontal"``, ``length`` None);
/// - a sheath, ``"vertical"``: Churchill and Chu's vertical plate (1975),
///   ``Nu = {0.825 + 0.387 Ra^(1/6) / [...]^(8/27)}^2`` on the height ``length`` (None: the
///   wire's length); ``"horizontal"``: the mean of the faces looking up (Lloyd and Moran) and down
///   (Incropera et al. eq. 9.32) on ``length`` = area over perimeter (None: taken from
///   ``Sheath.ecoflex_00_30``'s width and the wire's length).
#[pyclass(module = "amm._core", name = "Convection", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub struct PyConvection {
    /// The law.
    pub inner: CoreConvection,
}

/// The bank's cooling: `convection` on the bare wires, or on the sheet of `sheath`, whose preset
/// gives a horizontal sheet its area over perimeter (`length` is the wires' length).
pub fn cooling(
    convection: Option<CoreConvection>,
    emissivity: f64,
    sheath: Option<&crate::sheath::PySheath>,
    length: f64,
) -> AirCooling {
    let convection = match (convection, sheath.and_then(|s| s.preset)) {
        (
            Some(CoreConvection::Natural {
                orientation: Orientation::Horizontal,
                length: None,
            }),
            Some((_, width, _)),
        ) => Some(CoreConvection::Natural {
            orientation: Orientation::Horizontal,
            length: Some(length * width / (2.0 * (length + width))),
        }),
        (c, _) => c,
    };
    AirCooling {
        convection,
        emissivity,
    }
}

fn orientation_name(o: Orientation) -> &'static str {
    match o {
        Orientation::Horizontal => "horizontal",
        Orientation::Vertical => "vertical",
    }
}

#[pymethods]
impl PyConvection {
    /// A constant coefficient ``h`` (W/(m^2 K), finite and >= 0).
    #[staticmethod]
    fn constant(h: f64) -> PyResult<Self> {
        let inner = CoreConvection::Constant { h };
        AirCooling {
            convection: Some(inner),
            emissivity: 0.0,
        }
        .validate(false)
        .map_err(CoreError)?;
        Ok(PyConvection { inner })
    }

    /// Natural convection in still air (see the class): ``orientation`` ``"horizontal"`` or
    /// ``"vertical"``; ``length`` a sheet's characteristic length, m (None: see the class).
    #[staticmethod]
    #[pyo3(signature = (orientation="horizontal", length=None))]
    fn natural(orientation: &str, length: Option<f64>) -> PyResult<Self> {
        let orientation = match orientation {
            "horizontal" => Orientation::Horizontal,
            "vertical" => Orientation::Vertical,
            other => {
                return Err(param_error(
                    "orientation",
                    other.to_string(),
                    "'horizontal' or 'vertical'",
                ))
            }
        };
        if let Some(l) = length {
            if !(l.is_finite() && l > 0.0) {
                return Err(param_error("length", l, "a finite value > 0 m, or None"));
            }
        }
        Ok(PyConvection {
            inner: CoreConvection::Natural {
                orientation,
                length,
            },
        })
    }

    /// ``"constant"`` or ``"natural"``.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            CoreConvection::Constant { .. } => "constant",
            CoreConvection::Natural { .. } => "natural",
        }
    }
    /// The constant coefficient, W/(m^2 K) (None for natural convection).
    #[getter]
    fn h(&self) -> Option<f64> {
        match self.inner {
            CoreConvection::Constant { h } => Some(h),
            CoreConvection::Natural { .. } => None,
        }
    }
    /// ``"horizontal"`` or ``"vertical"`` (None for a constant coefficient).
    #[getter]
    fn orientation(&self) -> Option<&'static str> {
        match self.inner {
            CoreConvection::Constant { .. } => None,
            CoreConvection::Natural { orientation, .. } => Some(orientation_name(orientation)),
        }
    }
    /// A sheet's characteristic length, m (None: from the geometry).
    #[getter]
    fn length(&self) -> Option<f64> {
        match self.inner {
            CoreConvection::Constant { .. } => None,
            CoreConvection::Natural { length, .. } => length,
        }
    }

    /// The coefficient, W/(m^2 K), of a surface at ``surface_temperature`` in still air at
    /// ``ambient_temperature`` (C), convection plus the linearised radiation
    /// ``emissivity sigma_SB (T^4 - T_0^4)/(T - T_0)``. ``diameter`` (m): a horizontal wire's;
    /// otherwise ``length`` (m): a sheet's (or the constructor's ``length``).
    #[pyo3(signature = (surface_temperature, ambient_temperature=25.0, *, diameter=None, length=None, emissivity=0.0))]
    fn coefficient(
        &self,
        surface_temperature: f64,
        ambient_temperature: f64,
        diameter: Option<f64>,
        length: Option<f64>,
        emissivity: f64,
    ) -> PyResult<f64> {
        for (name, v) in [
            ("surface_temperature", surface_temperature),
            ("ambient_temperature", ambient_temperature),
        ] {
            if !(v.is_finite() && v > sma_core::bank::ABSOLUTE_ZERO) {
                return Err(param_error(name, v, "a finite temperature above -273.15 C"));
            }
        }
        let (ts, ta) = (surface_temperature, ambient_temperature);
        let convection = match (self.inner, diameter) {
            (
                CoreConvection::Natural {
                    orientation,
                    length: own,
                },
                None,
            ) => {
                let l = length.or(own).ok_or_else(|| {
                    param_error(
                        "length",
                        "None",
                        "a wire's diameter= or a sheet's length= (m) for natural convection",
                    )
                })?;
                CoreConvection::Natural {
                    orientation,
                    length: Some(l),
                }
            }
            (c, _) => c,
        };
        let cooling = AirCooling {
            convection: Some(convection),
            emissivity,
        };
        cooling.validate(diameter.is_none()).map_err(CoreError)?;
        match (convection, diameter) {
            (CoreConvection::Natural { .. }, Some(d)) => {
                let h = Surface::HorizontalCylinder { diameter: d }
                    .validated()
                    .map_err(CoreError)?
                    .coefficient(ts, ta);
                Ok(h + radiation_coefficient(emissivity, ts, ta))
            }
            (CoreConvection::Natural { .. }, None) => {
                Ok(cooling.sheet_coefficient(0.0, 0.0, ts, ta))
            }
            (CoreConvection::Constant { h }, _) => {
                Ok(h + radiation_coefficient(emissivity, ts, ta))
            }
        }
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, pyo3::types::PyTuple>)> {
        let cls = py.get_type::<PyConvection>();
        match self.inner {
            CoreConvection::Constant { h } => Ok((
                cls.getattr("constant")?,
                pyo3::types::PyTuple::new(py, [h])?,
            )),
            CoreConvection::Natural {
                orientation,
                length,
            } => Ok((
                cls.getattr("natural")?,
                (orientation_name(orientation), length).into_pyobject(py)?,
            )),
        }
    }

    fn __repr__(&self) -> String {
        match self.inner {
            CoreConvection::Constant { h } => format!("Convection.constant({h})"),
            CoreConvection::Natural {
                orientation,
                length,
            } => {
                let l = length.map_or("None".to_string(), |l| l.to_string());
                format!(
                    "Convection.natural(orientation='{}', length={l})",
                    orientation_name(orientation)
                )
            }
        }
    }
}
