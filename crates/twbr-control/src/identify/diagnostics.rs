//! Is the model fit for the data? The residuals of a correct model under white measurement
//! noise are white: per channel, the Ljung–Box statistic over the first lags and its
//! p-value, and whether one channel's σ stands far above those of its kind.
//!
//! - Ljung–Box: Q = n(n+2)·Σ_{k=1..h} ρ_k²/(n−k), with ρ_k = Σ e_i e_{i+k} / Σ e_i² (the
//!   mean is *not* removed, so a constant bias colours the residuals as well), compared
//!   with χ²(h): p = P(χ²_h > Q), the regularized upper incomplete gamma function
//!   Q(h/2, Q/2) (series below a + 1, Lentz's continued fraction above, as in Numerical
//!   Recipes §6.2).
//! - The residuals of a fit on short windows are not exactly white even for a perfect
//!   model (each window's free state absorbs a few of its degrees of freedom), so the
//!   verdict needs strong evidence: p below [`WHITE_P`].

/// Lags of the Ljung–Box statistic.
pub const DEFAULT_LAGS: usize = 15;

/// A channel's residuals are called coloured when the Ljung–Box p-value is below this.
pub const WHITE_P: f64 = 1e-3;

/// A channel's σ is "far above" the others of its kind (coordinates, quasi-velocities)
/// when it exceeds their median by this factor.
pub const OUTLIER_FACTOR: f64 = 3.0;

/// A channel's σ is above its expected noise (`--noise`) when it exceeds it by this
/// factor (the estimate of σ from a few hundred residuals is good to a few percent).
pub const NOISE_FACTOR: f64 = 1.5;

/// The whiteness of one channel's residuals.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelDiagnostics {
    /// The channel: its position in the record's channels.
    pub channel: usize,
    /// Its residual σ.
    pub sigma: f64,
    /// The Ljung–Box statistic.
    pub ljung_box: f64,
    /// Its lags (and degrees of freedom).
    pub lags: usize,
    /// P(χ²_lags > ljung_box).
    pub p_value: f64,
    /// The residuals are white (p ≥ [`WHITE_P`]).
    pub white: bool,
    /// Its σ is more than [`OUTLIER_FACTOR`] times the median of its kind's, or, where its
    /// expected noise was given, more than [`NOISE_FACTOR`] times that.
    pub sigma_high: bool,
}

impl ChannelDiagnostics {
    /// The verdict in words.
    pub fn verdict(&self) -> &'static str {
        match (self.white, self.sigma_high) {
            (true, false) => "white",
            (false, false) => "not white",
            (true, true) => "sigma far above the others",
            (false, true) => "not white, sigma far above the others",
        }
    }

    /// Whether the channel needs a warning.
    pub fn suspect(&self) -> bool {
        !self.white || self.sigma_high
    }
}

/// The Ljung–Box statistic of `e` over lags 1..=h.
pub fn ljung_box(e: &[f64], h: usize) -> f64 {
    ljung_box_corrected(e, h, &[])
}

/// The Ljung–Box statistic of `e` over lags 1..=h, each autocorrelation ρ_k less its
/// expected value under white noise, `expected[k − 1]` (0 where not given).
pub fn ljung_box_corrected(e: &[f64], h: usize, expected: &[f64]) -> f64 {
    let n = e.len();
    let h = h.min(n.saturating_sub(1));
    let c0: f64 = e.iter().map(|v| v * v).sum();
    if c0 <= 0.0 || h == 0 {
        return 0.0;
    }
    let nf = n as f64;
    (1..=h)
        .map(|k| {
            let ck: f64 = e[..n - k].iter().zip(&e[k..]).map(|(a, b)| a * b).sum();
            let r = ck / c0 - expected.get(k - 1).copied().unwrap_or(0.0);
            r * r / (nf - k as f64)
        })
        .sum::<f64>()
        * nf
        * (nf + 2.0)
}

/// ln Γ(x), x > 0 (Lanczos, g = 7, 9 terms; relative error below 1e-13).
pub fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularized upper incomplete gamma function Q(a, x) = Γ(a, x)/Γ(a), a > 0, x ≥ 0.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let ln_pre = -x + a * x.ln() - ln_gamma(a);
    if x < a + 1.0 {
        // P(a, x) by its series.
        let (mut ap, mut sum, mut del) = (a, 1.0 / a, 1.0 / a);
        for _ in 0..10_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * ln_pre.exp()).clamp(0.0, 1.0)
    } else {
        // Q(a, x) by its continued fraction (modified Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (ln_pre.exp() * h).clamp(0.0, 1.0)
    }
}

/// P(χ²_k > x).
pub fn chi2_sf(x: f64, k: usize) -> f64 {
    gamma_q(k as f64 / 2.0, x / 2.0)
}

/// The diagnostics of the residuals `residuals[c]` of a record's channels, each with its
/// σ; `coordinate[c]` says its kind (a coordinate, or a quasi-velocity), the σ of a
/// channel being compared with the others of its kind. `hat`, where given, is
/// per channel (Σᵢ P_{i,i+k} for k = 1..=lags, Σᵢ P_{i,i}) of the fit's hat matrix P:
/// the residuals of a least-squares fit are (I − P)·ε, so even white noise ε leaves
/// E[Σᵢ eᵢeᵢ₊ₖ] = −σ²·Σᵢ P_{i,i+k} and E[Σᵢ eᵢ²] = σ²·(n − Σᵢ P_{i,i}); each window's free
/// state removes a smooth curve from the residuals, a negative correlation at every short
/// lag that would otherwise grow Q in proportion to the record's length. `noise[c]`, where
/// given, is the expected noise σ of channel c: its σ is then judged against it (above
/// 1.5 times it is high) instead of against its kind's.
pub fn diagnose(
    coordinate: &[bool],
    residuals: &[Vec<f64>],
    sigma: &[f64],
    lags: usize,
    hat: Option<&[(Vec<f64>, f64)]>,
    noise: &[Option<f64>],
) -> Vec<ChannelDiagnostics> {
    let median_of_kind = |c: usize| -> Option<f64> {
        let kind = coordinate[c];
        let mut others: Vec<f64> = (0..coordinate.len())
            .filter(|&o| o != c && coordinate[o] == kind)
            .map(|o| sigma[o])
            .collect();
        if others.len() < 2 {
            return None;
        }
        others.sort_by(f64::total_cmp);
        Some(others[others.len() / 2])
    };
    (0..coordinate.len())
        .map(|c| {
            let e = &residuals[c];
            let h = lags.min(e.len().saturating_sub(1)).max(1);
            let expected: Vec<f64> = match hat {
                Some(hat) => {
                    let (lag, diag) = &hat[c];
                    let free = (e.len() as f64 - diag).max(1.0);
                    lag.iter().map(|s| -s / free).collect()
                }
                None => Vec::new(),
            };
            let q = ljung_box_corrected(e, h, &expected);
            let p = chi2_sf(q, h);
            let sigma_high = match noise.get(c).copied().flatten() {
                Some(n) => sigma[c] > NOISE_FACTOR * n,
                None => median_of_kind(c).is_some_and(|m| sigma[c] > OUTLIER_FACTOR * m),
            };
            ChannelDiagnostics {
                channel: c,
                sigma: sigma[c],
                ljung_box: q,
                lags: h,
                p_value: p,
                white: p >= WHITE_P,
                sigma_high,
            }
        })
        .collect()
}

/// The one-line warning for `diags`, with `names[k]` the name of the channel of
/// `diags[k]`, or None when every channel is white with a σ like its kind's (or its
/// expected noise).
pub fn warning(diags: &[ChannelDiagnostics], names: &[String]) -> Option<String> {
    let coloured: Vec<&str> = diags
        .iter()
        .zip(names)
        .filter(|(d, _)| !d.white)
        .map(|(_, n)| n.as_str())
        .collect();
    let high: Vec<&str> = diags
        .iter()
        .zip(names)
        .filter(|(d, _)| d.sigma_high)
        .map(|(_, n)| n.as_str())
        .collect();
    if coloured.is_empty() && high.is_empty() {
        return None;
    }
    let mut what = Vec::new();
    if !coloured.is_empty() {
        what.push(format!(
            "the residuals of {} are not white (Ljung-Box p < {WHITE_P})",
            coloured.join(", ")
        ));
    }
    if !high.is_empty() {
        what.push(format!(
            "the residual sigma of {} is far above the others' (or its --noise)",
            high.join(", ")
        ));
    }
    Some(format!(
        "{}: the model does not fit the data to the noise; usual causes: the wrong input \
         hold (try the other --inputs), a delay between the recorded and the applied torque, \
         a bias on a channel, a parameter held fixed at a wrong value; the standard errors \
         that assume white residuals are optimistic (see robust_std_error)",
        what.join(" and ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_survival_matches_tabulated_values() {
        // scipy.stats.chi2.sf (scipy 1.17.1); P(χ²_2 > x) = e^(−x/2).
        for (x, k, p) in [
            (3.841_458_820_694_124, 1, 0.049_999_999_999_999_89),
            (18.307_038_053_275_146, 10, 0.050_000_000_000_000_05),
            (30.577_914_166_892_5, 15, 0.009_999_999_999_999_97),
            (45.314_746_671_553_27, 20, 0.000_999_999_983_255_006_2),
            (7.0, 2, (-3.5f64).exp()),
            (0.5, 15, 0.999_999_998_255_359_9),
        ] {
            let got = chi2_sf(x, k);
            assert!((got - p).abs() < 1e-12 * p, "χ²_{k} at {x}: {got} vs {p}");
        }
        assert!((ln_gamma(10.0) - 362_880f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
    }

    #[test]
    fn ljung_box_tells_white_from_coloured() {
        let mut s = 0x2545_F491_4F6C_DD1Du64;
        let mut uniform = || {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let white: Vec<f64> = (0..2000).map(|_| uniform()).collect();
        let p = chi2_sf(ljung_box(&white, 15), 15);
        assert!(p > 0.01, "white noise: p = {p}");
        // AR(1) with coefficient 0.5.
        let mut prev = 0.0;
        let red: Vec<f64> = white
            .iter()
            .map(|w| {
                prev = 0.5 * prev + w;
                prev
            })
            .collect();
        let p = chi2_sf(ljung_box(&red, 15), 15);
        assert!(p < 1e-10, "AR(1): p = {p}");
    }
}
