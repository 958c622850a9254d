//! `adapref._native`: the extension module under the Python package `adapref` (`python/adapref/`).
//! A thin caller of the library, like the CLI: the robots ([`envs`]) and the preference losses
//! ([`loss`]) on NumPy arrays. The Python modules `adapref.envs` and `adapref.loss` wrap these
//! classes in gymnasium's and NumPy's conventions; users import those, not this.

mod arrays;
mod envs;
mod loss;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DT", adapref::envs::DT)?;
    m.add("MAX_EPISODE_STEPS", adapref::envs::MAX_EPISODE_STEPS)?;
    m.add_class::<envs::Env>()?;
    m.add_class::<envs::VecEnv>()?;
    m.add_class::<loss::AdaptiveLoss>()?;
    m.add_function(wrap_pyfunction!(loss::bradley_terry, m)?)?;
    m.add_function(wrap_pyfunction!(loss::bradley_terry_grad, m)?)?;
    m.add_function(wrap_pyfunction!(loss::default_config, m)?)?;
    Ok(())
}
