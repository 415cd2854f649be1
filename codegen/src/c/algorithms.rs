//! The model-independent C of every model's source, written once here as templates over
//! the precision: the Cholesky factorisation m = L·Lᵀ and its solve (plain loops over
//! NK), `state_derivative` and `linearize` (on the generated `dynamics`). The same algorithm as the Rust `glue.rs`:
//! q̈r = m⁻¹(f + SE u), A = [[∂(Sᵀq̇r)/∂q, Sᵀ], [m⁻¹∂r/∂q, m⁻¹∂r/∂q̇r]], B = [[0], [m⁻¹SE]].
//!
//! Placeholders: `$p` the function prefix (`twbr_<model>`), `$N` the macro prefix
//! (`TWBR_<MODEL>`), `$T` the type, `$s` the suffix (`_f32` or nothing), `$0` the literal
//! zero, `$sqrt` the square root, `$SE` the length of a buffer for SE (at least 1: C99 has
//! no arrays of length 0).

use super::Precision;

/// m = L·Lᵀ in place (L in the lower triangle), `all_finite` and the solve L·Lᵀ·X = B.
const FACTOR: &str = r#"
/* m = L L^T in place, L in the lower triangle (row-major NK x NK); 1 when m is not
   positive definite (a pivot not positive or not finite). */
static int $p_cholesky$s($T *l)
{
    int i, j, k;
    for (j = 0; j < $N_NK; ++j) {
        $T d = l[j * $N_NK + j];
        for (k = 0; k < j; ++k) {
            d -= l[j * $N_NK + k] * l[j * $N_NK + k];
        }
        if (!(d > $0) || !isfinite(d)) {
            return 1;
        }
        d = $sqrt(d);
        l[j * $N_NK + j] = d;
        for (i = j + 1; i < $N_NK; ++i) {
            $T s = l[i * $N_NK + j];
            for (k = 0; k < j; ++k) {
                s -= l[i * $N_NK + k] * l[j * $N_NK + k];
            }
            l[i * $N_NK + j] = s / d;
        }
    }
    return 0;
}

/* Overwrites the NK x n matrix x (row-major) with (L L^T)^-1 x. */
static void $p_solve$s(const $T *l, $T *x, int n)
{
    int i, k, c;
    for (c = 0; c < n; ++c) {
        for (i = 0; i < $N_NK; ++i) {
            $T s = x[i * n + c];
            for (k = 0; k < i; ++k) {
                s -= l[i * $N_NK + k] * x[k * n + c];
            }
            x[i * n + c] = s / l[i * $N_NK + i];
        }
        for (i = $N_NK - 1; i >= 0; --i) {
            $T s = x[i * n + c];
            for (k = i + 1; k < $N_NK; ++k) {
                s -= l[k * $N_NK + i] * x[k * n + c];
            }
            x[i * n + c] = s / l[i * $N_NK + i];
        }
    }
}

/* 1 when all n values are finite. */
static int $p_all_finite$s(const $T *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

/* m (factorised in place), SE, S^T and q_ddot = m^-1 (f + SE u); 1 when m is not
   positive definite. */
static int $p_accelerations$s(const $T *q, const $T *qr_dot, const $T *u, const $T *p,
                              $T *m, $T *se, $T *s_t, $T *qr_ddot)
{
    int i, j;
    $p_dynamics$s(q, qr_dot, p, m, qr_ddot, se, s_t);
    for (i = 0; i < $N_NK; ++i) {
        $T s = $0;
        for (j = 0; j < $N_NU; ++j) {
            s += se[i * $N_NU + j] * u[j];
        }
        qr_ddot[i] += s;
    }
    if ($p_cholesky$s(m)) {
        return 1;
    }
    $p_solve$s(m, qr_ddot, 1);
    return 0;
}
"#;

const STATE_DERIVATIVE: &str = r#"
int $p_state_derivative$s(const $T *q, const $T *qr_dot, const $T *u, const $T *p,
                          $T *q_dot, $T *qr_ddot)
{
    $T m[$N_NK * $N_NK], se[$SE], s_t[$N_NQ * $N_NK];
    int i, j;
    if ($p_accelerations$s(q, qr_dot, u, p, m, se, s_t, qr_ddot)) {
        return 1;
    }
    for (i = 0; i < $N_NQ; ++i) {
        $T s = $0;
        for (j = 0; j < $N_NK; ++j) {
            s += s_t[i * $N_NK + j] * qr_dot[j];
        }
        q_dot[i] = s;
    }
    return $p_all_finite$s(qr_ddot, $N_NK) ? 0 : 2;
}
"#;

const LINEARIZE: &str = r#"
int $p_linearize$s(const $T *q, const $T *qr_dot, const $T *u, const $T *p, $T *a, $T *b)
{
    $T m[$N_NK * $N_NK], se[$SE], s_t[$N_NQ * $N_NK], qr_ddot[$N_NK];
    $T dr_dq[$N_NK * $N_NQ], dr_dqr[$N_NK * $N_NK], dqdot_dq[$N_NQ * $N_NQ];
    int i, j;
    if ($p_accelerations$s(q, qr_dot, u, p, m, se, s_t, qr_ddot)) {
        return 1;
    }
    $p_residual_jacobian$s(q, qr_dot, qr_ddot, u, p, dr_dq, dr_dqr);
    $p_velocity_jacobian$s(q, qr_dot, p, dqdot_dq);
    $p_solve$s(m, dr_dq, $N_NQ);
    $p_solve$s(m, dr_dqr, $N_NK);
    $p_solve$s(m, se, $N_NU);
    for (i = 0; i < $N_NQ; ++i) {
        for (j = 0; j < $N_NQ; ++j) {
            a[i * $N_NX + j] = dqdot_dq[i * $N_NQ + j];
        }
        for (j = 0; j < $N_NK; ++j) {
            a[i * $N_NX + $N_NQ + j] = s_t[i * $N_NK + j];
        }
        for (j = 0; j < $N_NU; ++j) {
            b[i * $N_NU + j] = $0;
        }
    }
    for (i = 0; i < $N_NK; ++i) {
        for (j = 0; j < $N_NQ; ++j) {
            a[($N_NQ + i) * $N_NX + j] = dr_dq[i * $N_NQ + j];
        }
        for (j = 0; j < $N_NK; ++j) {
            a[($N_NQ + i) * $N_NX + $N_NQ + j] = dr_dqr[i * $N_NK + j];
        }
        for (j = 0; j < $N_NU; ++j) {
            b[($N_NQ + i) * $N_NU + j] = se[i * $N_NU + j];
        }
    }
    if (!$p_all_finite$s(a, $N_NX * $N_NX) || !$p_all_finite$s(b, $N_NX * $N_NU)) {
        return 2;
    }
    return 0;
}
"#;

/// Fills in a template's placeholders.
fn instantiate(template: &str, prefix: &str, macros: &str, prec: Precision, se: usize) -> String {
    template
        .replace("$sqrt", &prec.math("sqrt"))
        .replace("$SE", &se.to_string())
        .replace("$p", prefix)
        .replace("$N", macros)
        .replace("$T", prec.ty())
        .replace("$s", prec.suffix())
        .replace("$0", &prec.literal(0.0))
}

/// The static helpers (factor, solve, finite check, accelerations), after the tape
/// functions they call.
pub fn helpers(prefix: &str, macros: &str, prec: Precision) -> String {
    instantiate(FACTOR, prefix, macros, prec, 1)
}

/// `state_derivative` and `linearize`; `se` is the length of SE's buffer.
pub fn public(prefix: &str, macros: &str, prec: Precision, se: usize) -> String {
    let mut out = instantiate(STATE_DERIVATIVE, prefix, macros, prec, se);
    out.push_str(&instantiate(LINEARIZE, prefix, macros, prec, se));
    out
}
