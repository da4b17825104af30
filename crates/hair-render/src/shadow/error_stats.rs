//! Error of approximate transmittance against the exact reference.

use super::ShadowError;

/// Statistics of `approx - reference` over sample points.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorStats {
    /// Number of samples (0 for an empty groom: every figure is then 0).
    pub count: usize,
    /// Root mean square error.
    pub rms: f64,
    /// Mean signed error (positive: the approximation is too bright).
    pub bias: f64,
    /// "Worst 1 %": the mean of the largest 1 % of absolute errors (at least one sample).
    pub worst_1pct_mean_abs: f64,
    /// 99th percentile of the absolute error (nearest rank), for comparison.
    pub p99_abs: f64,
    /// Largest absolute error.
    pub max_abs: f64,
}

/// Error statistics of `approx` against `reference` (same length, one entry per sample).
pub fn error_stats(reference: &[f64], approx: &[f64]) -> Result<ErrorStats, ShadowError> {
    if reference.len() != approx.len() {
        return Err(ShadowError::LengthMismatch {
            what: "approximate transmittance",
            expected: reference.len(),
            got: approx.len(),
        });
    }
    let n = reference.len();
    if n == 0 {
        return Ok(ErrorStats::default());
    }
    let errors: Vec<f64> = approx.iter().zip(reference).map(|(a, r)| a - r).collect();
    let bias = errors.iter().sum::<f64>() / n as f64;
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt();
    let mut abs: Vec<f64> = errors.iter().map(|e| e.abs()).collect();
    abs.sort_by(|a, b| b.total_cmp(a));
    let worst = n.div_ceil(100);
    let worst_1pct_mean_abs = abs[..worst].iter().sum::<f64>() / worst as f64;
    // Nearest rank: the ceil(0.99 n)-th smallest is the (n - ceil(0.99 n) + 1)-th largest.
    let rank_from_top = n - (0.99 * n as f64).ceil() as usize;
    Ok(ErrorStats {
        count: n,
        rms,
        bias,
        worst_1pct_mean_abs,
        p99_abs: abs[rank_from_top.min(n - 1)],
        max_abs: abs[0],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_statistics() {
        // 200 samples: errors +0.1 on 100, -0.3 on 98, +1.0 on 2.
        let reference = vec![0.5; 200];
        let mut approx = vec![0.6; 100];
        approx.extend(vec![0.2; 98]);
        approx.extend([1.5, 1.5]);
        let s = error_stats(&reference, &approx).unwrap();
        let bias = (100.0 * 0.1 - 98.0 * 0.3 + 2.0 * 1.0) / 200.0;
        let rms = ((100.0 * 0.01 + 98.0 * 0.09 + 2.0 * 1.0) / 200.0_f64).sqrt();
        assert!((s.bias - bias).abs() < 1e-12, "{s:?}");
        assert!((s.rms - rms).abs() < 1e-12);
        // Worst 1 % of 200 = the two errors of 1.0; the 99th percentile is the 198th smallest.
        assert!((s.worst_1pct_mean_abs - 1.0).abs() < 1e-12);
        assert!((s.p99_abs - 0.3).abs() < 1e-12);
        assert!((s.max_abs - 1.0).abs() < 1e-12);
        assert_eq!(error_stats(&[], &[]).unwrap().count, 0);
        assert!(error_stats(&[1.0], &[]).is_err());
    }
}
