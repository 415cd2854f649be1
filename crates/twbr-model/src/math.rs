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

/// The same elementary functions in single precision, for the generated `single` modules:
/// libm's `…f` functions, with or without `std`, so that the host computes the bits a
/// microcontroller does.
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
        /// sin x.
        sin => sinf;
        /// cos x.
        cos => cosf;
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

    /// (sin x, cos x) from one call (one range reduction).
    #[inline(always)]
    pub fn sin_cos(x: f32) -> (f32, f32) {
        libm::sincosf(x)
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
