//! Sampling helpers for plotting the scattering lobes (`nalu lobes`): an exact grid of angles,
//! a curve's peak, and the luminance that gives a chromatic lobe one plotted value.

/// Rec. 709 luminance weights of linear RGB: one number per chromatic lobe for the plot. They
/// sum to 1, so an achromatic lobe (R) keeps its value.
pub const LUMA: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Luminance of a linear RGB value.
pub fn luminance(rgb: [f64; 3]) -> f64 {
    rgb.iter().zip(LUMA).map(|(c, w)| c * w).sum()
}

/// `lo, lo + step, ..., hi` (hi included when it is a whole number of steps away), each computed
/// as `lo + k · step` so no rounding accumulates along the grid.
pub fn grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(step > 0.0 && hi >= lo) {
        return Vec::new();
    }
    let count = ((hi - lo) / step + 1e-9).floor() as usize + 1;
    (0..count).map(|k| lo + k as f64 * step).collect()
}

/// The sample with the largest finite value, `(x, y)`; the first one on ties (a flat top reports
/// its start). `None` when no value is finite.
pub fn peak(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|p| p.1.is_finite())
        .fold(None, |best, p| match best {
            Some(b) if b.1 >= p.1 => Some(b),
            _ => Some(p),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_includes_both_ends_without_drift() {
        assert_eq!(grid(-1.0, 1.0, 0.5), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        let g = grid(-90.0, 90.0, 0.25);
        assert_eq!(g.len(), 721);
        assert_eq!((g[0], g[360], g[720]), (-90.0, 0.0, 90.0));
        // The default R shift is a sample (the peak check relies on it).
        assert!(g.contains(&-7.5) && g.contains(&3.75) && g.contains(&11.25));
        assert!(grid(1.0, 0.0, 0.5).is_empty() && grid(0.0, 1.0, 0.0).is_empty());
    }

    #[test]
    fn luminance_of_grey_is_the_grey_value() {
        assert!((luminance([0.3; 3]) - 0.3).abs() < 1e-15);
    }

    #[test]
    fn peak_by_hand() {
        let pts = [(0.0, 1.0), (1.0, 3.0), (2.0, f64::NAN), (3.0, 3.0), (4.0, 2.0)];
        // NaN is skipped; of the two 3.0 samples the first wins.
        assert_eq!(peak(&pts), Some((1.0, 3.0)));
        assert_eq!(peak(&[(5.0, -2.0), (6.0, -1.0)]), Some((6.0, -1.0)));
        assert_eq!(peak(&[(0.0, f64::INFINITY), (1.0, 0.0)]), Some((1.0, 0.0)));
        assert_eq!(peak(&[]), None);
    }
}
