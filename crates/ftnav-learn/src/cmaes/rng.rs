//! The random source: a ChaCha8 generator whose position can be saved and
//! restored exactly (rand_chacha's own serde support is not enabled here).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// A serializable snapshot of a ChaCha8 generator: key, stream and word position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct RngState {
    /// The 32-byte ChaCha key.
    seed: [u8; 32],
    /// The stream (nonce).
    stream: u64,
    /// High 64 bits of the 68-bit word position.
    word_pos_hi: u64,
    /// Low 64 bits of the word position.
    word_pos_lo: u64,
}

impl RngState {
    /// Captures `rng`'s exact position.
    pub(crate) fn capture(rng: &ChaCha8Rng) -> Self {
        let pos = rng.get_word_pos();
        Self {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos_hi: (pos >> 64) as u64,
            word_pos_lo: pos as u64,
        }
    }

    /// Rebuilds a generator that continues exactly where the captured one was.
    pub(crate) fn restore(&self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos((u128::from(self.word_pos_hi) << 64) | u128::from(self.word_pos_lo));
        rng
    }
}

/// Fills `out` with independent N(0, 1) draws, in order.
pub(crate) fn fill_standard_normal(rng: &mut ChaCha8Rng, out: &mut [f64]) {
    for v in out {
        *v = StandardNormal.sample(rng);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn restore_continues_the_same_stream() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        // Stop at an odd word position, mid-block.
        let mut buf = vec![0.0; 37];
        fill_standard_normal(&mut rng, &mut buf);
        let _: u32 = rng.random();
        let state = RngState::capture(&rng);
        let json = serde_json::to_string(&state).unwrap();
        let back: RngState = serde_json::from_str(&json).unwrap();
        assert_eq!(back, state);
        let mut copy = back.restore();
        let a: Vec<f64> = (0..100).map(|_| rng.random::<f64>()).collect();
        let b: Vec<f64> = (0..100).map(|_| copy.random::<f64>()).collect();
        assert_eq!(a, b);
    }

    #[test]
    fn different_seeds_give_different_normals() {
        let mut a = vec![0.0; 8];
        let mut b = vec![0.0; 8];
        fill_standard_normal(&mut ChaCha8Rng::seed_from_u64(1), &mut a);
        fill_standard_normal(&mut ChaCha8Rng::seed_from_u64(2), &mut b);
        assert_ne!(a, b);
    }
}
