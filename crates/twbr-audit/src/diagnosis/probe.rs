//! Probing a function of a sample: its dimension (by rescaling the base
//! units), which quantities it depends on (by perturbing each one), how it
//! depends on them (homogeneous degree or affine), and whether it vanishes.

use crate::sampling::{rescaled, Space};
use crate::units::Dim;

/// A function of one sample.
pub type Eval = std::sync::Arc<dyn Fn(&[f64]) -> f64 + Send + Sync>;

/// The dimension of a function, as read off by rescaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnitReading {
    /// It scales as a pure power of each base unit: this dimension.
    Dim(Dim),
    /// It does not scale as a power of some base unit: a sum of terms of
    /// different dimensions.
    NotHomogeneous,
    /// It is zero at every probed sample.
    Zero,
}

impl UnitReading {
    /// Plain-text form.
    pub fn text(&self) -> String {
        match self {
            UnitReading::Dim(d) => d.name(),
            UnitReading::NotHomogeneous => "not homogeneous".into(),
            UnitReading::Zero => "zero".into(),
        }
    }
}

/// Reads the dimension of `f` at `samples`: for each base unit, the exponent
/// `ln(f(λ-rescaled) / f) / ln λ` for λ = 2 and 3, which must be the same
/// integer at every sample where `f` is not negligible.
pub fn unit_of(space: &Space, f: &Eval, samples: &[Vec<f64>]) -> UnitReading {
    let values: Vec<f64> = samples.iter().map(|v| f(v)).collect();
    let top = values.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if top == 0.0 {
        return UnitReading::Zero;
    }
    let mut exps = [0i32; 3];
    for (base, e_out) in exps.iter_mut().enumerate() {
        let mut found: Option<i32> = None;
        for (v, &fv) in samples.iter().zip(&values).take(12) {
            if fv.abs() <= 1e-9 * top {
                continue;
            }
            for lambda in [2.0f64, 3.0] {
                let ratio = f(&rescaled(space, v, base, lambda)) / fv;
                if ratio <= 0.0 || !ratio.is_finite() {
                    return UnitReading::NotHomogeneous;
                }
                let e = ratio.ln() / lambda.ln();
                let r = e.round();
                if (e - r).abs() > 1e-6 {
                    return UnitReading::NotHomogeneous;
                }
                match found {
                    None => found = Some(r as i32),
                    Some(prev) if prev != r as i32 => return UnitReading::NotHomogeneous,
                    _ => {}
                }
            }
        }
        *e_out = found.unwrap_or(0);
    }
    UnitReading::Dim(Dim::from_exponents(exps))
}

/// Whether `f` is zero at all samples, to `tol` relative to `scale[s]`.
pub fn vanishes(f: &Eval, samples: &[Vec<f64>], scale: &[f64], tol: f64) -> bool {
    samples
        .iter()
        .zip(scale)
        .all(|(v, s)| f(v).abs() <= tol * s.max(1e-300))
}

/// A perturbed copy of `v` in quantity `i`: positive quantities are scaled
/// (so they stay positive), the others shifted.
fn perturbed(space: &Space, v: &[f64], i: usize, step: f64) -> Vec<f64> {
    let mut w = v.to_vec();
    if space.quantities[i].positive {
        w[i] *= 1.0 + step;
    } else {
        w[i] += step * (1.0 + v[i].abs());
    }
    w
}

/// How a function depends on one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Dependence {
    /// The quantity's name.
    pub name: String,
    /// Its homogeneous degree when `f` scales as a power of it.
    pub degree: Option<i32>,
    /// Whether `f` is affine in it (zero second difference) when not homogeneous.
    pub affine: bool,
}

impl Dependence {
    /// Plain-text form, e.g. `alpha_dot (degree 2)`.
    pub fn text(&self) -> String {
        match (self.degree, self.affine) {
            (Some(d), _) => format!("{} (degree {d})", self.name),
            (None, true) => format!("{} (affine)", self.name),
            _ => self.name.clone(),
        }
    }
}

/// Which quantities `f` depends on, with the degree of each dependence.
pub fn dependence(space: &Space, f: &Eval, samples: &[Vec<f64>], scale: &[f64]) -> Vec<Dependence> {
    let probe: Vec<(&Vec<f64>, f64)> = samples
        .iter()
        .zip(scale)
        .take(8)
        .map(|(v, s)| (v, s.max(1e-300)))
        .collect();
    let mut out = Vec::new();
    for i in 0..space.len() {
        let depends = probe.iter().any(|(v, s)| {
            [0.37, -0.21]
                .iter()
                .any(|&h| (f(&perturbed(space, v, i, h)) - f(v)).abs() > 1e-9 * s)
        });
        if !depends {
            continue;
        }
        let degree = homogeneous_degree(f, &probe, i);
        let affine = degree.is_none() && is_affine(space, f, &probe, i);
        out.push(Dependence {
            name: space.quantities[i].name.clone(),
            degree,
            affine,
        });
    }
    out
}

/// The homogeneous degree n of `f` in quantity `i`: f(2·vᵢ) / f(v) = 2ⁿ at
/// every probe sample where `f` is not negligible; `None` when there is none.
fn homogeneous_degree(f: &Eval, probe: &[(&Vec<f64>, f64)], i: usize) -> Option<i32> {
    let mut degree: Option<i32> = None;
    for (v, s) in probe {
        let f0 = f(v);
        if f0.abs() <= 1e-9 * s {
            continue;
        }
        let mut w = v.to_vec();
        w[i] *= 2.0;
        let ratio = f(&w) / f0;
        let e = if ratio > 0.0 { ratio.log2() } else { f64::NAN };
        if !e.is_finite() || (e - e.round()).abs() > 1e-6 {
            return None;
        }
        match degree {
            None => degree = Some(e.round() as i32),
            Some(d) if d != e.round() as i32 => return None,
            _ => {}
        }
    }
    degree
}

/// Whether `f` is affine in quantity `i` at every probe sample (a straight
/// chord for a scaled quantity, a zero second difference for a shifted one).
fn is_affine(space: &Space, f: &Eval, probe: &[(&Vec<f64>, f64)], i: usize) -> bool {
    probe.iter().all(|(v, s)| {
        let (a, b) = (perturbed(space, v, i, 0.3), perturbed(space, v, i, -0.3));
        // Symmetric perturbation only for shifted quantities.
        if space.quantities[i].positive {
            let (fa, fb, f0) = (f(&a), f(&b), f(v));
            // Scaled by 1.3 and 0.7: affine iff the chord is straight.
            let lhs = (fa - f0) / 0.3;
            let rhs = (f0 - fb) / 0.3;
            (lhs - rhs).abs() <= 1e-8 * s
        } else {
            (f(&a) - 2.0 * f(v) + f(&b)).abs() <= 1e-8 * s
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Kind, Quantity, Sampler};
    use std::sync::Arc;

    fn space() -> Space {
        let q = |name: &str, unit: &str, kind, positive| Quantity {
            name: name.into(),
            latex: name.into(),
            unit: Dim::parse(unit).unwrap(),
            kind,
            positive,
            default: 1.0,
        };
        Space {
            quantities: vec![
                q("mass", "kg", Kind::Parameter, true),
                q("len", "m", Kind::Parameter, true),
                q("angle", "rad", Kind::Coordinate, false),
                q("rate", "rad/s", Kind::Velocity, false),
            ],
        }
    }

    #[test]
    fn reads_units_by_rescaling() {
        let s = space();
        let samples = Sampler::new(1).samples(&s, 10, &[]);
        let torque: Eval = Arc::new(|v| v[0] * v[1] * v[1] * v[3] * v[3] * v[2].sin());
        assert_eq!(
            unit_of(&s, &torque, &samples),
            UnitReading::Dim(Dim::new(1, 2, -2))
        );
        let mixed: Eval = Arc::new(|v| v[0] + v[1]);
        assert_eq!(unit_of(&s, &mixed, &samples), UnitReading::NotHomogeneous);
        let zero: Eval = Arc::new(|_| 0.0);
        assert_eq!(unit_of(&s, &zero, &samples), UnitReading::Zero);
    }

    #[test]
    fn finds_dependences_and_degrees() {
        let s = space();
        let samples = Sampler::new(2).samples(&s, 10, &[]);
        let f: Eval = Arc::new(|v| v[0] * v[3] * v[3] * v[2].cos());
        let d = dependence(&s, &f, &samples, &[1.0; 10]);
        let names: Vec<_> = d.iter().map(|d| d.text()).collect();
        assert_eq!(names, vec!["mass (degree 1)", "angle", "rate (degree 2)"]);
        let g: Eval = Arc::new(|v| v[3] + 1.0);
        let d = dependence(&s, &g, &samples, &[1.0; 10]);
        assert_eq!(d[0].text(), "rate (affine)");
    }
}
