//! The peers' generated C behind safe functions with twbr's types: m, f, SE and the state
//! derivative (q̇, q̈r) of flexible_twbr from CasADi's code generation (default options, and
//! with its option `cse`) and from sympy's `cse` + `ccode` of the Kane derivation.
//! Every C function reads q, q̇r, (u,) p as arrays and writes column-major arrays, the
//! layout of nalgebra's matrices, so the outputs are written in place.

use nalgebra::{SMatrix, SVector};
use twbr_model::flexible_twbr::{NK, NP, NQ, NU};

/// CasADi's `casadi_int` (`long long int`).
type CasadiInt = i64;

/// The signature of a function of CasADi's generated C.
type CasadiFn =
    unsafe extern "C" fn(*const *const f64, *const *mut f64, *mut CasadiInt, *mut f64, i32) -> i32;

/// The signature of its `<name>_work` (sizes of the argument, result and work arrays).
type CasadiWork =
    unsafe extern "C" fn(*mut CasadiInt, *mut CasadiInt, *mut CasadiInt, *mut CasadiInt) -> i32;

extern "C" {
    fn peers_casadi_m_f_se(
        arg: *const *const f64,
        res: *const *mut f64,
        iw: *mut CasadiInt,
        w: *mut f64,
        mem: i32,
    ) -> i32;
    fn peers_casadi_m_f_se_work(
        a: *mut CasadiInt,
        r: *mut CasadiInt,
        iw: *mut CasadiInt,
        w: *mut CasadiInt,
    ) -> i32;
    fn peers_casadi_sd(
        arg: *const *const f64,
        res: *const *mut f64,
        iw: *mut CasadiInt,
        w: *mut f64,
        mem: i32,
    ) -> i32;
    fn peers_casadi_sd_work(
        a: *mut CasadiInt,
        r: *mut CasadiInt,
        iw: *mut CasadiInt,
        w: *mut CasadiInt,
    ) -> i32;
    fn peers_casadi_cse_m_f_se(
        arg: *const *const f64,
        res: *const *mut f64,
        iw: *mut CasadiInt,
        w: *mut f64,
        mem: i32,
    ) -> i32;
    fn peers_casadi_cse_m_f_se_work(
        a: *mut CasadiInt,
        r: *mut CasadiInt,
        iw: *mut CasadiInt,
        w: *mut CasadiInt,
    ) -> i32;
    fn peers_casadi_cse_sd(
        arg: *const *const f64,
        res: *const *mut f64,
        iw: *mut CasadiInt,
        w: *mut f64,
        mem: i32,
    ) -> i32;
    fn peers_casadi_cse_sd_work(
        a: *mut CasadiInt,
        r: *mut CasadiInt,
        iw: *mut CasadiInt,
        w: *mut CasadiInt,
    ) -> i32;
    fn peers_sympy_m_f_se(
        q: *const f64,
        qr_dot: *const f64,
        p: *const f64,
        m: *mut f64,
        f: *mut f64,
        se: *mut f64,
    );
    fn peers_sympy_sd(
        q: *const f64,
        qr_dot: *const f64,
        u: *const f64,
        p: *const f64,
        q_dot: *mut f64,
        qr_ddot: *mut f64,
    ) -> i32;
}

/// m, f, SE.
pub type Terms = (SMatrix<f64, NK, NK>, SVector<f64, NK>, SMatrix<f64, NK, NU>);
/// q̇, q̈r.
pub type Derivative = (SVector<f64, NQ>, SVector<f64, NK>);

/// One of CasADi's two generated sets of functions.
#[derive(Clone, Copy)]
pub struct Casadi {
    m_f_se: CasadiFn,
    sd: CasadiFn,
}

/// CasADi's C with default options.
pub const CASADI: Casadi = Casadi {
    m_f_se: peers_casadi_m_f_se,
    sd: peers_casadi_sd,
};

/// CasADi's C with the Function option `cse`.
pub const CASADI_CSE: Casadi = Casadi {
    m_f_se: peers_casadi_cse_m_f_se,
    sd: peers_casadi_cse_sd,
};

/// Checks that the generated functions take the arrays this module passes and no work
/// arrays (an SX function's straight-line code); an error names the function.
pub fn check_casadi_layout() -> Result<(), String> {
    let fns: [(&str, CasadiWork, CasadiInt, CasadiInt); 4] = [
        ("peers_casadi_m_f_se", peers_casadi_m_f_se_work, 3, 3),
        ("peers_casadi_sd", peers_casadi_sd_work, 4, 2),
        (
            "peers_casadi_cse_m_f_se",
            peers_casadi_cse_m_f_se_work,
            3,
            3,
        ),
        ("peers_casadi_cse_sd", peers_casadi_cse_sd_work, 4, 2),
    ];
    for (name, work, n_arg, n_res) in fns {
        let mut sz = [0 as CasadiInt; 4];
        let [a, r, iw, w] = &mut sz;
        // SAFETY: `_work` writes one integer through each non-null pointer.
        let status = unsafe { work(a, r, iw, w) };
        if status != 0 || sz != [n_arg, n_res, 0, 0] {
            return Err(format!(
                "{name}_work gives (arg, res, iw, w) = {sz:?}, expected [{n_arg}, {n_res}, 0, 0]"
            ));
        }
    }
    Ok(())
}

impl Casadi {
    /// m, f, SE.
    #[inline]
    pub fn m_f_se(&self, q: &SVector<f64, NQ>, qr: &SVector<f64, NK>, p: &[f64; NP]) -> Terms {
        let mut out: Terms = (SMatrix::zeros(), SVector::zeros(), SMatrix::zeros());
        let arg = [q.as_ptr(), qr.as_ptr(), p.as_ptr()];
        let res = [out.0.as_mut_ptr(), out.1.as_mut_ptr(), out.2.as_mut_ptr()];
        // SAFETY: the arrays have the sizes and layout of the function's inputs and dense
        // column-major outputs (checked by `check_casadi_layout` and the generator); it
        // needs no work arrays.
        unsafe {
            (self.m_f_se)(
                arg.as_ptr(),
                res.as_ptr(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                0,
            );
        }
        out
    }

    /// q̇ = Sᵀ q̇r and q̈r = m⁻¹ (f + SE u), with CasADi's `solve` in the graph.
    #[inline]
    pub fn state_derivative(
        &self,
        q: &SVector<f64, NQ>,
        qr: &SVector<f64, NK>,
        u: &SVector<f64, NU>,
        p: &[f64; NP],
    ) -> Derivative {
        let mut out: Derivative = (SVector::zeros(), SVector::zeros());
        let arg = [q.as_ptr(), qr.as_ptr(), u.as_ptr(), p.as_ptr()];
        let res = [out.0.as_mut_ptr(), out.1.as_mut_ptr()];
        // SAFETY: as in `m_f_se`.
        unsafe {
            (self.sd)(
                arg.as_ptr(),
                res.as_ptr(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                0,
            );
        }
        out
    }
}

/// sympy's m, f, SE.
#[inline]
pub fn sympy_m_f_se(q: &SVector<f64, NQ>, qr: &SVector<f64, NK>, p: &[f64; NP]) -> Terms {
    let mut out: Terms = (SMatrix::zeros(), SVector::zeros(), SMatrix::zeros());
    // SAFETY: the C function reads NQ, NK, NP doubles and writes NK·NK, NK, NK·NU.
    unsafe {
        peers_sympy_m_f_se(
            q.as_ptr(),
            qr.as_ptr(),
            p.as_ptr(),
            out.0.as_mut_ptr(),
            out.1.as_mut_ptr(),
            out.2.as_mut_ptr(),
        );
    }
    out
}

/// sympy's state derivative (dense Cholesky in C); None when m is not positive definite.
#[inline]
pub fn sympy_state_derivative(
    q: &SVector<f64, NQ>,
    qr: &SVector<f64, NK>,
    u: &SVector<f64, NU>,
    p: &[f64; NP],
) -> Option<Derivative> {
    let mut out: Derivative = (SVector::zeros(), SVector::zeros());
    // SAFETY: the C function reads NQ, NK, NU, NP doubles and writes NQ and NK.
    let status = unsafe {
        peers_sympy_sd(
            q.as_ptr(),
            qr.as_ptr(),
            u.as_ptr(),
            p.as_ptr(),
            out.0.as_mut_ptr(),
            out.1.as_mut_ptr(),
        )
    };
    (status == 0).then_some(out)
}
