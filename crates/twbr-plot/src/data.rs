//! Preparing data for a figure.

/// Indices of at most about `max` of `n` rows: every k-th row, the last row always
/// included (so at most `max + 1`).
pub fn thin(n: usize, max: usize) -> Vec<usize> {
    let stride = n.div_ceil(max.max(1)).max(1);
    let mut rows: Vec<usize> = (0..n).step_by(stride).collect();
    if n > 0 && (n - 1) / stride * stride != n - 1 {
        rows.push(n - 1);
    }
    rows
}

/// The range of `values`, widened by `pad` of its width on each side (by 1 on each side
/// when all values are equal); (−1, 1) when there is none or one is infinite. NaN is
/// ignored.
pub fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo { pad * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_keeps_the_last_row() {
        assert_eq!(thin(0, 10), Vec::<usize>::new());
        assert_eq!(thin(5, 10), vec![0, 1, 2, 3, 4]);
        assert_eq!(thin(10, 4), vec![0, 3, 6, 9]);
        assert_eq!(thin(11, 4), vec![0, 3, 6, 9, 10]);
    }

    #[test]
    fn padded_range_of_degenerate_data() {
        assert_eq!(padded_range([0.0, 10.0].into_iter(), 0.1), (-1.0, 11.0));
        assert_eq!(padded_range([2.0].into_iter(), 0.1), (1.0, 3.0));
        assert_eq!(padded_range(std::iter::empty(), 0.1), (-1.0, 1.0));
        assert_eq!(padded_range([0.0, f64::NAN].into_iter(), 0.1), (-1.0, 1.0));
    }
}
