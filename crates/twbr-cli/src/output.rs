//! Writing results to stdout: a closed pipe (`twbr models | head`) ends quietly;
//! numbers are checked finite before they are printed ([`check_finite`], [`check_json`]);
//! matrices and eigenvalues as JSON ([`rows`], [`eigen_json`]); files replaced atomically
//! ([`write_atomically`]).

use crate::error::{CliError, CliResult};
use nalgebra::{Complex, DMatrix};
use serde_json::{json, Value};
use std::io::Write;
use std::path::Path;

/// Writes `text` to stdout; a broken pipe is not an error, any other failure is.
pub fn print(text: &str) -> CliResult {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::failure(format!("cannot write to stdout: {e}"))),
    }
}

/// Checks that every entry of a numeric output is finite before it is printed.
///
/// `name` is the output as printed (`m`, `f`, `se`, `a`, …); `entries` yields
/// each entry's index path (`[i]` for a vector, `[i, j]` for row i, column j
/// of a matrix, as the JSON nests them) and its value. The first entry that is
/// NaN or infinite gives a failure (exit code 1) whose message names it:
/// `m[0][0] = inf is not finite`. serde_json would print such a number as
/// `null`, which a script would take for data.
pub fn check_finite<I, P>(name: &str, entries: I) -> CliResult
where
    I: IntoIterator<Item = (P, f64)>,
    P: AsRef<[usize]>,
{
    for (index, v) in entries {
        if !v.is_finite() {
            let path: String = index.as_ref().iter().map(|i| format!("[{i}]")).collect();
            return Err(CliError::failure(format!(
                "{name}{path} = {v} is not finite"
            )));
        }
    }
    Ok(())
}

/// [`check_finite`] for a vector: entries named `name[i]`.
pub fn check_vector(name: &str, v: &[f64]) -> CliResult {
    check_finite(name, v.iter().enumerate().map(|(i, x)| ([i], *x)))
}

/// [`check_finite`] for a matrix: entries named `name[row][column]`, rows
/// first (the order `twbr eval` prints them in).
pub fn check_matrix(name: &str, m: &nalgebra::DMatrix<f64>) -> CliResult {
    check_finite(
        name,
        (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| ([i, j], m[(i, j)]))),
    )
}

/// A matrix as a JSON array of rows (a 0-column matrix gives empty rows).
pub fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| json!((0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>()))
            .collect(),
    )
}

/// Eigenvalues sorted by decreasing real part, then imaginary part (the order of
/// [`eigen_json`]).
pub fn sorted_eigenvalues(eig: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut e = eig.to_vec();
    e.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    e
}

/// Eigenvalues as [[re, im], …], sorted by decreasing real part, then imaginary part.
pub fn eigen_json(eig: &[Complex<f64>]) -> Value {
    json!(sorted_eigenvalues(eig)
        .iter()
        .map(|l| [l.re, l.im])
        .collect::<Vec<_>>())
}

/// The magnitudes |λ| of eigenvalues, in the order of [`eigen_json`].
pub fn magnitudes_json(eig: &[Complex<f64>]) -> Value {
    json!(sorted_eigenvalues(eig)
        .iter()
        .map(|l| l.norm())
        .collect::<Vec<_>>())
}

/// Checks that every number of a JSON value is finite (serde_json writes NaN as null);
/// the error names the first entry that is not, e.g. `linearize: a[0][3] is not finite`.
pub fn check_json(what: &str, v: &Value) -> CliResult {
    fn walk(v: &Value, path: &mut String) -> bool {
        match v {
            Value::Null => false,
            Value::Array(a) => a.iter().enumerate().all(|(i, x)| {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                let ok = walk(x, path);
                if ok {
                    path.truncate(len);
                }
                ok
            }),
            Value::Object(o) => o.iter().all(|(k, x)| {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                let ok = walk(x, path);
                if ok {
                    path.truncate(len);
                }
                ok
            }),
            Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
            _ => true,
        }
    }
    let mut path = String::new();
    if walk(v, &mut path) {
        Ok(())
    } else {
        Err(CliError::failure(format!("{what}: {path} is not finite")))
    }
}

/// Writes `text` to `path` via a temporary file in the same directory and a
/// rename, so a reader never sees a partial file; errors name `flag`.
pub fn write_atomically(flag: &str, path: &str, text: &str) -> CliResult {
    let p = Path::new(path);
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = p
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| CliError::usage(format!("{flag} {path}: not a file name")))?;
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, p)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        CliError::usage(format!("{flag} {path}: cannot write: {e}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_outputs_pass() {
        assert!(check_vector("f", &[0.0, -1e300, 5e-324]).is_ok());
        assert!(check_matrix("m", &nalgebra::DMatrix::from_element(2, 3, 1.0)).is_ok());
        assert!(check_matrix("se", &nalgebra::DMatrix::zeros(4, 0)).is_ok());
    }

    #[test]
    fn the_first_non_finite_entry_is_named() {
        let e = check_vector("f", &[1.0, f64::NAN, f64::INFINITY]).unwrap_err();
        assert_eq!(
            (e.code, e.message.as_str()),
            (1, "f[1] = NaN is not finite")
        );
        let mut m = nalgebra::DMatrix::from_element(3, 2, 1.0);
        m[(2, 1)] = f64::NEG_INFINITY;
        m[(1, 0)] = f64::INFINITY;
        let e = check_matrix("m", &m).unwrap_err();
        assert_eq!(e.message, "m[1][0] = inf is not finite");
    }

    #[test]
    fn a_model_without_inputs_has_one_empty_row_of_b_per_state() {
        assert_eq!(rows(&DMatrix::zeros(3, 0)), json!([[], [], []]));
        assert_eq!(
            rows(&DMatrix::from_row_slice(1, 2, &[1.0, 2.0])),
            json!([[1.0, 2.0]])
        );
    }

    #[test]
    fn non_finite_results_are_refused() {
        let e = check_json("x", &json!({"a": [[1.0, null]]})).unwrap_err();
        assert_eq!(e.message, "x: a[0][1] is not finite");
        assert!(check_json("x", &json!({"a": [[1.0, 2.0]], "m": "name"})).is_ok());
    }
}
