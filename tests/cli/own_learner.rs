//! The plug-in example (`examples/own_learner.rs`) runs end to end through the public API on a
//! tiny budget, and halffield's evaluation scores its policy.

#[path = "../../examples/own_learner.rs"]
mod example;

#[test]
fn own_learner_trains_and_is_evaluated() {
    let dir = tempfile::tempdir().unwrap();
    let s = example::Settings {
        generations: 2,
        population: 8,
        elites: 2,
        episodes: 1,
        eval_episodes: 5,
        seed: 1,
        out: Some(dir.path().to_path_buf()),
    };
    let (history, report) = example::run(&s).unwrap();
    assert_eq!(history.len(), 2);
    assert_eq!(history[0].2, 8, "one episode per candidate");
    assert_eq!(report.episodes, 5);
    assert_eq!(report.policy, "cem-linear");
    assert!(dir.path().join("eval.json").exists());
    #[cfg(feature = "render")]
    assert!(dir.path().join("learning_curve.png").exists());
    // Bad settings are an error, not a panic.
    let bad = example::Settings { elites: 9, ..s };
    assert!(example::run(&bad).is_err());
}
