//! `twbr.ModelError`: the model could not give a finite result (the CLI's exit code 1);
//! a caller's mistake is a `ValueError` (exit code 2) with the CLI's one-line message.

use pyo3::exceptions::PyException;

pyo3::create_exception!(
    twbr,
    ModelError,
    PyException,
    "The model gave no finite result: m(q) not positive definite, an entry not finite, an \
     integration that stopped at a fault. The message names the function, the batch row and \
     the entry."
);
