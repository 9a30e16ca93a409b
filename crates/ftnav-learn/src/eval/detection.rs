//! How well the online fault detector did over an evaluation: per (policy, fault), pooled
//! over the episodes and sensors the measure applies to.
//!
//! - **Faulty sensors** are those with an untrustworthy fault in the scenario (dead, stuck,
//!   frozen, dropout, intermittent; [`SensorFault::is_untrustworthy`]). An (episode,
//!   sensor) pair counts when the fault acted and the episode lasted at least
//!   [`MIN_STEPS_PAST_ONSET`] policy steps past its onset (the episode's last step
//!   included, collision or not). `flagged_fraction` is the share of those pairs in which
//!   the detector stopped trusting the sensor while the fault acted; `delay_readings` is
//!   the number of the sensor's faulty readings before the first flagged one (0: flagged
//!   at the fault's first reading), median and 90th percentile over the flagged pairs.
//! - **Healthy sensors** are those with no fault at all in the scenario:
//!   `false_alarms_per_1000` is the number of their readings at which the detector did not
//!   trust them, per 1,000 of their readings. Degraded sensors (noise, bias, drift, scale)
//!   are reported apart (`degraded_flagged_per_1000`): flagging them is neither a miss nor
//!   a false alarm.

use super::episode::EpisodeRecord;
use ftnav_sim::faults::{FaultSpec, SensorFault, N_SENSORS};
use serde::{Deserialize, Serialize};

/// Steps an episode must last past a fault's onset for its detection to count.
pub const MIN_STEPS_PAST_ONSET: u32 = 5;

/// Median and 90th percentile (nearest rank) of a delay, in readings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DelayReadings {
    /// Median.
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
}

/// Detection measured over one (policy, fault); `None` where nothing was there to measure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DetectionSummary {
    /// (episode, faulty sensor) pairs that count (see the module documentation).
    pub faulty_pairs: u32,
    /// Share of those pairs in which the sensor was flagged while its fault acted.
    pub flagged_fraction: Option<f64>,
    /// Faulty readings before the first flag, over the flagged pairs.
    pub delay_readings: Option<DelayReadings>,
    /// Readings of sensors with no fault in the scenario.
    pub healthy_readings: u64,
    /// Of those, flagged readings per 1,000.
    pub false_alarms_per_1000: Option<f64>,
    /// Flagged readings per 1,000 of the sensors with a degrading fault (noise, bias,
    /// drift, scale).
    pub degraded_flagged_per_1000: Option<f64>,
}

/// The nearest-rank `q`-quantile of sorted values (`q` in (0, 1]).
fn nearest_rank(sorted: &[u32], q: f64) -> f64 {
    let n = sorted.len();
    let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
    f64::from(sorted[rank - 1])
}

impl DetectionSummary {
    /// Summarises the episodes of one scenario.
    pub fn of(spec: &FaultSpec, episodes: &[EpisodeRecord]) -> Self {
        Self::pooled([(spec, episodes)])
    }

    /// Summarises the episodes of several scenarios together (for example every scenario
    /// of one fault kind), each with its spec.
    pub fn pooled<'a>(
        parts: impl IntoIterator<Item = (&'a FaultSpec, &'a [EpisodeRecord])>,
    ) -> Self {
        let mut pairs = 0u32;
        let mut flagged_pairs = 0u32;
        let mut delays = Vec::new();
        let (mut healthy_readings, mut false_alarms) = (0u64, 0u64);
        let (mut degraded_readings, mut degraded_flagged) = (0u64, 0u64);
        for (spec, episodes) in parts {
            for e in episodes {
                let steps_done = e.steps_survived + u32::from(e.collided);
                for i in 0..N_SENSORS {
                    let d = &e.detection[i];
                    let fault = spec.sensors[i];
                    if fault == SensorFault::None {
                        healthy_readings += u64::from(d.readings);
                        false_alarms += u64::from(d.flagged);
                    } else if fault.is_untrustworthy() {
                        let Some(onset) = d.onset_step else { continue };
                        if steps_done < onset + MIN_STEPS_PAST_ONSET {
                            continue;
                        }
                        pairs += 1;
                        if let Some(delay) = d.flag_delay {
                            flagged_pairs += 1;
                            delays.push(delay);
                        }
                    } else {
                        degraded_readings += u64::from(d.readings);
                        degraded_flagged += u64::from(d.flagged);
                    }
                }
            }
        }
        delays.sort_unstable();
        let per_1000 = |k: u64, n: u64| (n > 0).then(|| 1000.0 * k as f64 / n as f64);
        DetectionSummary {
            faulty_pairs: pairs,
            flagged_fraction: (pairs > 0).then(|| f64::from(flagged_pairs) / f64::from(pairs)),
            delay_readings: (!delays.is_empty()).then(|| DelayReadings {
                median: nearest_rank(&delays, 0.5),
                p90: nearest_rank(&delays, 0.9),
            }),
            healthy_readings,
            false_alarms_per_1000: per_1000(false_alarms, healthy_readings),
            degraded_flagged_per_1000: per_1000(degraded_flagged, degraded_readings),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftnav_sim::detect::SensorDetection;

    fn episode(steps: u32, collided: bool, det: [SensorDetection; 3]) -> EpisodeRecord {
        EpisodeRecord {
            maze_seed: 0,
            index: 0,
            seed: 0,
            start: Default::default(),
            steps_survived: steps,
            steps_total: 60,
            collided,
            seconds_survived: 0.0,
            distance: 0.0,
            coverage_cells: 0,
            map_cells: 0,
            net_displacement: 0.0,
            episode_return: 0.0,
            detection: det,
        }
    }

    fn healthy(readings: u32, flagged: u32) -> SensorDetection {
        SensorDetection {
            readings,
            flagged,
            ..SensorDetection::default()
        }
    }

    fn faulty(onset: u32, delay: Option<u32>) -> SensorDetection {
        SensorDetection {
            readings: 100,
            flagged: 90,
            faulty_readings: 90,
            onset_step: Some(onset),
            flag_delay: delay,
        }
    }

    #[test]
    fn pools_faulty_pairs_that_last_past_onset_and_healthy_readings() {
        let spec = FaultSpec::parse("dead:front+noise:left=0.1").unwrap();
        let eps = [
            episode(
                60,
                false,
                [healthy(240, 0), faulty(0, Some(1)), healthy(240, 24)],
            ),
            episode(
                10,
                true,
                [healthy(40, 1), faulty(0, Some(3)), healthy(40, 0)],
            ),
            // Ends 4 steps after onset (the collision step included): not counted.
            episode(3, true, [healthy(16, 0), faulty(0, None), healthy(16, 0)]),
            episode(
                60,
                false,
                [healthy(240, 1), faulty(0, None), healthy(240, 0)],
            ),
        ];
        let s = DetectionSummary::of(&spec, &eps);
        assert_eq!(s.faulty_pairs, 3);
        assert!((s.flagged_fraction.unwrap() - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(
            s.delay_readings,
            Some(DelayReadings {
                median: 1.0,
                p90: 3.0
            })
        );
        assert_eq!(s.healthy_readings, 240 + 40 + 16 + 240);
        assert!((s.false_alarms_per_1000.unwrap() - 2000.0 / 536.0).abs() < 1e-9);
        assert!((s.degraded_flagged_per_1000.unwrap() - 24000.0 / 536.0).abs() < 1e-9);
    }

    #[test]
    fn pooling_two_scenarios_counts_each_sensor_by_its_own_spec() {
        let front = FaultSpec::parse("dead:front").unwrap();
        let left = FaultSpec::parse("dead:left").unwrap();
        let a = [episode(
            60,
            false,
            [healthy(100, 0), faulty(0, Some(2)), healthy(100, 1)],
        )];
        let b = [episode(
            60,
            false,
            [healthy(100, 0), healthy(100, 0), faulty(0, Some(4))],
        )];
        let s = DetectionSummary::pooled([(&front, &a[..]), (&left, &b[..])]);
        assert_eq!(s.faulty_pairs, 2);
        assert_eq!(s.flagged_fraction, Some(1.0));
        assert_eq!(s.delay_readings.unwrap().median, 2.0);
        assert_eq!(s.delay_readings.unwrap().p90, 4.0);
        // Healthy: right and left of `a`, right and front of `b`.
        assert_eq!(s.healthy_readings, 400);
        assert_eq!(s.false_alarms_per_1000, Some(2.5));
    }

    #[test]
    fn nothing_to_measure_is_none() {
        let s = DetectionSummary::of(&FaultSpec::healthy(), &[]);
        assert_eq!(s.flagged_fraction, None);
        assert_eq!(s.delay_readings, None);
        assert_eq!(s.false_alarms_per_1000, None);
        let none = FaultSpec::parse("none").unwrap();
        let s = DetectionSummary::of(&none, &[episode(60, false, [healthy(10, 0); 3])]);
        assert_eq!(s.false_alarms_per_1000, Some(0.0));
        assert_eq!(s.flagged_fraction, None);
    }
}
