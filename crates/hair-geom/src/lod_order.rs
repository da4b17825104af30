//! Level-of-detail order of the render hairs: the frame's strand level of detail
//! (`hair_render::strand_lod`) draws the first K of them when they are thinner than a pixel, so
//! every prefix has to spread over the scalp as the whole groom does.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Reorders `hairs`, laid out triangle by triangle (`counts[t]` hairs of triangle `t`, in the
/// order they were drawn at random inside it), so that every prefix spreads over the triangles
/// by their counts: hair `i` of triangle `t` gets the key `(i + u_t) / counts[t]` with `u_t`
/// uniform in [0, 1) from `seed`, and the hairs are sorted by key (ties by position). The
/// prefix up to key `k` holds within one of `k counts[t]` of every triangle's hairs (the jitter
/// `u_t` deciding which triangles take the odd one), and a prefix of `f N` hairs ends at a key
/// close to `f`: within 1.5 hairs of `f counts[t]` in the tests.
pub fn lod_order<T>(hairs: Vec<T>, counts: &[usize], seed: u64) -> Vec<T> {
    debug_assert_eq!(counts.iter().sum::<usize>(), hairs.len());
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x6c6f_645f_6f72_6472);
    let mut keys = Vec::with_capacity(hairs.len());
    for &c in counts {
        let u: f64 = rng.gen();
        keys.extend((0..c).map(|i| (i as f64 + u) / c as f64));
    }
    let mut order: Vec<usize> = (0..hairs.len()).collect();
    order.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
    let mut slots: Vec<Option<T>> = hairs.into_iter().map(Some).collect();
    order.into_iter().filter_map(|k| slots[k].take()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_prefix_holds_its_share_of_every_triangle() {
        let counts: Vec<usize> = (0..300).map(|t| 1 + (t * 7919) % 9).collect();
        let hairs: Vec<usize> = counts
            .iter()
            .enumerate()
            .flat_map(|(t, &c)| std::iter::repeat_n(t, c))
            .collect();
        let n = hairs.len();
        let ordered = lod_order(hairs.clone(), &counts, 5);
        let mut sorted = ordered.clone();
        sorted.sort();
        assert_eq!(sorted, hairs, "a permutation");
        let mut held = vec![0usize; counts.len()];
        let mut worst = 0.0f64;
        for (k, &t) in ordered.iter().enumerate() {
            held[t] += 1;
            let f = (k + 1) as f64 / n as f64;
            for (h, &c) in held.iter().zip(&counts) {
                worst = worst.max((*h as f64 - f * c as f64).abs());
            }
        }
        println!(
            "{n} hairs in {} triangles: worst |held - f count| {worst:.3}",
            counts.len()
        );
        assert!(worst <= 1.5);
        assert_eq!(ordered, lod_order(hairs, &counts, 5), "deterministic");
    }
}
