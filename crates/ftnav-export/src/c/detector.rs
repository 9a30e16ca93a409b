//! The online fault detector in C: the same integer rules as
//! [`ftnav_sim::detect::FaultDetector`], with its parameters baked in, so that a robot
//! computes the ξ̂ the simulator computed on the same readings and commands.

use ftnav_sim::detect::DetectorParams;
use std::fmt::Write;

/// The detector's part of the header: its parameters, its state and its two functions.
pub(super) fn header_part(p: &DetectorParams, max_range_m: f64) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "/*\n\
         * The online fault detector (ftnav_sim::detect, integers only, so ftnav and the robot\n\
         * agree bit for bit): call ftnav_detector_update() at every reading, with the readings\n\
         * in whole millimetres and the command held since the previous reading. It returns\n\
         * xi-hat, which sensors to trust; pass it as `working` and give an untrusted sensor's\n\
         * range as FTNAV_MAX_RANGE_M, as ftnav does. Rules per sensor: no echo (a reading at the\n\
         * maximum adds FTNAV_DET_NO_ECHO_GAIN to a score, an echo takes FTNAV_DET_ECHO_DECAY\n\
         * off, capped at FTNAV_DET_SCORE_CAP; flagged from FTNAV_DET_FLAG_SCORE until the score\n\
         * is 0) and no change while moving (a reading within FTNAV_DET_REPEAT_TOL_MM of the\n\
         * previous one after at least FTNAV_DET_MIN_MOTION (|left| + |right|) x ms of motion\n\
         * lengthens a streak, any other change ends it; flagged while the streak is at least\n\
         * FTNAV_DET_REPEAT_STREAK).\n\
         */\n\
         #define FTNAV_DET_MAX_MM {max_mm}UL\n\
         #define FTNAV_DET_NO_ECHO_GAIN {gain}u\n\
         #define FTNAV_DET_ECHO_DECAY {decay}u\n\
         #define FTNAV_DET_FLAG_SCORE {flag}u\n\
         #define FTNAV_DET_SCORE_CAP {cap}u\n\
         #define FTNAV_DET_REPEAT_TOL_MM {tol}UL\n\
         #define FTNAV_DET_REPEAT_STREAK {streak}u\n\
         #define FTNAV_DET_MIN_MOTION {motion}UL\n\
         \n\
         /** What the detector keeps of one sensor. */\n\
         typedef struct {{\n\
         \x20   uint32_t last_mm;    /* previous reading below the maximum */\n\
         \x20   uint16_t score;      /* no-echo evidence */\n\
         \x20   uint16_t streak;     /* repeats after motion */\n\
         \x20   uint8_t has_last;    /* last_mm is set */\n\
         \x20   uint8_t no_echo;     /* the no-echo flag */\n\
         }} ftnav_sensor_track;\n\
         \n\
         /** The detector of one robot; owned by the caller. */\n\
         typedef struct {{\n\
         \x20   ftnav_sensor_track sensors[3]; /* right, front, left */\n\
         }} ftnav_detector;\n\
         \n\
         /** Forgets everything: every sensor trusted. */\n\
         void ftnav_detector_reset(ftnav_detector *d);\n\
         \n\
         /** One reading of the three sensors (mm; right, front, left) after holding\n\
         \x20*  (left, right) for held_ms; writes xi-hat (1 = trust) into trusted. */\n\
         void ftnav_detector_update(ftnav_detector *d, const uint32_t readings_mm[3],\n\
         \x20                          int16_t left, int16_t right, uint32_t held_ms,\n\
         \x20                          uint8_t trusted[3]);\n\
         \n\
         /** A reading in metres as whole millimetres (rounded; negative reads 0). */\n\
         uint32_t ftnav_to_mm(float metres);\n\
         \n",
        max_mm = ftnav_sim::detect::to_mm(max_range_m),
        gain = p.no_echo_gain,
        decay = p.echo_decay,
        flag = p.flag_score,
        cap = p.score_cap,
        tol = p.repeat_tolerance_mm,
        streak = p.repeat_streak,
        motion = p.min_motion,
    );
    h
}

/// The detector's code.
pub(super) const SOURCE: &str = r#"
void ftnav_detector_reset(ftnav_detector *d)
{
    uint8_t i;
    for (i = 0; i < 3; ++i) {
        d->sensors[i].last_mm = 0;
        d->sensors[i].score = 0;
        d->sensors[i].streak = 0;
        d->sensors[i].has_last = 0;
        d->sensors[i].no_echo = 0;
    }
}

void ftnav_detector_update(ftnav_detector *d, const uint32_t readings_mm[3],
                           int16_t left, int16_t right, uint32_t held_ms,
                           uint8_t trusted[3])
{
    uint32_t units = (uint32_t)(left < 0 ? -(int32_t)left : left)
                   + (uint32_t)(right < 0 ? -(int32_t)right : right);
    uint8_t moved;
    uint8_t i;
    /* units x held_ms, saturating at 2^32 - 1 as ftnav does. */
    if (units != 0 && held_ms > 0xffffffffUL / units) {
        moved = 1;
    } else {
        moved = units * held_ms >= FTNAV_DET_MIN_MOTION;
    }
    for (i = 0; i < 3; ++i) {
        ftnav_sensor_track *t = &d->sensors[i];
        uint32_t mm = readings_mm[i];
        if (mm >= FTNAV_DET_MAX_MM) {
            uint32_t s = (uint32_t)t->score + FTNAV_DET_NO_ECHO_GAIN;
            t->score = (uint16_t)(s > FTNAV_DET_SCORE_CAP ? FTNAV_DET_SCORE_CAP : s);
        } else {
            uint32_t diff;
            t->score = (uint16_t)(t->score > FTNAV_DET_ECHO_DECAY ? t->score - FTNAV_DET_ECHO_DECAY : 0);
            diff = t->has_last ? (t->last_mm > mm ? t->last_mm - mm : mm - t->last_mm) : 0;
            if (t->has_last && diff <= FTNAV_DET_REPEAT_TOL_MM) {
                if (moved && t->streak < 0xffffu) ++t->streak;
            } else {
                t->streak = 0;
            }
            t->last_mm = mm;
            t->has_last = 1;
        }
        if (t->score >= FTNAV_DET_FLAG_SCORE) {
            t->no_echo = 1;
        } else if (t->score == 0) {
            t->no_echo = 0;
        }
        trusted[i] = (uint8_t)!(t->no_echo || t->streak >= FTNAV_DET_REPEAT_STREAK);
    }
}

uint32_t ftnav_to_mm(float metres)
{
    float mm = metres * 1000.0f + 0.5f;
    if (!(mm >= 1.0f)) return 0;
    if (mm >= 4294967040.0f) return 0xffffffffUL;
    return (uint32_t)mm;
}
"#;
