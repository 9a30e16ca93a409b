//! The text form of a fault scenario: terms joined by `+`, each `BODY[@TIMING]`.

use super::spec::{
    FaultParseError, FaultSpec, SensorFault, MASK_NAMES, MAX_FAULT_METRES,
    MAX_INTERMITTENT_FRACTION, MOTOR_NAMES, N_SENSORS, SENSOR_NAMES,
};
use super::timing::FaultTiming;

impl FaultSpec {
    /// Parses a scenario name (see the module documentation of [`crate::faults`]).
    pub fn parse(text: &str) -> Result<Self, FaultParseError> {
        parse_spec(text)
    }
}

/// Parses a whole scenario (see [`FaultSpec::parse`]).
fn parse_spec(text: &str) -> Result<FaultSpec, FaultParseError> {
    let err = |reason: String| FaultParseError {
        given: text.to_string(),
        reason,
        masks: MASK_NAMES.join(", "),
    };
    let mut spec = FaultSpec::healthy();
    let text_trim = text.trim();
    if text_trim == "none" {
        return Ok(spec);
    }
    if text_trim.is_empty() {
        return Err(err("empty scenario".into()));
    }
    let mut set_sensors = [false; N_SENSORS];
    let mut set_motors = [false; 2];
    for term in text_trim.split('+') {
        let in_term = |reason: String| err(format!("in term `{term}`: {reason}"));
        let (body, timing) = match term.split_once('@') {
            Some((b, t)) => (b, FaultTiming::parse(t).map_err(in_term)?),
            None => (term, FaultTiming::ALWAYS),
        };
        for target in apply_term(&mut spec, body, timing).map_err(in_term)? {
            let taken = match target {
                Target::Sensor(i) => &mut set_sensors[i],
                Target::Motor(i) => &mut set_motors[i],
            };
            if std::mem::replace(taken, true) {
                return Err(in_term("a second fault on the same sensor or motor".into()));
            }
        }
    }
    if all_dead_at_once(&spec) {
        return Err(err("at least one sensor must work at every step".into()));
    }
    Ok(spec)
}

/// Whether the three sensors can all be untrustworthy at one step (random onsets are
/// taken to overlap anything).
fn all_dead_at_once(spec: &FaultSpec) -> bool {
    if !spec.sensors.iter().all(SensorFault::is_untrustworthy) {
        return false;
    }
    let mut start = 0u32;
    let mut end = u32::MAX;
    for t in &spec.sensor_timing {
        if t.is_random() {
            continue;
        }
        let w = t.resolve(2, &mut crate::rng::stream(0, &[]));
        start = start.max(w.start);
        end = end.min(w.end);
    }
    start < end
}

/// What a term set.
enum Target {
    Sensor(usize),
    Motor(usize),
}

fn sensor_index(name: &str) -> Result<usize, String> {
    SENSOR_NAMES
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| format!("`{name}` is not a sensor (right, front, left)"))
}

fn set_sensor(spec: &mut FaultSpec, i: usize, fault: SensorFault, timing: FaultTiming) {
    spec.sensors[i] = fault;
    spec.sensor_timing[i] = timing;
}

/// Sets what one term says; returns the sensors or motors it set.
fn apply_term(
    spec: &mut FaultSpec,
    term: &str,
    timing: FaultTiming,
) -> Result<Vec<Target>, String> {
    match term {
        "sides" => {
            set_sensor(spec, 0, SensorFault::Dead, timing);
            set_sensor(spec, 2, SensorFault::Dead, timing);
            return Ok(vec![Target::Sensor(0), Target::Sensor(2)]);
        }
        "right" | "front" | "left" => {
            let i = sensor_index(term)?;
            set_sensor(spec, i, SensorFault::Dead, timing);
            return Ok(vec![Target::Sensor(i)]);
        }
        _ => {}
    }
    let (kind, rest) = term
        .split_once(':')
        .ok_or_else(|| format!("`{term}` is neither a mask name nor KIND:TARGET"))?;
    let (target, value) = match rest.split_once('=') {
        Some((t, v)) => {
            let v = v
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{v}` is not a number"))?;
            (t, Some(v))
        }
        None => (rest, None),
    };
    if kind == "motor" {
        let Some(i) = MOTOR_NAMES.iter().position(|n| *n == target) else {
            return Err(format!("`{target}` is not a motor (left, right)"));
        };
        let gain = need(kind, target, value)?;
        if !(0.0..=1.0).contains(&gain) {
            return Err(format!("motor gain must be in [0, 1], got {gain}"));
        }
        spec.motor_gains[i] = gain;
        spec.motor_timing[i] = timing;
        return Ok(vec![Target::Motor(i)]);
    }
    let i = sensor_index(target)?;
    let fault = sensor_fault(kind, target, value)?;
    set_sensor(spec, i, fault, timing);
    Ok(vec![Target::Sensor(i)])
}

fn need(kind: &str, target: &str, v: Option<f64>) -> Result<f64, String> {
    v.ok_or_else(|| format!("`{kind}` needs a value: {kind}:{target}=VALUE"))
}

/// Checks `lo ≤ v ≤ hi` for the value of a `what`.
fn within(v: f64, lo: f64, hi: f64, what: &str, unit: &str) -> Result<f64, String> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{what} must be in [{lo}, {hi}]{unit}, got {v}"))
    }
}

fn sensor_fault(kind: &str, target: &str, value: Option<f64>) -> Result<SensorFault, String> {
    let value_of = |lo: f64, hi: f64, what: &str, unit: &str| {
        within(need(kind, target, value)?, lo, hi, what, unit)
    };
    let no_value = |fault: SensorFault| match value {
        Some(_) => Err(format!("`{kind}` takes no value: {kind}:{target}")),
        None => Ok(fault),
    };
    // Readings are metres; stuck readings, noise and bias beyond MAX_FAULT_METRES are typos.
    let m = MAX_FAULT_METRES;
    Ok(match kind {
        "dead" => no_value(SensorFault::Dead)?,
        "freeze" => no_value(SensorFault::Freeze)?,
        "stuck" => SensorFault::Stuck {
            value: value_of(0.0, m, "a stuck reading", " m")?,
        },
        "noise" => SensorFault::Noise {
            sigma: value_of(0.0, m, "a noise σ", " m")?,
        },
        "dropout" => SensorFault::Dropout {
            probability: value_of(0.0, 1.0, "a dropout probability", "")?,
        },
        "intermittent" => SensorFault::Intermittent {
            fraction: value_of(0.0, MAX_INTERMITTENT_FRACTION, "an intermittent fraction", "")?,
        },
        "bias" => SensorFault::Bias {
            offset: value_of(-m, m, "a bias", " m")?,
        },
        "drift" => SensorFault::Drift {
            rate: value_of(-m, m, "a drift", " m per step")?,
        },
        "scale" => SensorFault::Scale {
            factor: value_of(0.0, 10.0, "a scale factor", "")?,
        },
        other => {
            return Err(format!(
                "unknown fault kind `{other}` (dead, stuck, freeze, noise, dropout, intermittent, bias, drift, scale, motor)"
            ))
        }
    })
}
