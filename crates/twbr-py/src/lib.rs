//! The native module `twbr._twbr` of the Python package `twbr`: a thin binding over the
//! runtime crates. Every model of twbr-model (`DynModel`), the simulator (twbr-sim), the
//! control designs and identification (twbr-control) and the animation page (twbr-anim), with numpy arrays in
//! and out; batched calls release the GIL and spread their rows over all cores (a call of a
//! few rows keeps it: releasing costs more than the work). No physics
//! here: every number comes from the crates the CLI composes.
//!
//! Errors: a caller's mistake (a wrong shape, an unknown name, a bad option) is a
//! `ValueError` with the CLI's one-line message; a model that gives no finite result is a
//! `twbr.ModelError` naming the function, the batch row and the entry. Inputs are checked
//! before anything is evaluated, so nothing panics.

#![forbid(unsafe_code)]

mod anim;
mod batch;
mod control;
mod errors;
mod identify;
mod model;
mod params;
mod sim;

use pyo3::prelude::*;

/// The names of the generated models.
#[pyfunction]
fn models() -> Vec<&'static str> {
    twbr_model::MODELS.iter().map(|m| m.info().name).collect()
}

/// The number of threads a large batch is spread over (rayon's pool: the cores, or
/// `RAYON_NUM_THREADS`).
#[pyfunction]
fn threads() -> usize {
    rayon::current_num_threads()
}

#[pymodule]
fn _twbr(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(threads, m)?)?;
    m.add_class::<model::Model>()?;
    m.add_class::<model::Symbol>()?;
    m.add_class::<model::Parameter>()?;
    m.add_class::<sim::Simulation>()?;
    m.add_class::<control::Trim>()?;
    m.add_class::<control::Lqr>()?;
    m.add_class::<control::Kalman>()?;
    m.add_class::<anim::Animation>()?;
    m.add_class::<identify::Identification>()?;
    m.add_function(wrap_pyfunction!(control::trim_py, m)?)?;
    m.add_function(wrap_pyfunction!(control::lqr_py, m)?)?;
    m.add_function(wrap_pyfunction!(control::kalman_py, m)?)?;
    m.add_function(wrap_pyfunction!(anim::animate, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify_py, m)?)?;
    m.add("ModelError", m.py().get_type::<errors::ModelError>())?;
    Ok(())
}
