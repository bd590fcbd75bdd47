//! SplitMix64 (Steele, Lea and Flood 2014; the seeding generator of the xoshiro family), used in
//! its counter form: draw k is a pure function of (seed, k). Integer arithmetic only, so a seed
//! gives the same numbers on every machine, and one wavenumber's phase does not depend on how many
//! others the band holds.

const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The k-th output of the SplitMix64 stream started at `seed`.
pub fn splitmix64(seed: u64, k: u64) -> u64 {
    let mut z = seed.wrapping_add(k.wrapping_add(1).wrapping_mul(GOLDEN_GAMMA));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The k-th draw as a number uniform on [0, 1): its top 53 bits, exactly representable.
pub fn unit(seed: u64, k: u64) -> f64 {
    (splitmix64(seed, k) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published SplitMix64 stream for seed 1234567 (Rosetta Code, "Pseudo-random
    /// numbers/Splitmix64").
    #[test]
    fn matches_the_reference_stream() {
        let expected = [6457827717110365317u64, 3203168211198807973, 9817491932198370423];
        for (k, &e) in expected.iter().enumerate() {
            assert_eq!(splitmix64(1234567, k as u64), e, "draw {k}");
        }
    }

    #[test]
    fn unit_draws_lie_in_the_half_open_interval() {
        let draws: Vec<f64> = (0..10_000).map(|k| unit(7, k)).collect();
        assert!(draws.iter().all(|u| (0.0..1.0).contains(u)));
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
    }
}
