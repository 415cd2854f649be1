//! `math::single::sin_cos` against libm's f64 one. An integration test rather than a unit
//! test, so that no build compiles the generated crate a second time as a test harness
//! (its lib target has `test = false`).

use twbr_model::math::single::sin_cos;

/// The single-precision sin and cos against libm's f64 ones (rounded to f32): at most
/// 2 ulp of 1 off (absolute 2.4e-7; measured 9.2e-8) on |x| ≤ 8192, a million points.
#[test]
fn single_sin_cos_is_accurate() {
    let mut worst = 0.0f64;
    let n = 1_000_000;
    for i in 0..=n {
        let x = (-8192.0 + 16384.0 * i as f64 / n as f64) as f32;
        let (s, c) = sin_cos(x);
        let (s64, c64) = libm::sincos(f64::from(x));
        worst = worst
            .max((f64::from(s) - s64).abs())
            .max((f64::from(c) - c64).abs());
    }
    println!("largest error of single::sin_cos on |x| ≤ 8192: {worst:e}");
    assert!(worst <= 2.0 * f64::from(f32::EPSILON), "{worst:e}");
    assert!(sin_cos(f32::NAN).0.is_nan());
    assert!(sin_cos(f32::INFINITY).1.is_nan());
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
}
