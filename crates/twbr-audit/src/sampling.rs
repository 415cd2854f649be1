//! The space the audit samples: every quantity an entry can depend on
//! (coordinates, quasi-velocities, inputs, parameters) with its unit, and a
//! fixed-seed random generator of points in it, so every report is
//! reproducible bit for bit.
//!
//! A *sample* is a plain `Vec<f64>` with one value per quantity, in the order
//! of [`Space::quantities`]; printed terms and derived entries are functions
//! of such a slice. Parameter values are drawn log-uniformly between a tenth
//! and ten times their default (far from Table 1, inertias independent of
//! each other); angles over a full turn; rates and inputs symmetric about 0.

use crate::units::Dim;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// What kind of quantity a sample coordinate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A generalized coordinate q (12).
    Coordinate,
    /// A quasi-velocity q̇r (22).
    Velocity,
    /// An input u (16).
    Input,
    /// A physical parameter (Table 1, inertias (7)).
    Parameter,
}

/// One quantity of the sample space.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// Name as in the model, e.g. `theta_b1`.
    pub name: String,
    /// The paper's symbol in LaTeX, e.g. `\theta_{b_1}`.
    pub latex: String,
    /// Its dimension.
    pub unit: Dim,
    /// Its kind.
    pub kind: Kind,
    /// Whether only strictly positive values are physical.
    pub positive: bool,
    /// Centre of the sampling range for parameters (the default value).
    pub default: f64,
}

/// The quantities a set of entries depends on, in sample order.
#[derive(Debug, Clone, Default)]
pub struct Space {
    /// The quantities, in the order of a sample's values.
    pub quantities: Vec<Quantity>,
}

impl Space {
    /// Index of a quantity by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.quantities.iter().position(|q| q.name == name)
    }

    /// Number of quantities.
    pub fn len(&self) -> usize {
        self.quantities.len()
    }

    /// Whether the space has no quantities.
    pub fn is_empty(&self) -> bool {
        self.quantities.is_empty()
    }

    /// The conditions the audit tries: each quantity that may be zero set to
    /// zero, and each pair of quantities of the same kind and unit set equal
    /// (a parameter relation such as J_b1xx = J_b1zz, or a state relation
    /// such as θ_b1 = θ_b2). Positive parameters are never set to zero.
    pub fn conditions(&self) -> Vec<Condition> {
        let mut out = Vec::new();
        for (i, q) in self.quantities.iter().enumerate() {
            if !q.positive {
                out.push(Condition::Zero(i));
            }
        }
        for i in 0..self.len() {
            for j in i + 1..self.len() {
                let (a, b) = (&self.quantities[i], &self.quantities[j]);
                if a.kind == b.kind && a.unit == b.unit {
                    out.push(Condition::Equal(i, j));
                }
            }
        }
        out
    }
}

/// A restriction of the sample space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Condition {
    /// Quantity `i` is zero.
    Zero(usize),
    /// Quantity `j` equals quantity `i`.
    Equal(usize, usize),
}

impl Condition {
    /// Applies the condition to a sample.
    pub fn apply(&self, v: &mut [f64]) {
        match *self {
            Condition::Zero(i) => v[i] = 0.0,
            Condition::Equal(i, j) => v[j] = v[i],
        }
    }

    /// Plain-text form, e.g. `j_b1xx = j_b1zz`.
    pub fn text(&self, s: &Space) -> String {
        match *self {
            Condition::Zero(i) => format!("{} = 0", s.quantities[i].name),
            Condition::Equal(i, j) => {
                format!("{} = {}", s.quantities[i].name, s.quantities[j].name)
            }
        }
    }

    /// LaTeX form with the paper's symbols.
    pub fn latex(&self, s: &Space) -> String {
        match *self {
            Condition::Zero(i) => format!("{} = 0", s.quantities[i].latex),
            Condition::Equal(i, j) => {
                format!("{} = {}", s.quantities[i].latex, s.quantities[j].latex)
            }
        }
    }
}

/// A fixed-seed generator of samples.
pub struct Sampler {
    rng: ChaCha8Rng,
}

impl Sampler {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Sampler {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// A generator whose seed mixes `seed` with a label (e.g. an entry's
    /// name), so results do not depend on the order entries are audited in.
    pub fn for_label(seed: u64, label: &str) -> Self {
        // FNV-1a over the label, then mixed with the seed.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in label.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        Sampler::new(seed ^ h.rotate_left(17))
    }

    /// A uniform number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// One value of a quantity, by kind and unit (see the module docs).
    pub fn value(&mut self, q: &Quantity) -> f64 {
        match q.kind {
            Kind::Parameter => {
                let centre = if q.default != 0.0 {
                    q.default.abs()
                } else {
                    1.0
                };
                centre * self.range(0.1f64.ln(), 10f64.ln()).exp()
            }
            Kind::Coordinate if q.unit == Dim::ONE => {
                self.range(-std::f64::consts::PI, std::f64::consts::PI)
            }
            Kind::Coordinate => self.range(-10.0, 10.0),
            Kind::Velocity => self.range(-3.0, 3.0),
            Kind::Input => self.range(-20.0, 20.0),
        }
    }

    /// One sample of the whole space.
    pub fn sample(&mut self, s: &Space) -> Vec<f64> {
        s.quantities.iter().map(|q| self.value(q)).collect()
    }

    /// `n` samples, each with the conditions applied.
    pub fn samples(&mut self, s: &Space, n: usize, conditions: &[Condition]) -> Vec<Vec<f64>> {
        (0..n)
            .map(|_| {
                let mut v = self.sample(s);
                for c in conditions {
                    c.apply(&mut v);
                }
                v
            })
            .collect()
    }
}

/// The sample with every quantity rescaled for a change of base unit
/// `base` (0 = kg, 1 = m, 2 = s) by the factor `lambda`: a quantity of
/// dimension kg^a·m^b·s^c is multiplied by λ^(exponent of `base`).
pub fn rescaled(s: &Space, v: &[f64], base: usize, lambda: f64) -> Vec<f64> {
    v.iter()
        .zip(&s.quantities)
        .map(|(x, q)| x * lambda.powi(q.unit.exponent(base)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> Space {
        let q = |name: &str, unit: Dim, kind: Kind, positive: bool| Quantity {
            name: name.into(),
            latex: name.into(),
            unit,
            kind,
            positive,
            default: 2.0,
        };
        Space {
            quantities: vec![
                q("a", Dim::new(1, 0, 0), Kind::Parameter, true),
                q("b", Dim::new(1, 0, 0), Kind::Parameter, true),
                q("t", Dim::ONE, Kind::Coordinate, false),
            ],
        }
    }

    #[test]
    fn samples_are_reproducible_and_in_range() {
        let s = space();
        let a = Sampler::new(7).samples(&s, 50, &[]);
        let b = Sampler::new(7).samples(&s, 50, &[]);
        assert_eq!(a, b);
        for v in &a {
            assert!(v[0] > 0.2 - 1e-12 && v[0] < 20.0 + 1e-12);
            assert!(v[2].abs() <= std::f64::consts::PI);
        }
    }

    #[test]
    fn conditions_respect_kind_unit_and_sign() {
        let s = space();
        let c = s.conditions();
        assert_eq!(c, vec![Condition::Zero(2), Condition::Equal(0, 1)]);
        assert_eq!(c[1].text(&s), "a = b");
        let mut v = vec![1.0, 2.0, 3.0];
        c[1].apply(&mut v);
        assert_eq!(v, vec![1.0, 1.0, 3.0]);
    }

    #[test]
    fn rescaling_follows_the_units() {
        let s = space();
        assert_eq!(rescaled(&s, &[1.0, 2.0, 3.0], 0, 2.0), vec![2.0, 4.0, 3.0]);
        assert_eq!(rescaled(&s, &[1.0, 2.0, 3.0], 1, 2.0), vec![1.0, 2.0, 3.0]);
    }
}
