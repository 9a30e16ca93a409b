//! Tests of the replay file and its episode codec.

use super::*;
use ftnav_learn::eval::{evaluate, EvalProtocol};
use ftnav_learn::eval::{EvalWorld, ScenarioResult};
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::fault_tolerant::FaultTolerantPolicy;
use ftnav_learn::policy::Policy;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::record::MoveKind;
use std::sync::Arc;

fn maze() -> EvalWorld {
    let sim = SimConfig::default();
    EvalWorld {
        seed: 7,
        world: Arc::new(sim.world.build(&sim.maze, 7).unwrap()),
    }
}

fn run(policy: &dyn Policy, fault: &str, episodes: u32) -> ScenarioResult {
    let protocol = EvalProtocol {
        episodes,
        seed: 3,
        trajectories: episodes,
        max_steps: None,
    };
    let scenario = FaultScenario::parse(fault).unwrap();
    evaluate(
        policy,
        &scenario,
        &SimConfig::default(),
        &protocol,
        &[maze()],
        &|| {},
    )
    .unwrap()
}

#[test]
fn an_episode_round_trips_through_the_codec_within_its_quantisation() {
    let r = run(&Braitenberg::default(), "front", 2);
    assert_eq!(r.move_logs.len(), 2);
    for (log, t) in r.move_logs.iter().zip(&r.trajectories) {
        let d = decode_episode(&encode_episode(log)).unwrap();
        assert_eq!(d.moves.len(), log.moves.len());
        assert_eq!(d.samples.len(), log.samples.len());
        assert_eq!(d.moves[0].kind, 0);
        for (a, b) in d.moves.iter().zip(&log.moves) {
            assert!((a.pose[0] - b.pose.x).abs() <= 5e-4 && (a.pose[1] - b.pose.y).abs() <= 5e-4);
            let dt = ftnav_sim::geom::wrap_angle(a.pose[2] - b.pose.theta);
            assert!(dt.abs() < 1e-3, "heading {} vs {}", a.pose[2], b.pose.theta);
            assert_eq!(a.command, b.command);
            assert_eq!(a.working, b.working);
            assert_eq!(a.true_working, b.true_working);
            assert_eq!(a.collided, b.collided);
            assert_eq!(a.coverage_cells, b.coverage_cells);
            for i in 0..3 {
                assert!((a.readings[i] - b.readings[i]).abs() <= 5e-4);
                assert!((a.true_ranges[i] - b.true_ranges[i]).abs() <= 5e-4);
            }
        }
        // The front sensor is dead: it reads the maximum range; the truth says so from the
        // start, the detector from its third reading on (the start's reading is the first).
        assert!(d
            .moves
            .iter()
            .all(|m| !m.true_working[1] && m.true_working[0] && m.true_working[2]));
        assert!(d.moves[..2].iter().all(|m| m.working[1]));
        assert!(d.moves[2..]
            .iter()
            .all(|m| !m.working[1] && m.working[0] && m.working[2]));
        assert!(d.moves.iter().all(|m| (m.readings[1] - 4.0).abs() < 1e-9));
        // The moves end where the trajectory's readings were taken.
        let ends: Vec<[f64; 3]> = d.moves.iter().map(|m| m.pose).collect();
        assert_eq!(ends.len(), t.readings_at.len());
        for (e, p) in ends.iter().zip(&t.readings_at) {
            assert!((e[0] - p[0]).abs() <= 6e-4 && (e[1] - p[1]).abs() <= 6e-4);
        }
        // Σλ after the last move is the number of first-visited cells.
        let visited = d.first_visit.iter().filter(|&&v| v >= 0).count() as u32;
        assert_eq!(visited, d.moves.last().unwrap().coverage_cells);
        assert_eq!(d.first_visit.len(), 32);
    }
}

#[test]
fn the_fault_tolerant_policy_records_three_perception_moves_per_step() {
    let n = FaultTolerantPolicy::parameter_count();
    let params: Vec<f64> = (0..n)
        .map(|i| ((i * 37 % 101) as f64 / 101.0 - 0.5) * 0.4)
        .collect();
    let r = run(&FaultTolerantPolicy::new(params.into()), "none", 1);
    let log = &r.move_logs[0];
    let kinds: Vec<MoveKind> = log.moves.iter().map(|m| m.kind).collect();
    assert_eq!(kinds[0], MoveKind::Start);
    // Each step: three perception moves and the movement; after every third step the
    // self-test's two turns (perception moves too) come first.
    let mut expected = vec![MoveKind::Start];
    for step in 1..=60 {
        if step > 1 && (step - 1) % 3 == 0 {
            expected.extend([MoveKind::Perception; 2]);
        }
        expected.extend([MoveKind::Perception; 3]);
        expected.push(MoveKind::PolicyStep);
    }
    assert_eq!(kinds, expected[..kinds.len()]);
    let last = log.moves.last().unwrap();
    if r.trajectories[0].collided {
        assert!(last.collided);
    } else {
        assert_eq!(kinds.len(), 1 + 4 * 60 + 2 * 19);
    }
    // Samples every 0.25 s: a 1 s perception move has 3 inner samples and its end.
    let ends: Vec<u32> = log.moves.iter().map(|m| m.samples_end).collect();
    assert_eq!(ends[0], 1);
    if !log.moves[1].collided {
        assert_eq!(ends[1] - ends[0], 4);
    }
}

#[test]
fn a_collided_episode_ends_at_the_contact_pose() {
    // Braitenberg with the front sensor dead drives into walls.
    let r = run(&Braitenberg::default(), "front", 6);
    let (log, t) = r
        .move_logs
        .iter()
        .zip(&r.trajectories)
        .find(|(_, t)| t.collided)
        .expect("a collision in six episodes");
    let last = log.moves.last().unwrap();
    assert!(last.collided);
    assert!(log.moves[..log.moves.len() - 1].iter().all(|m| !m.collided));
    let contact = t.poses.last().unwrap();
    assert!((last.pose.x - contact[0]).abs() < 1e-3 && (last.pose.y - contact[1]).abs() < 1e-3);
    assert_eq!(log.samples.last().unwrap(), &last.pose);
}

#[test]
fn a_replay_file_round_trips_and_bad_files_are_named() {
    let sim = SimConfig::default();
    let r = run(&Braitenberg::default(), "none", 1);
    let data = ReplayData::from_results(&sim, &maze(), &[r]);
    assert_eq!(data.episode_count(), 1);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(FILE_NAME);
    std::fs::write(&path, data.to_json()).unwrap();
    assert_eq!(ReplayData::read(&path).unwrap(), data);
    std::fs::write(&path, "{\"format\": 1}").unwrap();
    let e = ReplayData::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("replay.json") && e.contains("not a replay file"),
        "{e}"
    );
    let missing = ReplayData::read(&dir.path().join("nope.json")).unwrap_err();
    assert!(missing.to_string().contains("nope.json"));
    assert!(decode_episode("not base64!").is_err());
}

#[test]
fn the_page_is_self_contained_and_escapes_its_data() {
    let sim = SimConfig::default();
    let mut data =
        ReplayData::from_results(&sim, &maze(), &[run(&Braitenberg::default(), "none", 1)]);
    data.groups[0].policy = "</script><b>".into();
    let page = standalone_page(&data, "t");
    assert_eq!(page.matches("</script>").count(), 2);
    assert!(!page.contains("http://") && !page.contains("https://"));
    assert!(!page.contains("src="));
}
