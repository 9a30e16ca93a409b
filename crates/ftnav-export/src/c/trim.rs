//! The wheel trim in C: the same integer rules as [`ftnav_sim::robot::WheelTrim`], with its
//! parameters baked in, so that a robot sends its motors the commands the simulator sent
//! for the same policy commands and encoder speeds.

use ftnav_sim::robot::trim::{TRIM_MAX_GAIN, TRIM_MIN_SAMPLES};
use ftnav_sim::robot::WheelTrimConfig;
use std::fmt::Write;

/// The trim's part of the header: its parameters, its state and its functions.
pub(super) fn header_part(cfg: &WheelTrimConfig) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "/*\n\
         * The wheel trim (ftnav_sim::robot::trim, integers only, so ftnav and the robot agree\n\
         * bit for bit): it keeps a weak motor from turning every straight command into a\n\
         * circle. Before driving the motors with a command of ftnav_step() (or the\n\
         * self-test's), pass it through ftnav_trim_command() and drive the wheels with what it\n\
         * returns; after holding it, give ftnav_trim_learn() what was sent and the mean wheel\n\
         * speeds the encoders measured over the move (motor units), and give the detector the\n\
         * command that was sent. Rule: over moves whose commands are at least\n\
         * FTNAV_TRIM_MIN_COMMAND on both wheels, sum |command| and |encoder| per wheel\n\
         * (halving the four sums when the commands' sum passes FTNAV_TRIM_WINDOW); once both\n\
         * command sums reach FTNAV_TRIM_MIN_SAMPLES, the left wheel's gain relative to the\n\
         * right's is r = enc_l * cmd_r * 1000 / (cmd_l * enc_r) per mille. Outside\n\
         * 1000 -/+ FTNAV_TRIM_DEAD_BAND_PERMILLE (or its inverse) the weaker wheel's command\n\
         * is scaled up by 1000 / r (at most FTNAV_TRIM_MAX_GAIN times), and both are scaled\n\
         * down together where that passes FTNAV_MAX_COMMAND, so the path's curvature is the\n\
         * commanded one. Without encoders (give the commands as their speeds) the trim\n\
         * learns r = 1000 and changes nothing.\n\
         */\n\
         #define FTNAV_TRIM_WINDOW {window}LL\n\
         #define FTNAV_TRIM_DEAD_BAND_PERMILLE {band}LL\n\
         #define FTNAV_TRIM_MIN_COMMAND {min_cmd}\n\
         #define FTNAV_TRIM_MIN_SAMPLES {samples}LL\n\
         #define FTNAV_TRIM_MAX_GAIN {gain}LL\n\
         \n\
         /** What the trim has learnt of the motors; owned by the caller. */\n\
         typedef struct {{\n\
         \x20   int64_t encoders[2]; /* sums of |encoder speed|, left, right */\n\
         \x20   int64_t commands[2]; /* sums of |command sent|, left, right */\n\
         }} ftnav_trim;\n\
         \n\
         /** Forgets what was learnt (at the start of a run). */\n\
         void ftnav_trim_reset(ftnav_trim *t);\n\
         \n\
         /** The command to send the motors for (left, right), motor units. */\n\
         void ftnav_trim_command(const ftnav_trim *t, int16_t left, int16_t right,\n\
         \x20                       int16_t sent[2]);\n\
         \n\
         /** Learns from one move: the command sent and the encoders' mean speeds over it. */\n\
         void ftnav_trim_learn(ftnav_trim *t, const int16_t sent[2], const int16_t encoders[2]);\n\
         \n",
        window = cfg.window,
        band = cfg.dead_band_permille,
        min_cmd = cfg.min_command,
        samples = TRIM_MIN_SAMPLES,
        gain = TRIM_MAX_GAIN,
    );
    h
}

/// The trim's code.
pub(super) const SOURCE: &str = r#"
void ftnav_trim_reset(ftnav_trim *t)
{
    t->encoders[0] = 0;
    t->encoders[1] = 0;
    t->commands[0] = 0;
    t->commands[1] = 0;
}

static int64_t ftnav_abs64(int64_t v) { return v < 0 ? -v : v; }

void ftnav_trim_command(const ftnav_trim *t, int16_t left, int16_t right, int16_t sent[2])
{
    int64_t el = t->encoders[0], er = t->encoders[1];
    int64_t cl = t->commands[0], cr = t->commands[1];
    int64_t l = left, r_cmd = right, r, lower, largest;
    sent[0] = left;
    sent[1] = right;
    if (cl < FTNAV_TRIM_MIN_SAMPLES || cr < FTNAV_TRIM_MIN_SAMPLES || el <= 0 || er <= 0) return;
    r = el * cr * 1000 / (cl * er);
    lower = 1000 - FTNAV_TRIM_DEAD_BAND_PERMILLE;
    if (r < lower) {
        int64_t floor_r = 1000 / FTNAV_TRIM_MAX_GAIN;
        l = l * 1000 / (r > floor_r ? r : floor_r);
    } else if (r * lower > 1000000) {
        int64_t cap = 1000 * FTNAV_TRIM_MAX_GAIN;
        r_cmd = r_cmd * (r < cap ? r : cap) / 1000;
    } else {
        return;
    }
    largest = ftnav_abs64(l) > ftnav_abs64(r_cmd) ? ftnav_abs64(l) : ftnav_abs64(r_cmd);
    if (largest > FTNAV_MAX_COMMAND) {
        l = l * FTNAV_MAX_COMMAND / largest;
        r_cmd = r_cmd * FTNAV_MAX_COMMAND / largest;
    }
    sent[0] = (int16_t)l;
    sent[1] = (int16_t)r_cmd;
}

void ftnav_trim_learn(ftnav_trim *t, const int16_t sent[2], const int16_t encoders[2])
{
    uint8_t i;
    if (ftnav_abs64(sent[0]) < FTNAV_TRIM_MIN_COMMAND
        || ftnav_abs64(sent[1]) < FTNAV_TRIM_MIN_COMMAND) return;
    for (i = 0; i < 2; ++i) {
        t->encoders[i] += ftnav_abs64(encoders[i]);
        t->commands[i] += ftnav_abs64(sent[i]);
    }
    if (t->commands[0] + t->commands[1] > FTNAV_TRIM_WINDOW) {
        for (i = 0; i < 2; ++i) {
            t->encoders[i] /= 2;
            t->commands[i] /= 2;
        }
    }
}
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trim_clamps_to_the_policys_command_range() {
        assert_eq!(
            ftnav_sim::robot::RobotConfig::default().max_command,
            ftnav_learn::policy::simple::MAX_COMMAND as i32,
            "the C trim scales to FTNAV_MAX_COMMAND, the simulator to robot.max_command"
        );
        let h = header_part(&WheelTrimConfig::default());
        assert!(h.contains("#define FTNAV_TRIM_WINDOW 2000LL"), "{h}");
        assert!(!h.contains('@'));
    }
}
