//! The rows of a `twbr simulate` CSV, checked against a model: every coordinate is a
//! column, `t` is the first and increases, every number is finite.

use crate::{invalid, Result};
use twbr_model::DynModel;

/// A simulation run of one model: the CSV's columns and rows.
#[derive(Debug, Clone)]
pub struct Run {
    /// Column names, `t` first.
    pub header: Vec<String>,
    /// The rows, each as long as the header.
    pub rows: Vec<Vec<f64>>,
    /// Column index of each coordinate of the model, in the model's order.
    pub coordinates: Vec<usize>,
}

impl Run {
    /// Checks `header` and `rows` (as `twbr simulate` writes them) for `model`. Errors
    /// name the column or the CSV line (line 1 is the header).
    pub fn new(model: &dyn DynModel, header: Vec<String>, rows: Vec<Vec<f64>>) -> Result<Run> {
        let info = model.info();
        if header.first().map(String::as_str) != Some("t") {
            return invalid("the first column must be t");
        }
        let missing: Vec<&str> = info
            .coordinates
            .iter()
            .map(|c| c.name)
            .filter(|n| !header.iter().any(|h| h == n))
            .collect();
        if !missing.is_empty() {
            return invalid(format!(
                "no column {} of model {} (is it the CSV of another model?)",
                missing.join(", "),
                info.name
            ));
        }
        let coordinates = info
            .coordinates
            .iter()
            .map(|c| header.iter().position(|h| h == c.name).unwrap_or(0))
            .collect();
        if rows.is_empty() {
            return invalid("no rows");
        }
        let mut last = f64::NEG_INFINITY;
        for (i, row) in rows.iter().enumerate() {
            let line = i + 2;
            if row.len() != header.len() {
                return invalid(format!(
                    "line {line}: {} values for {} columns",
                    row.len(),
                    header.len()
                ));
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return invalid(format!(
                    "line {line}: {} = {} is not finite",
                    header[j], row[j]
                ));
            }
            if row[0] <= last {
                return invalid(format!("line {line}: t = {} does not increase", row[0]));
            }
            last = row[0];
        }
        if model.bodies().is_empty() {
            return invalid(format!("model {} has no bodies to draw", info.name));
        }
        Ok(Run {
            header,
            rows,
            coordinates,
        })
    }

    /// The coordinates q of row `k`.
    pub fn q(&self, k: usize) -> Vec<f64> {
        self.coordinates.iter().map(|&j| self.rows[k][j]).collect()
    }

    /// The time of the last row.
    pub fn t_end(&self) -> f64 {
        self.rows.last().map_or(0.0, |r| r[0])
    }
}
