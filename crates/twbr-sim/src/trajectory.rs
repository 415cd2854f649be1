//! A simulated trajectory: the rows a run records, by column name.

use twbr_model::ModelInfo;

use crate::integrate::Stats;

/// A simulated trajectory: one row per grid time.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// Where the equations that made it come from ([`twbr_model::DynModel::label`]:
    /// `derived`, or e.g. `paper` for printed equations).
    pub equations: &'static str,
    /// The model whose names the columns carry.
    pub info: &'static ModelInfo,
    /// Times t_k = k·dt, in s.
    pub t: Vec<f64>,
    /// States X(t_k) = [q, q̇r].
    pub states: Vec<Vec<f64>>,
    /// Total energy T + U at each row, in J (always the derived energy).
    pub energy: Vec<f64>,
    /// Integrator statistics.
    pub stats: Stats,
    /// When the run stopped at a fault before the end (see [`crate::run::simulate_partial`]),
    /// the time of the fault; the rows end before it.
    pub stopped_at: Option<f64>,
}

impl Trajectory {
    /// Column names: `t`, the coordinates, the quasi-velocities, `energy`.
    pub fn header(&self) -> Vec<&'static str> {
        std::iter::once("t")
            .chain(self.info.coordinates.iter().map(|s| s.name))
            .chain(self.info.quasi_velocities.iter().map(|s| s.name))
            .chain(std::iter::once("energy"))
            .collect()
    }

    /// One column by name (`t`, a coordinate, a quasi-velocity or `energy`).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        match name {
            "t" => Some(self.t.clone()),
            "energy" => Some(self.energy.clone()),
            _ => {
                let i = self.header().iter().position(|h| *h == name)? - 1;
                Some(self.states.iter().map(|x| x[i]).collect())
            }
        }
    }

    /// Largest relative energy change max_k |E_k − E_0| / |E_0|.
    pub fn energy_drift(&self) -> f64 {
        let e0 = self.energy[0];
        self.energy
            .iter()
            .map(|e| (e - e0).abs() / e0.abs())
            .fold(0.0, f64::max)
    }
}

/// Formats a state as `name=value, …` for messages (shortest round-trip numbers).
pub fn describe_state(info: &ModelInfo, state: &[f64]) -> String {
    let mut buf = ryu::Buffer::new();
    info.coordinates
        .iter()
        .chain(info.quasi_velocities)
        .zip(state)
        .map(|(s, v)| format!("{}={}", s.name, buf.format(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}
