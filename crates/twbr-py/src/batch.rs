//! Batched evaluation: numpy arrays in, one row at a time on all cores with the GIL
//! released, numpy arrays out.
//!
//! Every argument has the shape `(*batch, n)`: a last axis of the entries of one row (q,
//! q̇r, x, u or the parameters) and any leading batch axes. The arguments of one call have
//! the same batch shape, or none (one row, used for every row of the others). A result
//! has the batch shape followed by its own axes: q (B, NQ) gives m (B, NK, NK).

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayDyn, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors::ModelError;

/// An argument's numbers, row-major: the numpy array itself when it is contiguous f64,
/// else a copy.
enum Data<'py> {
    Array(PyArrayLikeDyn<'py, f64, AllowTypeChange>),
    Owned(Vec<f64>),
}

/// One batched argument.
pub struct Arg<'py> {
    data: Data<'py>,
    /// The leading axes (empty for one row).
    pub batch: Vec<usize>,
    /// Entries of one row (the last axis).
    pub width: usize,
    /// The argument's name in messages (`q`, `qr_dot`, `x`, `u`, `params`).
    pub name: &'static str,
}

/// `(2, 3)`, `(4,)` or `()`: a shape as numpy prints it.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

impl<'py> Arg<'py> {
    /// `obj` as an array of f64 whose last axis has `names.len()` entries.
    pub fn new(name: &'static str, obj: &Bound<'py, PyAny>, names: &[&str]) -> PyResult<Self> {
        let array: PyArrayLikeDyn<'py, f64, AllowTypeChange> = obj
            .extract()
            .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers ({e})")))?;
        let shape = array.shape().to_vec();
        let width = names.len();
        let Some((&last, batch)) = shape.split_last() else {
            return Err(PyValueError::new_err(format!(
                "{name} needs {width} numbers ({}) in its last axis, got a scalar",
                names.join(",")
            )));
        };
        if last != width {
            return Err(PyValueError::new_err(format!(
                "{name} needs {width} numbers ({}) in its last axis, got shape {}",
                names.join(","),
                shape_text(&shape)
            )));
        }
        let data = if array.as_slice().is_ok() {
            Data::Array(array)
        } else {
            Data::Owned(array.as_array().iter().copied().collect())
        };
        Ok(Arg {
            data,
            batch: batch.to_vec(),
            width,
            name,
        })
    }

    /// An argument made here (defaults, zeros, parameters from a dict).
    pub fn owned(name: &'static str, data: Vec<f64>, batch: Vec<usize>, width: usize) -> Self {
        Arg {
            data: Data::Owned(data),
            batch,
            width,
            name,
        }
    }

    /// All rows, row-major.
    pub fn data(&self) -> &[f64] {
        match &self.data {
            Data::Array(a) => a.as_slice().unwrap_or(&[]),
            Data::Owned(v) => v,
        }
    }
}

/// The rows of the arguments of one call: each argument's slice and whether it is
/// broadcast (one row for all).
pub struct Rows<'a> {
    args: Vec<(&'a [f64], usize, bool)>,
    /// The common batch shape.
    pub batch: Vec<usize>,
    /// Number of rows (the product of the batch shape; 1 for none).
    pub n: usize,
}

impl<'a> Rows<'a> {
    /// The common batch shape of `args`, or a ValueError naming two that differ.
    pub fn new(args: &[&'a Arg<'_>]) -> PyResult<Self> {
        let mut batch: Option<(&'static str, &[usize])> = None;
        for a in args {
            if a.batch.is_empty() {
                continue;
            }
            match batch {
                None => batch = Some((a.name, &a.batch)),
                Some((name, b)) if b != a.batch.as_slice() => {
                    return Err(PyValueError::new_err(format!(
                        "{} has batch shape {} but {name} has {}: give every argument the \
                         same leading axes, or one row for all",
                        a.name,
                        shape_text(&a.batch),
                        shape_text(b)
                    )))
                }
                Some(_) => {}
            }
        }
        let batch = batch.map(|(_, b)| b.to_vec()).unwrap_or_default();
        let n = batch.iter().product();
        Ok(Rows {
            args: args
                .iter()
                .map(|a| (a.data(), a.width, a.batch.is_empty()))
                .collect(),
            batch,
            n,
        })
    }

    /// Argument `i`'s entries in row `row`.
    pub fn get(&self, i: usize, row: usize) -> &'a [f64] {
        let (data, width, broadcast) = self.args[i];
        let r = if broadcast { 0 } else { row };
        &data[r * width..(r + 1) * width]
    }

    /// A row index as its position in the batch shape, for messages: `row 3`,
    /// `row (1, 2)`; empty for an unbatched call.
    pub fn describe(&self, row: usize) -> String {
        match self.batch.len() {
            0 => String::new(),
            1 => format!("row {row}"),
            _ => {
                let mut idx = vec![0; self.batch.len()];
                let mut r = row;
                for (k, d) in self.batch.iter().enumerate().rev() {
                    idx[k] = r % d;
                    r /= d;
                }
                format!("row {}", shape_text(&idx))
            }
        }
    }
}

/// Why one row failed: the caller's input (a ValueError) or the model (a ModelError).
#[derive(Debug, Clone)]
pub enum Fail {
    /// A bad input value (not finite, a parameter out of its range).
    Input(String),
    /// The model could not give a finite result (m not positive definite, an overflow).
    Model(String),
}

impl Fail {
    /// The Python exception of this failure in `function` at `row` (`row 3` or empty).
    pub fn into_err(self, function: &str, row: &str) -> PyErr {
        let at = if row.is_empty() {
            String::new()
        } else {
            format!("{row}: ")
        };
        match self {
            Fail::Input(m) => PyValueError::new_err(format!("{function}: {at}{m}")),
            Fail::Model(m) => ModelError::new_err(format!("{function}: {at}{m}")),
        }
    }
}

impl From<twbr_model::ModelError> for Fail {
    fn from(e: twbr_model::ModelError) -> Self {
        match e {
            twbr_model::ModelError::WrongLength { .. } => Fail::Input(e.to_string()),
            twbr_model::ModelError::SingularMassMatrix => Fail::Model(e.to_string()),
        }
    }
}

/// Checks that every entry of an input row is finite: `q[3] = nan is not a finite number`.
pub fn finite_input(name: &str, v: &[f64]) -> Result<(), Fail> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Fail::Input(format!(
            "{name}[{i}] = {} is not a finite number",
            v[i]
        ))),
    }
}

/// Checks that every entry of a result is finite, naming the first that is not as the CLI
/// does (`m[0][1] = inf is not finite`); `cols` = 0 for a vector.
pub fn finite_output(name: &str, v: &[f64], cols: usize) -> Result<(), Fail> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) if cols == 0 => Err(Fail::Model(format!("{name}[{i}] = {} is not finite", v[i]))),
        Some(i) => Err(Fail::Model(format!(
            "{name}[{}][{}] = {} is not finite",
            i / cols,
            i % cols,
            v[i]
        ))),
    }
}

/// Runs `f(row, out)` for every row, `out` the row's `width` numbers of the result; in
/// parallel (rayon) when there are more than `grain` rows, in the calling thread otherwise.
/// The first failing row (the lowest index) is the error.
pub fn run<F>(n: usize, width: usize, grain: usize, f: F) -> Result<Vec<f64>, (usize, Fail)>
where
    F: Fn(usize, &mut [f64]) -> Result<(), Fail> + Sync,
{
    let mut out = vec![0.0; n * width];
    if width == 0 {
        // Nothing to write, but every row is still evaluated (and checked).
        let mut scratch: [f64; 0] = [];
        for row in 0..n {
            f(row, &mut scratch).map_err(|e| (row, e))?;
        }
        return Ok(out);
    }
    if n <= grain.max(1) {
        for (row, chunk) in out.chunks_mut(width).enumerate() {
            f(row, chunk).map_err(|e| (row, e))?;
        }
        return Ok(out);
    }
    let failure = out
        .par_chunks_mut(width)
        .enumerate()
        .with_min_len(grain.max(1))
        .filter_map(|(row, chunk)| f(row, chunk).err().map(|e| (row, e)))
        .min_by_key(|(row, _)| *row);
    match failure {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// [`run`] with two results per row (A and B of a linearization), written in place.
pub fn run2<F>(
    n: usize,
    (wa, wb): (usize, usize),
    grain: usize,
    f: F,
) -> Result<(Vec<f64>, Vec<f64>), (usize, Fail)>
where
    F: Fn(usize, &mut [f64], &mut [f64]) -> Result<(), Fail> + Sync,
{
    let mut a = vec![0.0; n * wa];
    let mut b = vec![0.0; n * wb];
    // A zero-width part (no inputs) still has one (empty) chunk per row.
    let mut empty: Vec<[f64; 0]> = vec![[]; if wb == 0 { n } else { 0 }];
    let chunks_b: Vec<&mut [f64]> = if wb == 0 {
        empty.iter_mut().map(|e| &mut e[..]).collect()
    } else {
        b.chunks_mut(wb).collect()
    };
    let rows = a.chunks_mut(wa.max(1)).zip(chunks_b).enumerate();
    let failure = if n <= grain.max(1) {
        let mut first = None;
        for (row, (ca, cb)) in rows {
            if let Err(e) = f(row, ca, cb) {
                first = Some((row, e));
                break;
            }
        }
        first
    } else {
        rows.collect::<Vec<_>>()
            .into_par_iter()
            .with_min_len(grain.max(1))
            .filter_map(|(row, (ca, cb))| f(row, ca, cb).err().map(|e| (row, e)))
            .min_by_key(|(row, _)| *row)
    };
    match failure {
        Some(e) => Err(e),
        None => Ok((a, b)),
    }
}

/// A result as a numpy array of shape `batch + dims` (the vector moves into numpy).
pub fn array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    batch: &[usize],
    dims: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let shape: Vec<usize> = batch.iter().chain(dims).copied().collect();
    let a = ArrayD::from_shape_vec(IxDyn(&shape), data)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("result shape: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// Splits rows of `widths.iter().sum()` numbers into one vector per part.
pub fn split(data: &[f64], widths: &[usize]) -> Vec<Vec<f64>> {
    let total: usize = widths.iter().sum();
    let n = data.len().checked_div(total).unwrap_or(0);
    let mut parts: Vec<Vec<f64>> = widths.iter().map(|w| Vec::with_capacity(n * w)).collect();
    for row in data.chunks(total.max(1)) {
        let mut at = 0;
        for (p, w) in parts.iter_mut().zip(widths) {
            p.extend_from_slice(&row[at..at + w]);
            at += w;
        }
    }
    parts
}
