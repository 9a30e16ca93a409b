//! A [`FaultSpec`] acting on one episode: its timing resolved, and the state some faults
//! carry from reading to reading (a frozen reading, an intermittent burst).

use super::spec::{FaultSpec, SensorFault, INTERMITTENT_BURST_READINGS, N_SENSORS};
use super::timing::ActiveWindow;
use crate::rng::SimRng;
use rand::Rng;
use rand_distr::StandardNormal;

/// The faults of one episode as they act, reading by reading.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultState {
    spec: FaultSpec,
    sensor_windows: [ActiveWindow; N_SENSORS],
    motor_windows: [ActiveWindow; 2],
    /// The frozen reading of each [`SensorFault::Freeze`], once it has been taken.
    frozen: [Option<f64>; N_SENSORS],
    /// Whether each [`SensorFault::Intermittent`] is in a burst (`None` before its first
    /// faulty reading).
    in_burst: [Option<bool>; N_SENSORS],
}

impl Default for FaultState {
    fn default() -> Self {
        FaultState::new(FaultSpec::healthy(), 1, &mut crate::rng::stream(0, &[]))
    }
}

impl FaultState {
    /// The faults of one episode of at most `max_steps` policy steps: random onsets are
    /// drawn from `onset_rng` (sensors right, front, left, then motors left, right; a
    /// fixed timing draws nothing).
    pub fn new(spec: FaultSpec, max_steps: u32, onset_rng: &mut SimRng) -> Self {
        let sensor_windows = spec.sensor_timing.map(|t| t.resolve(max_steps, onset_rng));
        let motor_windows = spec.motor_timing.map(|t| t.resolve(max_steps, onset_rng));
        FaultState {
            spec,
            sensor_windows,
            motor_windows,
            frozen: [None; N_SENSORS],
            in_burst: [None; N_SENSORS],
        }
    }

    /// The spec.
    pub fn spec(&self) -> &FaultSpec {
        &self.spec
    }

    /// When sensor `i`'s fault acts in this episode (meaningless for a healthy sensor).
    pub fn sensor_window(&self, i: usize) -> ActiveWindow {
        self.sensor_windows[i]
    }

    /// The motor gains (left, right) at policy step `step`.
    #[inline]
    pub fn motor_gains_at(&self, step: u32) -> [f64; 2] {
        std::array::from_fn(|m| {
            if self.motor_windows[m].contains(step) {
                self.spec.motor_gains[m]
            } else {
                1.0
            }
        })
    }

    /// The true ξ at policy step `step` (the oracle's): a sensor works unless an
    /// untrustworthy fault ([`SensorFault::is_untrustworthy`]) acts on it.
    #[inline]
    pub fn working_at(&self, step: u32) -> [bool; N_SENSORS] {
        std::array::from_fn(|i| {
            !(self.spec.sensors[i].is_untrustworthy() && self.sensor_windows[i].contains(step))
        })
    }

    /// Sensor `i`'s reading `r` (metres, from the sensor model) as the fault makes it at
    /// policy step `step`, clamped into [0, `max_range`]. Draws from `rng` only for the
    /// random faults (noise, dropout, intermittent) while they act.
    #[inline]
    pub fn apply(&mut self, i: usize, step: u32, r: f64, max_range: f64, rng: &mut SimRng) -> f64 {
        let fault = self.spec.sensors[i];
        if fault == SensorFault::None {
            return r;
        }
        let window = self.sensor_windows[i];
        if !window.contains(step) {
            self.frozen[i] = None;
            self.in_burst[i] = None;
            return r;
        }
        let out = match fault {
            SensorFault::None => r,
            SensorFault::Dead => max_range,
            SensorFault::Stuck { value } => value,
            SensorFault::Freeze => *self.frozen[i].get_or_insert(r),
            SensorFault::Noise { sigma } => {
                let n: f64 = rng.sample(StandardNormal);
                r + sigma * n
            }
            SensorFault::Dropout { probability } => {
                if rng.random::<f64>() < probability {
                    max_range
                } else {
                    r
                }
            }
            SensorFault::Intermittent { fraction } => {
                if self.burst_step(i, fraction, rng) {
                    max_range
                } else {
                    r
                }
            }
            SensorFault::Bias { offset } => r + offset,
            SensorFault::Drift { rate } => r + rate * f64::from(step - window.start + 1),
            SensorFault::Scale { factor } => r * factor,
        };
        out.clamp(0.0, max_range)
    }

    /// Advances sensor `i`'s burst chain by one reading; returns whether it is in a burst.
    fn burst_step(&mut self, i: usize, fraction: f64, rng: &mut SimRng) -> bool {
        let u = rng.random::<f64>();
        let next = match self.in_burst[i] {
            None => u < fraction,
            Some(true) => u >= 1.0 / INTERMITTENT_BURST_READINGS,
            Some(false) => {
                let enter = fraction / (INTERMITTENT_BURST_READINGS * (1.0 - fraction));
                u < enter
            }
        };
        self.in_burst[i] = Some(next);
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(text: &str) -> FaultState {
        FaultState::new(
            FaultSpec::parse(text).unwrap(),
            60,
            &mut crate::rng::stream(9, &[]),
        )
    }

    #[test]
    fn freeze_repeats_its_first_faulty_reading_and_lets_go_at_recovery() {
        let mut s = state("freeze:front@2..4");
        let mut rng = crate::rng::stream(1, &[]);
        assert_eq!(s.apply(1, 1, 1.0, 4.0, &mut rng), 1.0);
        assert_eq!(s.apply(1, 2, 1.5, 4.0, &mut rng), 1.5);
        assert_eq!(s.apply(1, 2, 0.7, 4.0, &mut rng), 1.5);
        assert_eq!(s.apply(1, 3, 2.5, 4.0, &mut rng), 1.5);
        assert_eq!(s.apply(1, 4, 2.5, 4.0, &mut rng), 2.5);
        assert_eq!(s.working_at(3), [true, false, true]);
        assert_eq!(s.working_at(4), [true; 3]);
    }

    #[test]
    fn drift_grows_per_step_and_scale_multiplies() {
        let mut s = state("drift:left=0.1@10+scale:right=0.5");
        let mut rng = crate::rng::stream(1, &[]);
        assert_eq!(s.apply(2, 9, 1.0, 4.0, &mut rng), 1.0);
        assert!((s.apply(2, 10, 1.0, 4.0, &mut rng) - 1.1).abs() < 1e-12);
        assert!((s.apply(2, 14, 1.0, 4.0, &mut rng) - 1.5).abs() < 1e-12);
        assert_eq!(s.apply(0, 0, 3.0, 4.0, &mut rng), 1.5);
        // Degraded sensors are not untrustworthy: the oracle's ξ keeps them.
        assert_eq!(s.working_at(20), [true; 3]);
    }

    #[test]
    fn intermittent_loses_its_fraction_in_bursts() {
        let mut s = state("intermittent:front=0.4");
        let mut rng = crate::rng::stream(5, &[]);
        let n = 200_000;
        let lost: Vec<bool> = (0..n)
            .map(|_| s.apply(1, 0, 1.0, 4.0, &mut rng) == 4.0)
            .collect();
        let frac = lost.iter().filter(|l| **l).count() as f64 / n as f64;
        assert!((frac - 0.4).abs() < 0.01, "{frac}");
        let bursts = lost.windows(2).filter(|w| w[1] && !w[0]).count();
        let mean_burst = lost.iter().filter(|l| **l).count() as f64 / bursts as f64;
        assert!(
            (mean_burst - INTERMITTENT_BURST_READINGS).abs() < 0.1,
            "{mean_burst}"
        );
    }

    #[test]
    fn motor_gains_follow_their_own_timing() {
        let s = state("motor:left=0.5@5..7+dead:front");
        assert_eq!(s.motor_gains_at(4), [1.0, 1.0]);
        assert_eq!(s.motor_gains_at(5), [0.5, 1.0]);
        assert_eq!(s.motor_gains_at(7), [1.0, 1.0]);
        assert_eq!(s.working_at(0), [true, false, true]);
    }

    #[test]
    fn random_onsets_are_drawn_per_episode_from_their_stream() {
        let spec = FaultSpec::parse("dead:front@random").unwrap();
        let onset = |seed| {
            FaultState::new(spec.clone(), 60, &mut crate::rng::stream(seed, &[]))
                .sensor_window(1)
                .start
        };
        assert_eq!(onset(3), onset(3));
        let starts: std::collections::BTreeSet<u32> = (0..50).map(onset).collect();
        assert!(starts.len() > 20 && starts.iter().all(|s| (1..60).contains(s)));
    }
}
