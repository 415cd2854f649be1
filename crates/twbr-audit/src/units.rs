//! Physical dimensions as exponents of the base units kg, m and s, parsed
//! from the unit strings of a model (`kg*m^2`, `N*m*s/rad`, `m/s^2`, ...).
//!
//! The audit checks every printed term's dimension by *scaling*: a change of
//! the metre (or kilogram, or second) by a factor λ rescales each quantity by
//! λ to the power of its exponent; a term then scales by λ to the power of its
//! own exponent, which is read off as `ln(ratio) / ln λ` (see
//! [`crate::diagnosis`]). This module only holds the exponents and their
//! arithmetic and printing.

use std::fmt;

/// Exponents of kg, m and s (rad is dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, PartialOrd, Ord)]
pub struct Dim {
    /// Exponent of the kilogram.
    pub kg: i32,
    /// Exponent of the metre.
    pub m: i32,
    /// Exponent of the second.
    pub s: i32,
}

/// The base units, in the order of [`Dim::exponent`].
pub const BASE_UNITS: [&str; 3] = ["kg", "m", "s"];

impl Dim {
    /// Dimensionless.
    pub const ONE: Dim = Dim { kg: 0, m: 0, s: 0 };

    /// A dimension from its three exponents.
    pub const fn new(kg: i32, m: i32, s: i32) -> Dim {
        Dim { kg, m, s }
    }

    /// Exponent of base unit `i` (0 = kg, 1 = m, 2 = s).
    pub fn exponent(&self, i: usize) -> i32 {
        [self.kg, self.m, self.s][i]
    }

    /// A dimension from exponents in [`BASE_UNITS`] order.
    pub fn from_exponents(e: [i32; 3]) -> Dim {
        Dim::new(e[0], e[1], e[2])
    }

    /// Product of two dimensions.
    pub fn times(self, o: Dim) -> Dim {
        Dim::new(self.kg + o.kg, self.m + o.m, self.s + o.s)
    }

    /// Quotient of two dimensions.
    pub fn per(self, o: Dim) -> Dim {
        Dim::new(self.kg - o.kg, self.m - o.m, self.s - o.s)
    }

    /// Integer power.
    pub fn pow(self, n: i32) -> Dim {
        Dim::new(self.kg * n, self.m * n, self.s * n)
    }

    /// Parses a unit string: a product of `kg m s N J W rad` (and `1`) with
    /// `*`, `/` and `^n`. Everything after a `/` is in the denominator, so
    /// `N*m*s/rad` and `kg/m/s` read as expected.
    pub fn parse(text: &str) -> Result<Dim, String> {
        let text = text.trim();
        if text.is_empty() || text == "1" || text == "-" {
            return Ok(Dim::ONE);
        }
        let mut dim = Dim::ONE;
        let mut denominator = false;
        let mut token = String::new();
        let flush = |token: &mut String, denominator: bool, dim: &mut Dim| {
            if token.is_empty() {
                return Err(format!("unit '{text}': empty factor"));
            }
            let (name, power) = match token.split_once('^') {
                Some((n, p)) => (
                    n,
                    p.trim_matches(|c| c == '(' || c == ')')
                        .parse::<i32>()
                        .map_err(|_| format!("unit '{text}': bad exponent '{p}'"))?,
                ),
                None => (token.as_str(), 1),
            };
            let base = match name {
                "kg" => Dim::new(1, 0, 0),
                "m" => Dim::new(0, 1, 0),
                "s" => Dim::new(0, 0, 1),
                "N" => Dim::new(1, 1, -2),
                "J" => Dim::new(1, 2, -2),
                "W" => Dim::new(1, 2, -3),
                "rad" | "1" => Dim::ONE,
                other => return Err(format!("unit '{text}': unknown unit '{other}'")),
            };
            let f = base.pow(if denominator { -power } else { power });
            *dim = dim.times(f);
            token.clear();
            Ok(())
        };
        for ch in text.chars() {
            match ch {
                '*' | '·' => flush(&mut token, denominator, &mut dim)?,
                '/' => {
                    flush(&mut token, denominator, &mut dim)?;
                    denominator = true;
                }
                ' ' => {}
                c => token.push(c),
            }
        }
        flush(&mut token, denominator, &mut dim)?;
        Ok(dim)
    }

    /// A conventional name when there is one (N, N·m, ...), else the base form.
    pub fn name(&self) -> String {
        let named: [(Dim, &str); 6] = [
            (Dim::new(1, 1, -2), "N"),
            (Dim::new(1, 2, -2), "N·m"),
            (Dim::new(1, 2, -1), "N·m·s"),
            (Dim::new(1, 0, -2), "N/m"),
            (Dim::new(1, 2, -3), "W"),
            (Dim::new(1, 1, -1), "kg·m/s"),
        ];
        for (d, n) in named {
            if d == *self {
                return n.to_string();
            }
        }
        self.to_string()
    }
}

impl fmt::Display for Dim {
    /// Base-unit form, e.g. `kg·m^2/s^2`; `1` when dimensionless.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let part = |u: &str, e: i32| match e {
            1 => u.to_string(),
            e => format!("{u}^{e}"),
        };
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (i, u) in BASE_UNITS.iter().enumerate() {
            let e = self.exponent(i);
            if e > 0 {
                num.push(part(u, e));
            } else if e < 0 {
                den.push(part(u, -e));
            }
        }
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("·")
        };
        if den.is_empty() {
            write!(f, "{num}")
        } else {
            write!(f, "{num}/{}", den.join("/"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_model_units() {
        assert_eq!(Dim::parse("kg*m^2").unwrap(), Dim::new(1, 2, 0));
        assert_eq!(Dim::parse("N*m/rad").unwrap(), Dim::new(1, 2, -2));
        assert_eq!(Dim::parse("N*m*s/rad").unwrap(), Dim::new(1, 2, -1));
        assert_eq!(Dim::parse("m/s^2").unwrap(), Dim::new(0, 1, -2));
        assert_eq!(Dim::parse("rad/s").unwrap(), Dim::new(0, 0, -1));
        assert_eq!(Dim::parse("rad").unwrap(), Dim::ONE);
        assert_eq!(Dim::parse("kg/m/s").unwrap(), Dim::new(1, -1, -1));
        assert!(Dim::parse("furlong").is_err());
        assert!(Dim::parse("m^x").is_err());
    }

    #[test]
    fn prints_names_and_base_form() {
        assert_eq!(Dim::new(1, 2, -2).name(), "N·m");
        assert_eq!(Dim::new(1, 1, -2).name(), "N");
        assert_eq!(Dim::new(1, 2, 0).name(), "kg·m^2");
        assert_eq!(Dim::new(0, 0, -1).to_string(), "1/s");
        assert_eq!(Dim::ONE.to_string(), "1");
    }
}
