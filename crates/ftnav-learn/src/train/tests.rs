use super::*;
use crate::policy::file::Architecture;
use ftnav_sim::faults::{FaultScenario, FaultSpec, WeightedScenario};

fn tiny(arch: Architecture) -> TrainConfig {
    TrainConfig {
        generations: 3,
        fine_tune_generations: 2,
        population: 4,
        episodes_per_candidate: 2,
        hall_of_fame: 2,
        validation_episodes: 7,
        ..TrainConfig::paper(arch)
    }
}

fn run_to_end(mut t: Trainer) -> Trainer {
    while t.step().unwrap().is_some() {}
    t
}

#[test]
fn a_run_goes_through_both_phases() {
    let t = run_to_end(Trainer::new(tiny(Architecture::Simple), SimConfig::default()).unwrap());
    assert!(t.is_done());
    assert_eq!(t.history().len(), 5);
    assert_eq!(t.history()[2].phase, Phase::Main);
    assert_eq!(t.history()[3].phase, Phase::FineTune);
    let c = t.chosen().unwrap();
    assert_eq!(c.weights.len(), 1122);
    assert!(c.score.is_finite());
}

#[test]
fn a_resumed_run_is_bit_identical() {
    let cfg = tiny(Architecture::FaultTolerant);
    let full = run_to_end(Trainer::new(cfg.clone(), SimConfig::default()).unwrap());
    let mut part = Trainer::new(cfg, SimConfig::default()).unwrap();
    part.step().unwrap();
    part.step().unwrap();
    let text = serde_json::to_string(&part).unwrap();
    drop(part);
    let resumed: Trainer = serde_json::from_str(&text).unwrap();
    let resumed = run_to_end(resumed);
    assert_eq!(resumed.chosen(), full.chosen());
    let strip = |t: &Trainer| -> Vec<GenerationRecord> {
        t.history()
            .iter()
            .map(|r| GenerationRecord {
                seconds: 0.0,
                ..r.clone()
            })
            .collect()
    };
    assert_eq!(strip(&resumed), strip(&full));
}

#[test]
fn training_is_bit_identical_for_any_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            run_to_end(Trainer::new(tiny(Architecture::Simple), SimConfig::default()).unwrap())
        })
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(one.chosen(), three.chosen());
    assert_eq!(
        one.history()
            .iter()
            .map(|r| r.mean.to_bits())
            .collect::<Vec<_>>(),
        three
            .history()
            .iter()
            .map(|r| r.mean.to_bits())
            .collect::<Vec<_>>()
    );
}

#[test]
fn generation_episodes_are_shared_by_candidates_and_new_each_generation() {
    let t = Trainer::new(tiny(Architecture::FaultTolerant), SimConfig::default()).unwrap();
    let a = t.generation_episodes(Phase::Main, 0);
    let b = t.generation_episodes(Phase::Main, 1);
    assert_eq!(a.len(), 2);
    assert_ne!(a[0].seed, b[0].seed);
    assert_eq!(a[0].seed, t.generation_episodes(Phase::Main, 0)[0].seed);
}

#[test]
fn stratified_sampling_gives_every_scenario_its_share_of_each_generation() {
    let cfg = TrainConfig {
        episodes_per_candidate: 14,
        fault_sampling: FaultSampling::Stratified,
        ..tiny(Architecture::FaultTolerant)
    };
    let t = Trainer::new(cfg, SimConfig::default()).unwrap();
    for g in 0..5 {
        let eps = t.generation_episodes(Phase::Main, g);
        for w in &t.config.faults {
            let s = &w.scenario;
            let n = eps.iter().filter(|e| e.faults == s.spec).count();
            assert_eq!(n, 2, "generation {g}, {}", s.name);
        }
    }
}

#[test]
fn warm_up_generations_train_on_their_own_scenarios_then_the_faults_take_over() {
    let cfg = TrainConfig {
        episodes_per_candidate: 21,
        warmup: Some(Warmup {
            generations: 2,
            faults: WeightedScenario::uniform([FaultScenario::healthy()]),
        }),
        ..tiny(Architecture::FaultTolerant)
    };
    let t = Trainer::new(cfg, SimConfig::default()).unwrap();
    let healthy = FaultSpec::healthy();
    for g in 0..2 {
        let eps = t.generation_episodes(Phase::Main, g);
        assert!(eps.iter().all(|e| e.faults == healthy), "generation {g}");
    }
    let later = t.generation_episodes(Phase::Main, 2);
    assert!(later.iter().any(|e| e.faults != healthy));
    // Fine-tuning trains on the faults from its first generation.
    let fine = t.generation_episodes(Phase::FineTune, 0);
    assert!(fine.iter().any(|e| e.faults != healthy));
    // Warm-up scenarios are checked like the faults.
    let bad = TrainConfig {
        warmup: Some(Warmup {
            generations: 2,
            faults: Vec::new(),
        }),
        ..tiny(Architecture::FaultTolerant)
    };
    let e = Trainer::new(bad, SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`warmup.faults`"), "{e}");
}

#[test]
fn restarts_run_the_main_phase_again_and_keep_the_best_and_resume_bit_identically() {
    let cfg = TrainConfig {
        restarts: 2,
        fault_sampling: FaultSampling::Stratified,
        warmup: Some(Warmup {
            generations: 1,
            faults: WeightedScenario::uniform([FaultScenario::healthy()]),
        }),
        ..tiny(Architecture::FaultTolerant)
    };
    assert_eq!(cfg.total_generations(), 3 * 3 + 2);
    let full = run_to_end(Trainer::new(cfg.clone(), SimConfig::default()).unwrap());
    assert_eq!(full.history().len(), 11);
    let main: Vec<Phase> = full.history()[..9].iter().map(|r| r.phase).collect();
    assert!(main.iter().all(|p| *p == Phase::Main));
    let mut part = Trainer::new(cfg, SimConfig::default()).unwrap();
    for _ in 0..5 {
        part.step().unwrap();
    }
    let resumed: Trainer = serde_json::from_str(&serde_json::to_string(&part).unwrap()).unwrap();
    let resumed = run_to_end(resumed);
    assert_eq!(resumed.chosen(), full.chosen());
    let means = |t: &Trainer| {
        t.history()
            .iter()
            .map(|r| r.mean.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(means(&resumed), means(&full));
    // The runs see different episodes.
    let t = Trainer::new(
        TrainConfig {
            restarts: 1,
            ..tiny(Architecture::Simple)
        },
        SimConfig::default(),
    )
    .unwrap();
    let mut second = Trainer::new(
        TrainConfig {
            restarts: 1,
            ..tiny(Architecture::Simple)
        },
        SimConfig::default(),
    )
    .unwrap();
    second.run = 1;
    assert_ne!(
        t.generation_episodes(Phase::Main, 0)[0].seed,
        second.generation_episodes(Phase::Main, 0)[0].seed
    );
}

#[test]
fn fan_in_scaling_covers_every_parameter() {
    for arch in [Architecture::Simple, Architecture::FaultTolerant] {
        assert_eq!(SearchScaling::Uniform.initial_stds(arch), None);
        let s = SearchScaling::FanIn { gain: 2.0 }
            .initial_stds(arch)
            .unwrap();
        assert_eq!(s.len(), arch.parameter_count());
        assert!(s.iter().all(|v| v.is_finite() && *v > 0.0));
    }
    // Simple policy: the weight from the front reading (input 1) to the first hidden
    // unit, and the first output bias.
    let s = SearchScaling::FanIn { gain: 2.0 }
        .initial_stds(Architecture::Simple)
        .unwrap();
    assert_eq!(s[1], 2.0 / 8f64.sqrt() / 0.1);
    assert_eq!(s[6], 2.0 / 8f64.sqrt());
    assert_eq!(s[1122 - 2], 1.0);
}

#[test]
fn the_optimiser_options_change_the_run_and_old_checkpoints_keep_theirs() {
    let base = tiny(Architecture::Simple);
    let uniform = TrainConfig {
        search_scaling: SearchScaling::Uniform,
        mirrored_sampling: false,
        ..base.clone()
    };
    let a = run_to_end(Trainer::new(base, SimConfig::default()).unwrap());
    let b = run_to_end(Trainer::new(uniform.clone(), SimConfig::default()).unwrap());
    assert_ne!(a.chosen(), b.chosen());
    // A configuration written before the fields existed reads as uniform scaling and
    // independent sampling.
    let mut json = serde_json::to_value(&uniform).unwrap();
    json.as_object_mut().unwrap().remove("search_scaling");
    json.as_object_mut().unwrap().remove("mirrored_sampling");
    let back: TrainConfig = serde_json::from_value(json).unwrap();
    assert_eq!(back, uniform);
}

#[test]
fn bad_settings_name_the_field() {
    let mut c = tiny(Architecture::Simple);
    c.population = 1;
    let e = Trainer::new(c, SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`population`"), "{e}");
    let mut c = tiny(Architecture::Simple);
    c.population = 5;
    let e = Trainer::new(c, SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`population`") && e.contains("even"), "{e}");
    let mut c = tiny(Architecture::Simple);
    c.search_scaling = SearchScaling::FanIn { gain: 0.0 };
    let e = Trainer::new(c, SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`search_scaling.gain`"), "{e}");
    let mut c = tiny(Architecture::Simple);
    c.faults[0].weight = -1.0;
    let e = Trainer::new(c, SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`faults`"), "{e}");
    // A misspelt scenario fails where the settings are read.
    let mut json = serde_json::to_value(tiny(Architecture::Simple)).unwrap();
    json["faults"] = serde_json::json!([["frnt", 1.0]]);
    let e = serde_json::from_value::<TrainConfig>(json)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`frnt`"), "{e}");
}

fn tiny_imitation() -> TrainConfig {
    TrainConfig {
        restarts: 1,
        start: SearchStart::Imitation(crate::imitation::ImitationConfig {
            episodes_per_scenario: 2,
            epochs: 1,
            ..Default::default()
        }),
        ..tiny(Architecture::FaultTolerant)
    }
}

#[test]
fn the_imitation_start_is_where_every_main_run_starts_and_survives_a_checkpoint() {
    let cfg = tiny_imitation();
    let t = Trainer::new(cfg.clone(), SimConfig::default()).unwrap();
    let start = t.start_point();
    assert!(start.iter().any(|w| *w != 0.0));
    assert_eq!(t.es.mean(), &start[..]);
    // The restart begins at the same point.
    let mut t = t;
    for _ in 0..cfg.generations {
        t.step().unwrap();
    }
    assert_eq!(t.run, 1);
    assert_eq!(t.es.mean(), &start[..]);
    // Through a checkpoint, and checked on the way back.
    let text = crate::checkpoint::to_json(&t, "test").unwrap();
    let back = crate::checkpoint::from_json(std::str::from_utf8(&text).unwrap()).unwrap();
    assert_eq!(back.start_point(), start);
    let mut value: serde_json::Value = serde_json::from_slice(&text).unwrap();
    value["trainer"]["start_point"]
        .as_array_mut()
        .unwrap()
        .truncate(10);
    let e = crate::checkpoint::from_json(&value.to_string()).unwrap_err();
    assert!(e.to_string().contains("start_point"), "{e}");
}

#[test]
fn the_simple_policy_starts_from_the_reactive_clone_and_bad_settings_are_named() {
    let cfg = TrainConfig {
        start: tiny_imitation().start,
        ..tiny(Architecture::Simple)
    };
    let t = Trainer::new(cfg, SimConfig::default()).unwrap();
    let start = t.start_point();
    assert_eq!(start.len(), Architecture::Simple.parameter_count());
    assert!(start.iter().any(|w| *w != 0.0));
    assert_eq!(t.es.mean(), &start[..]);
    let cfg = TrainConfig {
        start: SearchStart::Imitation(crate::imitation::ImitationConfig {
            learning_rate: 0.0,
            ..Default::default()
        }),
        ..tiny(Architecture::FaultTolerant)
    };
    let e = Trainer::new(cfg, SimConfig::default()).unwrap_err();
    assert!(e.to_string().contains("start.learning_rate"), "{e}");
    // DAgger rounds are the simple policy's.
    let cfg = TrainConfig {
        start: SearchStart::Imitation(crate::imitation::ImitationConfig {
            dagger_rounds: 1,
            ..Default::default()
        }),
        ..tiny(Architecture::FaultTolerant)
    };
    let e = Trainer::new(cfg, SimConfig::default()).unwrap_err();
    assert!(e.to_string().contains("start.dagger_rounds"), "{e}");
    // The demonstrator's parameters are checked like every other setting.
    let cfg = TrainConfig {
        start: SearchStart::Imitation(crate::imitation::ImitationConfig {
            reactive: crate::policy::reactive::ReactiveParams {
                turn_distance: f64::NAN,
                ..Default::default()
            },
            ..Default::default()
        }),
        ..tiny(Architecture::Simple)
    };
    let e = Trainer::new(cfg, SimConfig::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("start.reactive") && e.contains("turn_distance"),
        "{e}"
    );
}
