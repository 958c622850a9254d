//! A small, fast, reproducible random number generator (SplitMix64), the same on every
//! platform, so a seed fixes every number an experiment draws.

/// SplitMix64 (Steele, Lea, Flood 2014): 64-bit state, passes BigCrush, trivially seedable.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator whose stream is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Rng { state: seed ^ 0x5851_F42D_4C95_7F2D }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on `[0, 1)` with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on `[lo, hi)`.
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box–Muller; one of the pair is discarded so the stream stays simple).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform(); // (0, 1]
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// A uniform index in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// The generator as it was `draws` draws of [`Rng::next_u64`] ago: SplitMix64's state moves
    /// by a fixed increment per draw, so the stream can be stepped back exactly (used to replay
    /// the minibatch orders of an update from the checkpoint written after it).
    pub fn rewound(&self, draws: u64) -> Rng {
        Rng { state: self.state.wrapping_sub(draws.wrapping_mul(0x9E37_79B9_7F4A_7C15)) }
    }

    /// A new generator for a sub-stream, e.g. one per environment.
    pub fn fork(&mut self) -> Rng {
        Rng::new(self.next_u64())
    }
}

/// The stream as a `rand` generator, so `ndarray-rand` (`Array::random_using`) and
/// `rand_distr` draw from the same seeded, serialisable state.
impl ndarray_rand::rand::RngCore for Rng {
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }
    fn next_u64(&mut self) -> u64 {
        Rng::next_u64(self)
    }
    fn fill_bytes(&mut self, dst: &mut [u8]) {
        for chunk in dst.chunks_mut(8) {
            let bytes = Rng::next_u64(self).to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rewound_stream_repeats_its_draws() {
        let mut a = Rng::new(7);
        let start = a.clone();
        let first: Vec<u64> = (0..5).map(|_| a.next_u64()).collect();
        assert_eq!(a.rewound(5), start);
        let mut b = a.rewound(5);
        assert_eq!((0..5).map(|_| b.next_u64()).collect::<Vec<_>>(), first);
    }

    #[test]
    fn same_seed_same_stream_and_moments_are_right() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        assert!((0..100).all(|_| a.next_u64() == b.next_u64()));
        let mut r = Rng::new(1);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.02, "{mean} {var}");
        let u: Vec<f64> = (0..n).map(|_| r.uniform_in(-0.1, 0.1)).collect();
        assert!(u.iter().all(|&x| (-0.1..0.1).contains(&x)));
    }
}
