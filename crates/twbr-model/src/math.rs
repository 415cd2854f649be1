//! Elementary functions for the generated code: `std`'s with the default `std` feature
//! (so the generated code computes the same bits as the IR interpreter), `libm`'s without
//! it (`no_std`, e.g. on a microcontroller); [`single`] has them in single precision.

#![allow(clippy::inline_always)]

macro_rules! unary {
    ($($(#[$doc:meta])* $name:ident => $std:ident, $libm:ident;)*) => {$(
        $(#[$doc])*
        #[inline(always)]
        pub fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")]
            {
                x.$std()
            }
            #[cfg(not(feature = "std"))]
            {
                libm::$libm(x)
            }
        }
    )*};
}

unary! {
    /// sin x.
    sin => sin, sin;
    /// cos x.
    cos => cos, cos;
    /// tan x.
    tan => tan, tan;
    /// atan x.
    atan => atan, atan;
    /// tanh x.
    tanh => tanh, tanh;
    /// eˣ.
    exp => exp, exp;
    /// ln x.
    ln => ln, log;
    /// √x.
    sqrt => sqrt, sqrt;
    /// |x|.
    abs => abs, fabs;
}

/// (sin x, cos x) from one call.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        x.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sincos(x)
    }
}

/// atan2(y, x).
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}

/// xʸ.
#[inline(always)]
pub fn powf(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.powf(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::pow(x, y)
    }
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

/// The same elementary functions in single precision, for the generated `single` modules
/// (`f32` methods with `std`, libm's `…f` functions without it).
pub mod single {
    macro_rules! unary {
        ($($(#[$doc:meta])* $name:ident => $std:ident, $libm:ident;)*) => {$(
            $(#[$doc])*
            #[inline(always)]
            pub fn $name(x: f32) -> f32 {
                #[cfg(feature = "std")]
                {
                    x.$std()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$libm(x)
                }
            }
        )*};
    }

    unary! {
        /// sin x.
        sin => sin, sinf;
        /// cos x.
        cos => cos, cosf;
        /// tan x.
        tan => tan, tanf;
        /// atan x.
        atan => atan, atanf;
        /// tanh x.
        tanh => tanh, tanhf;
        /// eˣ.
        exp => exp, expf;
        /// ln x.
        ln => ln, logf;
        /// √x.
        sqrt => sqrt, sqrtf;
        /// |x|.
        abs => abs, fabsf;
    }

    /// (sin x, cos x) from one call.
    #[inline(always)]
    pub fn sin_cos(x: f32) -> (f32, f32) {
        #[cfg(feature = "std")]
        {
            x.sin_cos()
        }
        #[cfg(not(feature = "std"))]
        {
            libm::sincosf(x)
        }
    }

    /// atan2(y, x).
    #[inline(always)]
    pub fn atan2(y: f32, x: f32) -> f32 {
        #[cfg(feature = "std")]
        {
            y.atan2(x)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::atan2f(y, x)
        }
    }

    /// xʸ.
    #[inline(always)]
    pub fn powf(x: f32, y: f32) -> f32 {
        #[cfg(feature = "std")]
        {
            x.powf(y)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::powf(x, y)
        }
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
