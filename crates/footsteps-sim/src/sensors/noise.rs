//! A small, fast generator for per-beam noise: xoshiro256** seeded from the sensor's
//! ChaCha stream once per scan. ChaCha keeps the streams independent and reproducible;
//! this keeps the 1200 normal draws of a scan cheap. Same seed, same numbers, on every
//! platform (only 64-bit integer arithmetic).

use rand::{Rng, RngCore};

/// xoshiro256** (Blackman and Vigna), from its published definition.
#[derive(Debug, Clone)]
pub(crate) struct BeamNoise {
    s: [u64; 4],
}

impl BeamNoise {
    /// A generator seeded from `parent`.
    pub(crate) fn from_rng(parent: &mut impl Rng) -> Self {
        let mut s = [0u64; 4];
        for v in &mut s {
            *v = parent.random();
        }
        // The all-zero state is the one fixed point of the generator.
        if s == [0; 4] {
            s[0] = 1;
        }
        Self { s }
    }
}

impl RngCore for BeamNoise {
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }

    fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    fn fill_bytes(&mut self, dst: &mut [u8]) {
        for chunk in dst.chunks_mut(8) {
            let v = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_generator_is_uniform_and_reproducible() {
        let mut parent = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut a = BeamNoise::from_rng(&mut parent.clone());
        let mut b = BeamNoise::from_rng(&mut parent);
        let xs: Vec<f64> = (0..20_000).map(|_| a.random::<f64>()).collect();
        let ys: Vec<f64> = (0..20_000).map(|_| b.random::<f64>()).collect();
        assert_eq!(xs, ys);
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            (mean - 0.5).abs() < 0.01 && (var - 1.0 / 12.0).abs() < 0.003,
            "{mean} {var}"
        );
        // Consecutive outputs are uncorrelated.
        let corr: f64 = xs
            .windows(2)
            .map(|w| (w[0] - 0.5) * (w[1] - 0.5))
            .sum::<f64>()
            / (xs.len() as f64 * var);
        assert!(corr.abs() < 0.03, "{corr}");
    }
}
