//! `twbr.animate`: the 3-D page of a run (twbr-anim's `html::page`, what `twbr animate`
//! writes), for notebooks (`_repr_html_`) or a file.

use crate::batch::Arg;
use crate::model::Model;
use crate::params;
use crate::sim::Simulation;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// The default frames per second (`twbr animate --fps`).
pub const DEFAULT_FPS: f64 = 25.0;

/// A run's animation: the self-contained HTML page.
#[pyclass(module = "twbr", frozen)]
pub struct Animation {
    scene: twbr_anim::Scene,
    /// The page (HTML, everything inlined).
    #[pyo3(get)]
    html: String,
    /// Warnings of the scene (e.g. a body drawn as the box of its inertias).
    #[pyo3(get)]
    warnings: Vec<String>,
}

#[pymethods]
impl Animation {
    fn _repr_html_(&self) -> &str {
        &self.html
    }

    /// Writes the page to `path`.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        std::fs::write(&path, &self.html)
            .map_err(|e| PyValueError::new_err(format!("{}: cannot write: {e}", path.display())))
    }

    /// The animated GIF (`twbr animate --gif`), as bytes.
    #[pyo3(signature = (fps = DEFAULT_FPS, speed = 1.0))]
    fn gif<'py>(&self, py: Python<'py>, fps: f64, speed: f64) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = py
            .detach(|| twbr_anim::gif::render(&self.scene, fps, speed))
            .map_err(|e| PyValueError::new_err(e.0))?;
        Ok(PyBytes::new(py, &bytes))
    }
}

/// `twbr.animate(model, trajectory)`: the page of a `Simulation` (or of `(t, states)`).
#[pyfunction]
#[pyo3(signature = (model, trajectory, *, params = None, fps = DEFAULT_FPS, speed = 1.0,
                    source = "twbr.animate"))]
pub fn animate(
    py: Python<'_>,
    model: &Bound<'_, Model>,
    trajectory: &Bound<'_, PyAny>,
    params: Option<&Bound<'_, PyAny>>,
    fps: f64,
    speed: f64,
    source: &str,
) -> PyResult<Animation> {
    let model = model.get().model;
    let info = model.info();
    if !(speed.is_finite() && speed > 0.0) {
        return Err(PyValueError::new_err(format!(
            "speed must be positive, got {speed}"
        )));
    }
    let p = params::single(info, params)?;
    let state = twbr_control::design::state_names(model);
    // A Simulation has the columns of the CSV `twbr simulate` writes (the energy last).
    let (t, states, energy) = if let Ok(sim) = trajectory.cast::<Simulation>() {
        let s = sim.get();
        let energy: Vec<f64> = s.energy.bind(py).extract()?;
        (
            s.t.bind(py).clone().into_any(),
            s.states.bind(py).clone().into_any(),
            Some(energy),
        )
    } else {
        let (t, x): (Bound<'_, PyAny>, Bound<'_, PyAny>) = trajectory.extract().map_err(|_| {
            PyValueError::new_err("trajectory: a twbr.Simulation or a pair (t, states)")
        })?;
        (t, x, None)
    };
    let t: Vec<f64> = t
        .extract()
        .map_err(|e| PyValueError::new_err(format!("trajectory: t must be numbers ({e})")))?;
    let x = Arg::new("states", &states, &state)?;
    if x.batch != [t.len()] {
        return Err(PyValueError::new_err(format!(
            "trajectory: states needs one row per time ({}), got {} rows",
            t.len(),
            x.batch.iter().product::<usize>()
        )));
    }
    let header: Vec<String> = std::iter::once("t")
        .chain(state.iter().copied())
        .chain(energy.as_ref().map(|_| "energy"))
        .map(String::from)
        .collect();
    let rows: Vec<Vec<f64>> = t
        .iter()
        .zip(x.data().chunks(state.len().max(1)))
        .enumerate()
        .map(|(k, (t, r))| {
            std::iter::once(*t)
                .chain(r.iter().copied())
                .chain(energy.as_ref().map(|e| e[k]))
                .collect()
        })
        .collect();
    let scene = py.detach(|| {
        let run = twbr_anim::Run::new(model, header, rows)?;
        twbr_anim::Scene::new(model, &p, &run, source, fps)
    });
    let scene = scene.map_err(|e| PyValueError::new_err(format!("{source}: {}", e.0)))?;
    let html = twbr_anim::html::page(&scene, speed);
    Ok(Animation {
        warnings: scene.warnings.clone(),
        scene,
        html,
    })
}
