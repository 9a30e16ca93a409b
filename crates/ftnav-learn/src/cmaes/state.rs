//! Serialization of the whole optimiser state and bit-exact resume.
//!
//! A [`Cmaes`] serializes as `{"format": 1, "rng": …, "core": …}`. `core`
//! holds the options, mean, σ, both paths, counters, best so far, fitness
//! history and the covariance (the diagonal in separable mode; the packed
//! lower triangle of C plus B, D in full mode, so O(n²) numbers). `rng` is
//! the generator position *before* the pending population was drawn (or the
//! live position if none is pending): on resume the pending population is
//! drawn again, identically. Strategy parameters and buffers are recomputed.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::rng::RngState;
use super::{Cmaes, CmaesError, Core, Covariance, Mode};

/// Most numbers λ × n of a restored optimiser's sample buffers (three buffers of 512 MiB).
const MAX_SAMPLE_VALUES: usize = 1 << 26;

/// Version tag of the serialized layout.
const FORMAT: u32 = 1;

#[derive(Serialize)]
struct SnapshotRef<'a> {
    format: u32,
    rng: RngState,
    core: &'a Core,
}

#[derive(Deserialize)]
struct Snapshot {
    format: u32,
    rng: RngState,
    core: Core,
}

impl Serialize for Cmaes {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let rng = if self.core.pending {
            self.sample_start
        } else {
            RngState::capture(&self.rng)
        };
        SnapshotRef {
            format: FORMAT,
            rng,
            core: &self.core,
        }
        .serialize(ser)
    }
}

impl<'de> Deserialize<'de> for Cmaes {
    fn deserialize<D: Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
        let snap = Snapshot::deserialize(de)?;
        Cmaes::from_snapshot(snap).map_err(D::Error::custom)
    }
}

impl Cmaes {
    fn from_snapshot(snap: Snapshot) -> Result<Self, CmaesError> {
        if snap.format != FORMAT {
            return Err(corrupt(format!("unknown format {}", snap.format)));
        }
        check_core(&snap.core)?;
        let mut es = Cmaes::assemble(snap.core, snap.rng.restore());
        if es.core.pending {
            es.sample();
        }
        Ok(es)
    }
}

fn corrupt(msg: impl Into<String>) -> CmaesError {
    CmaesError::CorruptState(msg.into())
}

/// Cross-checks every length and invariant of a deserialized core.
fn check_core(core: &Core) -> Result<(), CmaesError> {
    core.options.validate()?;
    let n = core.options.dim;
    let lambda = core.options.lambda();
    for (name, v) in [
        ("mean", &core.mean),
        ("p_sigma", &core.p_sigma),
        ("p_c", &core.p_c),
    ] {
        if v.len() != n {
            return Err(corrupt(format!(
                "`{name}` has length {}, expected {n}",
                v.len()
            )));
        }
    }
    if !(core.sigma.is_finite() && core.sigma > 0.0) {
        return Err(corrupt("sigma must be finite and > 0"));
    }
    if core.best.as_ref().is_some_and(|b| b.x.len() != n) {
        return Err(corrupt("best solution has the wrong length"));
    }
    // The sample buffers hold λ × n numbers each: bound them before they are allocated.
    if n.saturating_mul(lambda) > MAX_SAMPLE_VALUES {
        return Err(corrupt(format!(
            "population {lambda} × dimension {n} is above the limit of {MAX_SAMPLE_VALUES} sampled numbers"
        )));
    }
    if core.generation.checked_mul(lambda as u64) != Some(core.evaluations) {
        return Err(corrupt("evaluation count does not match generation × λ"));
    }
    core.history.check(n, lambda).map_err(corrupt)?;
    match (&core.cov, core.options.mode) {
        (Covariance::Separable(c), Mode::Separable) => c.check(n).map_err(corrupt),
        (Covariance::Full(c), Mode::Full) => c.check(n).map_err(corrupt),
        _ => Err(corrupt("covariance kind does not match `mode`")),
    }
}

#[cfg(test)]
mod tests {
    use super::super::CmaesOptions;
    use super::*;

    fn step(es: &mut Cmaes) {
        let n = es.dim();
        let fitness: Vec<f64> = es
            .ask()
            .chunks_exact(n)
            .map(|x| {
                x.iter()
                    .enumerate()
                    .map(|(i, v)| (i + 1) as f64 * v * v)
                    .sum()
            })
            .collect();
        es.tell(&fitness).unwrap();
    }

    #[test]
    fn json_round_trip_preserves_the_state() {
        for mode in [Mode::Separable, Mode::Full] {
            let opts = CmaesOptions {
                mode,
                seed: 3,
                ..CmaesOptions::new(6)
            };
            let mut es = Cmaes::new(opts, &[0.5; 6]).unwrap();
            for _ in 0..7 {
                step(&mut es);
            }
            let json = serde_json::to_string(&es).unwrap();
            let back: Cmaes = serde_json::from_str(&json).unwrap();
            assert_eq!(serde_json::to_string(&back).unwrap(), json);
            assert_eq!(back.mean(), es.mean());
            assert_eq!(back.sigma().to_bits(), es.sigma().to_bits());
            assert_eq!(back.best(), es.best());
            assert_eq!(back.generation(), 7);
            assert_eq!(back.evaluations(), es.evaluations());
        }
    }

    #[test]
    fn pending_population_is_redrawn_identically() {
        let opts = CmaesOptions {
            mode: Mode::Full,
            seed: 9,
            ..CmaesOptions::new(5)
        };
        let mut es = Cmaes::new(opts, &[0.0; 5]).unwrap();
        step(&mut es);
        let pop = es.ask().to_vec();
        let mut back: Cmaes = serde_json::from_str(&serde_json::to_string(&es).unwrap()).unwrap();
        assert_eq!(back.population(), Some(pop.as_slice()));
        // Telling both the same fitness leaves them in the same state.
        let fitness: Vec<f64> = (0..es.lambda()).map(|k| ((k * 7) % 5) as f64).collect();
        es.tell(&fitness).unwrap();
        back.tell(&fitness).unwrap();
        step(&mut es);
        step(&mut back);
        assert_eq!(
            serde_json::to_string(&back).unwrap(),
            serde_json::to_string(&es).unwrap()
        );
    }

    #[test]
    fn corrupt_states_are_rejected() {
        let es = Cmaes::new(CmaesOptions::new(4), &[0.0; 4]).unwrap();
        let json = serde_json::to_string(&es).unwrap();
        let bad = [
            json.replace("\"format\":1", "\"format\":2"),
            json.replace("\"mode\":\"separable\"", "\"mode\":\"full\""),
            json.replace("\"mean\":[0.0,0.0,0.0,0.0]", "\"mean\":[0.0,0.0,0.0]"),
            json.replace("\"evaluations\":0", "\"evaluations\":3"),
            json.replace("\"dim\":4", "\"dim\":0"),
        ];
        for (i, text) in bad.iter().enumerate() {
            assert_ne!(text, &json, "case {i} did not change the text");
            assert!(
                serde_json::from_str::<Cmaes>(text).is_err(),
                "case {i} accepted"
            );
        }
    }
}
