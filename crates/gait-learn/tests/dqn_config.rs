//! Presets in code and in TOML, and validation.

use gait_learn::dqn::{DqnConfig, DqnError};

fn preset(name: &str) -> String {
    let path = format!("{}/../../presets/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn preset_files_equal_the_constructors() {
    assert_eq!(
        DqnConfig::from_toml(&preset("paper")).unwrap(),
        DqnConfig::paper()
    );
    assert_eq!(
        DqnConfig::from_toml(&preset("tuned")).unwrap(),
        DqnConfig::tuned()
    );
}

#[test]
fn other_tables_of_a_preset_file_are_left_alone() {
    let text = format!(
        "[robot]\nname = \"nao\"\n\n{}\n[levels.pose]\naction_time_s = 0.1\n",
        preset("tuned")
    );
    assert_eq!(DqnConfig::from_toml(&text).unwrap(), DqnConfig::tuned());
}

#[test]
fn the_paper_preset_is_figure_15() {
    let c = DqnConfig::paper();
    assert_eq!((c.gamma, c.buffer_capacity, c.batch_size), (0.9, 60, 30));
    assert_eq!(
        (c.learning_starts, c.train_frequency, c.gradient_steps),
        (60, 1, 1)
    );
    assert_eq!(
        (c.target_network, c.double_dqn, c.max_grad_norm),
        (None, false, None)
    );
    assert_eq!(
        (c.epsilon.end, c.epsilon.at(c.epsilon.decay_steps)),
        (0.0, 0.0)
    );
}

#[test]
fn unknown_keys_inside_dqn_are_refused() {
    let text = preset("paper").replace("gamma = 0.9", "gamma = 0.9\ngama = 0.8");
    let err = DqnConfig::from_toml(&text).unwrap_err().to_string();
    assert!(err.contains("gama"), "{err}");
}

#[test]
fn a_batch_larger_than_the_buffer_is_an_error_naming_both() {
    let text = preset("paper").replace("batch_size = 30", "batch_size = 61");
    let err = DqnConfig::from_toml(&text).unwrap_err();
    assert!(
        matches!(
            &err,
            DqnError::InvalidField {
                field: "batch_size",
                ..
            }
        ),
        "{err}"
    );
    let message = err.to_string();
    assert!(
        message.contains("61") && message.contains("buffer_capacity = 60"),
        "{message}"
    );
}

#[test]
fn double_dqn_needs_a_target_network() {
    let config = DqnConfig {
        double_dqn: true,
        ..DqnConfig::paper()
    };
    let err = config.validate().unwrap_err();
    assert!(
        matches!(
            err,
            DqnError::InvalidField {
                field: "double_dqn",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn to_toml_round_trips() {
    for config in [DqnConfig::paper(), DqnConfig::tuned()] {
        assert_eq!(DqnConfig::from_toml(&config.to_toml()).unwrap(), config);
    }
}
