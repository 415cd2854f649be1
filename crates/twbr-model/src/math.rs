//! Elementary functions for the generated code, in double precision and ([`single`]) in
//! single precision.
//!
//! The transcendental ones (sin, cos, tan, atan, tanh, exp, ln, atan2, powf) are always
//! `libm`'s, with or without `std`: `libm::sincos` shares one range reduction between sin
//! and cos (a third faster than `std`'s two calls) and gives bit for bit what `libm::sin`
//! and `libm::cos` give, so the generated code computes the same bits as the IR
//! interpreter (which calls `libm` too), on the host and on a microcontroller alike. √x and
//! |x| are correctly rounded either way: `std`'s (one instruction) with `std`, `libm`'s
//! without it.

#![allow(clippy::inline_always)]

macro_rules! unary {
    ($($(#[$doc:meta])* $name:ident => $libm:ident;)*) => {$(
        $(#[$doc])*
        #[inline(always)]
        pub fn $name(x: f64) -> f64 {
            libm::$libm(x)
        }
    )*};
}

/// √x.
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// |x|.
#[inline(always)]
pub fn abs(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.abs()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::fabs(x)
    }
}

unary! {
    /// sin x.
    sin => sin;
    /// cos x.
    cos => cos;
    /// tan x.
    tan => tan;
    /// atan x.
    atan => atan;
    /// tanh x.
    tanh => tanh;
    /// eˣ.
    exp => exp;
    /// ln x.
    ln => log;
}

/// (sin x, cos x) from one call (one range reduction), bit for bit [`sin`] and [`cos`].
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// atan2(y, x).
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// xʸ.
#[inline(always)]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// xⁿ for an integer n (by repeated squaring without `std`).
#[inline(always)]
pub fn powi(x: f64, n: i32) -> f64 {
    #[cfg(feature = "std")]
    {
        x.powi(n)
    }
    #[cfg(not(feature = "std"))]
    {
        powi_by_squaring(x, n)
    }
}

/// xⁿ by repeated squaring, in either precision (`no_std`).
#[cfg(not(feature = "std"))]
fn powi_by_squaring<T>(x: T, n: i32) -> T
where
    T: Copy + core::ops::Mul<Output = T> + core::ops::Div<Output = T> + From<u8>,
{
    let mut base = x;
    let mut e = n.unsigned_abs();
    let mut acc = T::from(1);
    while e > 0 {
        if e & 1 == 1 {
            acc = acc * base;
        }
        base = base * base;
        e >>= 1;
    }
    if n < 0 {
        T::from(1) / acc
    } else {
        acc
    }
}

/// The same elementary functions in single precision, for the generated `single` modules.
///
/// sin and cos (all the generated code calls besides √x) are computed in f32 only
/// ([`single::sin_cos`]): `libm::sincosf` reduces and evaluates in f64, which a single-precision
/// FPU (Cortex-M4F) does in software. The others are libm's `…f` functions, with or without
/// `std`, so the host computes the bits a microcontroller does.
pub mod single {
    macro_rules! unary {
        ($($(#[$doc:meta])* $name:ident => $libm:ident;)*) => {$(
            $(#[$doc])*
            #[inline(always)]
            pub fn $name(x: f32) -> f32 {
                libm::$libm(x)
            }
        )*};
    }

    unary! {
        /// tan x.
        tan => tanf;
        /// atan x.
        atan => atanf;
        /// tanh x.
        tanh => tanhf;
        /// eˣ.
        exp => expf;
        /// ln x.
        ln => logf;
    }

    /// π/2 in three parts whose products with the quadrant number are exact for
    /// |j| < 2¹³ (Cody & Waite; the split of Cephes' `sinf`).
    const PIO2: [f32; 3] = [1.570_312_5, 4.837_513e-4, 7.549_79e-8];

    /// (sin x, cos x) in single precision only: x reduced to r in [−π/4, π/4] by
    /// x − j·π/2 with [`PIO2`], then the minimax polynomials of Cephes' `sinf` and `cosf`
    /// on r, and the quadrant j mod 4 picks and signs them. At most 9.2e-8 (0.8 ulp of 1)
    /// from the exact values for |x| ≤ 8192 (`tests::single_sin_cos_is_accurate`); beyond, the reduction
    /// loses bits as j grows (where the spacing of f32 itself is already 1e-3 rad). NaN
    /// and ±∞ give NaN.
    #[inline(always)]
    pub fn sin_cos(x: f32) -> (f32, f32) {
        let y = x * core::f32::consts::FRAC_2_PI;
        // Round half away from zero without `round` (not in core): a truncating cast.
        let j = (y + 0.5f32.copysign(y)) as i32;
        let jf = j as f32;
        let r = ((x - jf * PIO2[0]) - jf * PIO2[1]) - jf * PIO2[2];
        let z = r * r;
        let s = r + r * z * ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1);
        let c =
            1.0 - 0.5 * z + z * z * ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2);
        match j & 3 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    /// sin x, as [`sin_cos`] computes it.
    #[inline(always)]
    pub fn sin(x: f32) -> f32 {
        sin_cos(x).0
    }

    /// cos x, as [`sin_cos`] computes it.
    #[inline(always)]
    pub fn cos(x: f32) -> f32 {
        sin_cos(x).1
    }

    /// √x.
    #[inline(always)]
    pub fn sqrt(x: f32) -> f32 {
        #[cfg(feature = "std")]
        {
            x.sqrt()
        }
        #[cfg(not(feature = "std"))]
        {
            libm::sqrtf(x)
        }
    }

    /// |x|.
    #[inline(always)]
    pub fn abs(x: f32) -> f32 {
        #[cfg(feature = "std")]
        {
            x.abs()
        }
        #[cfg(not(feature = "std"))]
        {
            libm::fabsf(x)
        }
    }

    /// atan2(y, x).
    #[inline(always)]
    pub fn atan2(y: f32, x: f32) -> f32 {
        libm::atan2f(y, x)
    }

    /// xʸ.
    #[inline(always)]
    pub fn powf(x: f32, y: f32) -> f32 {
        libm::powf(x, y)
    }

    /// xⁿ for an integer n (by repeated squaring without `std`).
    #[inline(always)]
    pub fn powi(x: f32, n: i32) -> f32 {
        #[cfg(feature = "std")]
        {
            x.powi(n)
        }
        #[cfg(not(feature = "std"))]
        {
            super::powi_by_squaring(x, n)
        }
    }
}
