//! C literals: `float` constants that equal `(float)` of the f64 weight, and a stable hash
//! of the weights for the generated files' provenance line.

/// The C literal of `(float)w`: the shortest decimal that parses back to the same `f32`,
/// in exponent form with an `f` suffix (`-6.4234018e0f`), so a C compiler reads exactly the
/// `f32` nearest to the `f64` weight.
pub fn c_float(w: f64) -> String {
    let f = w as f32;
    assert!(
        f.is_finite(),
        "weights are finite (checked when the policy file is loaded)"
    );
    format!("{f:e}f")
}

/// FNV-1a (64 bit) over the little-endian bytes of the weights: a short fingerprint that
/// ties generated files to the policy they came from.
pub fn weights_fingerprint(weights: &[f64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in weights {
        for b in w.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_parse_back_to_the_same_f32() {
        for w in [
            0.0,
            -0.0,
            1.0,
            -6.423401907047304,
            1e-30,
            3.4e38,
            0.1,
            12.54028677010845,
            -1.2345678901234e-7,
        ] {
            let lit = c_float(w);
            let text = lit.strip_suffix('f').unwrap();
            let back: f32 = text.parse().unwrap();
            assert_eq!(back.to_bits(), (w as f32).to_bits(), "{w} -> {lit}");
        }
    }

    #[test]
    fn literals_are_c_floating_constants() {
        // An integer-valued weight still needs a decimal exponent to be a float constant.
        assert_eq!(c_float(1.0), "1e0f");
        assert_eq!(c_float(-2.5), "-2.5e0f");
    }

    #[test]
    fn the_fingerprint_changes_with_any_weight() {
        let a = weights_fingerprint(&[1.0, 2.0]);
        assert_ne!(a, weights_fingerprint(&[1.0, 2.000_000_000_000_001]));
        assert_ne!(a, weights_fingerprint(&[2.0, 1.0]));
        assert_eq!(a, weights_fingerprint(&[1.0, 2.0]));
    }
}
