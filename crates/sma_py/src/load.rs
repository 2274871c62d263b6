//! `amm.Load`: what a chain of SDSs pulls against.

use crate::conv::f64_array;
use crate::errors::CoreError;
use pyo3::prelude::*;
use sma_core::{Joint, Load as CoreLoad};

/// A load law for a chain (tension in N against contraction in m). Build with the static
/// constructors: ``constant``, ``bias_spring``, ``linear_spring``, ``tabulated``, ``blocked``,
/// ``prescribed``, ``joint``.
#[pyclass(module = "amm._core", name = "Load", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyLoad {
    pub inner: CoreLoad,
}

/// What pickling keeps of a load: its kind and two lists of numbers.
type LoadState = (&'static str, Vec<f64>, Vec<f64>);

fn checked(l: CoreLoad) -> PyResult<PyLoad> {
    l.validate().map_err(CoreError)?;
    Ok(PyLoad { inner: l })
}

fn vec1(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (v, shape) = f64_array(py, obj, name)?;
    if shape.len() != 1 {
        return Err(crate::errors::param_error(
            name,
            format!("shape {shape:?}"),
            "a 1-D sequence",
        ));
    }
    Ok(v)
}

#[pymethods]
impl PyLoad {
    /// Dead weight: constant tension ``force`` (N, >= 0).
    #[staticmethod]
    fn constant(force: f64) -> PyResult<Self> {
        checked(CoreLoad::Constant { force })
    }
    /// Bias spring: ``F = preload + stiffness * X``.
    #[staticmethod]
    #[pyo3(signature = (stiffness, preload=0.0))]
    fn bias_spring(stiffness: f64, preload: f64) -> PyResult<Self> {
        checked(CoreLoad::Spring { stiffness, preload })
    }
    /// Linear load ``F = force_at_zero + stiffness * X`` (the same law as a bias spring).
    #[staticmethod]
    #[pyo3(signature = (stiffness, force_at_zero=0.0))]
    fn linear_spring(stiffness: f64, force_at_zero: f64) -> PyResult<Self> {
        checked(CoreLoad::Spring {
            stiffness,
            preload: force_at_zero,
        })
    }
    /// Nonlinear ``F(X)`` through the points, linear between them, extended with the end slopes.
    #[staticmethod]
    fn tabulated(py: Python<'_>, x: &Bound<'_, PyAny>, force: &Bound<'_, PyAny>) -> PyResult<Self> {
        checked(CoreLoad::Tabulated {
            x: vec1(py, x, "x")?,
            force: vec1(py, force, "force")?,
        })
    }
    /// Isometric: the chain's ends are held where they start.
    #[staticmethod]
    fn blocked() -> Self {
        PyLoad {
            inner: CoreLoad::Blocked,
        }
    }
    /// The chain's contraction follows ``X(t)`` (its rate is imposed; constant outside the table).
    #[staticmethod]
    fn prescribed(py: Python<'_>, t: &Bound<'_, PyAny>, x: &Bound<'_, PyAny>) -> PyResult<Self> {
        checked(CoreLoad::Prescribed {
            t: vec1(py, t, "t")?,
            x: vec1(py, x, "x")?,
        })
    }
    /// Two antagonistic chains on a joint (chain 0 dorsiflexes, chain 1 plantarflexes).
    #[staticmethod]
    #[pyo3(signature = (*, moment_arm, inertia, damping, tendon_stiffness, tendon_preload=0.5, gravity_torque=0.0, load_torque=0.0, load_torque_slope=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn joint(
        moment_arm: f64,
        inertia: f64,
        damping: f64,
        tendon_stiffness: f64,
        tendon_preload: f64,
        gravity_torque: f64,
        load_torque: f64,
        load_torque_slope: f64,
    ) -> PyResult<Self> {
        checked(CoreLoad::Joint(Joint {
            moment_arm,
            inertia,
            damping,
            tendon_stiffness,
            tendon_preload,
            gravity_torque,
            load_torque,
            load_torque_slope,
        }))
    }
    /// Name of the law.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            CoreLoad::Constant { .. } => "constant",
            CoreLoad::Spring { .. } => "spring",
            CoreLoad::Tabulated { .. } => "tabulated",
            CoreLoad::Blocked => "blocked",
            CoreLoad::Prescribed { .. } => "prescribed",
            CoreLoad::Joint(_) => "joint",
        }
    }
    /// Chains per system this load needs.
    #[getter]
    fn chains(&self) -> usize {
        self.inner.chains()
    }
    fn __repr__(&self) -> String {
        format!("Load.{:?}", self.inner)
    }

    /// Pickling: the law's kind and numbers, rebuilt (and validated) by ``Load._from_state``.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, LoadState)> {
        let rebuild = py.get_type::<PyLoad>().getattr("_from_state")?;
        let (a, b) = match &self.inner {
            CoreLoad::Constant { force } => (vec![*force], vec![]),
            CoreLoad::Spring { stiffness, preload } => (vec![*stiffness, *preload], vec![]),
            CoreLoad::Tabulated { x, force } => (x.clone(), force.clone()),
            CoreLoad::Blocked => (vec![], vec![]),
            CoreLoad::Prescribed { t, x } => (t.clone(), x.clone()),
            CoreLoad::Joint(j) => (
                vec![
                    j.moment_arm,
                    j.inertia,
                    j.damping,
                    j.tendon_stiffness,
                    j.tendon_preload,
                    j.gravity_torque,
                    j.load_torque,
                    j.load_torque_slope,
                ],
                vec![],
            ),
        };
        Ok((rebuild, (self.kind(), a, b)))
    }

    /// Inverse of pickling.
    #[staticmethod]
    fn _from_state(kind: &str, a: Vec<f64>, b: Vec<f64>) -> PyResult<Self> {
        let bad = || {
            crate::errors::param_error(
                "Load state",
                format!("{kind:?} with {} + {} numbers", a.len(), b.len()),
                "a pickled Load",
            )
        };
        let load = match (kind, a.as_slice()) {
            ("constant", [force]) => CoreLoad::Constant { force: *force },
            ("spring", [stiffness, preload]) => CoreLoad::Spring {
                stiffness: *stiffness,
                preload: *preload,
            },
            ("tabulated", _) => CoreLoad::Tabulated {
                x: a.clone(),
                force: b.clone(),
            },
            ("blocked", []) => CoreLoad::Blocked,
            ("prescribed", _) => CoreLoad::Prescribed {
                t: a.clone(),
                x: b.clone(),
            },
            (
                "joint",
                [moment_arm, inertia, damping, tendon_stiffness, tendon_preload, gravity_torque, load_torque, load_torque_slope],
            ) => CoreLoad::Joint(Joint {
                moment_arm: *moment_arm,
                inertia: *inertia,
                damping: *damping,
                tendon_stiffness: *tendon_stiffness,
                tendon_preload: *tendon_preload,
                gravity_torque: *gravity_torque,
                load_torque: *load_torque,
                load_torque_slope: *load_torque_slope,
            }),
            _ => return Err(bad()),
        };
        checked(load)
    }
}
