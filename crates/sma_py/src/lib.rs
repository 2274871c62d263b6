//! Python bindings of `sma_core` as the extension module `amm._core`. Conversions, error
//! mapping and GIL release only: the physics lives in `sma_core`.

mod bank;
mod conv;
mod convection;
mod errors;
mod load;
mod params;
mod pools;
mod run;
mod sheath;
#[cfg(feature = "test-hooks")]
mod test_hooks;

use pyo3::prelude::*;

/// The compiled core of `amm`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<params::PyWireParams>()?;
    m.add_class::<load::PyLoad>()?;
    m.add_class::<bank::PyWireBank>()?;
    m.add_class::<sheath::PySheath>()?;
    m.add_class::<convection::PyConvection>()?;
    m.add_function(wrap_pyfunction!(bank::parameter_names, m)?)?;
    #[cfg(feature = "test-hooks")]
    test_hooks::register(m)?;
    m.add("MAX_COUNT", sma_core::MAX_COUNT)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
