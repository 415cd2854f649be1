//! Batched evaluation: numpy arrays in, one row at a time on all cores with the GIL
//! released, numpy arrays out.
//!
//! Every argument has the shape `(*batch, n)`: a last axis of the entries of one row (q,
//! q̇r, x, u or the parameters) and any leading batch axes. The arguments of one call have
//! the same batch shape, or none (one row, used for every row of the others). A result
//! has the batch shape followed by its own axes: q (B, NQ) gives m (B, NK, NK).

use numpy::ndarray::{ArrayD, ArrayView2, IxDyn};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArrayMethods, ToPyArray,
};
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

/// Whether every entry is finite, without an early exit (a branch per entry), which the
/// compiler vectorizes: the checks of every row's inputs and results, the message's entry
/// found only on failure.
#[inline]
pub fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// Checks that every entry of an input row is finite: `q[3] = nan is not a finite number`.
#[inline]
pub fn finite_input(name: &str, v: &[f64]) -> Result<(), Fail> {
    if all_finite(v) {
        return Ok(());
    }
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
#[inline]
pub fn finite_output(name: &str, v: &[f64], cols: usize) -> Result<(), Fail> {
    if all_finite(v) {
        return Ok(());
    }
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

/// Whether `n` rows run in the calling thread: a few rows (the pool's hand-off costs more
/// than it saves), or a pool of one thread.
fn serial(n: usize, grain: usize) -> bool {
    n <= grain.max(1) || rayon::current_num_threads() == 1
}

/// Runs `f(row, out)` for every row, `out` the row's `width` numbers of the result (zeros
/// when `f` is called); in parallel (rayon) when there are more than `grain` rows and more
/// than one thread, in the calling thread otherwise. The first failing row (the lowest
/// index) is the error.
pub fn run<F>(n: usize, width: usize, grain: usize, f: F) -> Result<Vec<f64>, (usize, Fail)>
where
    F: Fn(usize, &mut [f64]) -> Result<(), Fail> + Sync,
{
    if width == 0 {
        // Nothing to write, but every row is still evaluated (and checked).
        let mut scratch: [f64; 0] = [];
        for row in 0..n {
            f(row, &mut scratch).map_err(|e| (row, e))?;
        }
        return Ok(Vec::new());
    }
    if serial(n, grain) {
        // Each row into a zeroed scratch row, then appended: the result is written once
        // (zeroing it all first would write it twice).
        let mut out = Vec::with_capacity(n * width);
        let mut stack = [0.0; ROW];
        let mut heap = Vec::new();
        let scratch: &mut [f64] = if width <= ROW {
            &mut stack[..width]
        } else {
            heap.resize(width, 0.0);
            &mut heap
        };
        for row in 0..n {
            scratch.fill(0.0);
            f(row, scratch).map_err(|e| (row, e))?;
            out.extend_from_slice(scratch);
        }
        return Ok(out);
    }
    let mut out = vec![0.0; n * width];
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

/// [`run`] with two results per row (A and B of a linearization).
pub fn run2<F>(
    n: usize,
    (wa, wb): (usize, usize),
    grain: usize,
    f: F,
) -> Result<(Vec<f64>, Vec<f64>), (usize, Fail)>
where
    F: Fn(usize, &mut [f64], &mut [f64]) -> Result<(), Fail> + Sync,
{
    if serial(n, grain) {
        // As in `run`: each row into zeroed scratch rows, then appended.
        let (mut a, mut b) = (Vec::with_capacity(n * wa), Vec::with_capacity(n * wb));
        let mut scratch = vec![0.0; wa + wb];
        for row in 0..n {
            scratch.fill(0.0);
            let (sa, sb) = scratch.split_at_mut(wa);
            f(row, sa, sb).map_err(|e| (row, e))?;
            a.extend_from_slice(sa);
            b.extend_from_slice(sb);
        }
        return Ok((a, b));
    }
    let mut a = vec![0.0; n * wa];
    let mut b = vec![0.0; n * wb];
    // A zero-width part (no inputs) still has one (empty) chunk per row.
    let mut empty: Vec<[f64; 0]> = vec![[]; if wb == 0 { n } else { 0 }];
    let chunks_b: Vec<&mut [f64]> = if wb == 0 {
        empty.iter_mut().map(|e| &mut e[..]).collect()
    } else {
        b.chunks_mut(wb).collect()
    };
    let failure = a
        .chunks_mut(wa.max(1))
        .zip(chunks_b)
        .enumerate()
        .collect::<Vec<_>>()
        .into_par_iter()
        .with_min_len(grain.max(1))
        .filter_map(|(row, (ca, cb))| f(row, ca, cb).err().map(|e| (row, e)))
        .min_by_key(|(row, _)| *row);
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

/// The most entries of one row that the fast path of an unbatched call holds on the
/// stack (x, u, ẋ); a larger model takes the general path.
pub const ROW: usize = 64;

/// One row given as a 1-D float64 array of exactly `out.len()` entries, copied into `out`
/// (a plain copy under the GIL: none of rust-numpy's borrow tracking, which costs more than
/// the copy): the fast path of an unbatched call. `false` for anything else (another
/// dtype, shape or type, a list), which the general path then reads or refuses with its
/// message.
pub fn read_row(obj: &Bound<'_, PyAny>, out: &mut [f64]) -> bool {
    let Ok(a) = obj.cast::<PyArray1<f64>>() else {
        return false;
    };
    if a.len() != out.len() {
        return false;
    }
    for (i, o) in out.iter_mut().enumerate() {
        match a.get_owned([i]) {
            Some(v) => *o = v,
            None => return false,
        }
    }
    true
}

/// One result row as a new 1-D array (numpy's own allocation, the numbers copied).
pub fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArrayDyn<f64>> {
    PyArray1::from_slice(py, v).to_dyn().clone()
}

/// One result matrix, row-major `rows × cols` in `v`, as a new 2-D array (numpy's own
/// allocation, the numbers copied).
pub fn matrix<'py>(
    py: Python<'py>,
    v: &[f64],
    (rows, cols): (usize, usize),
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let view = ArrayView2::from_shape((rows, cols), v)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("result shape: {e}")))?;
    Ok(view.to_pyarray(py).to_dyn().clone())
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
