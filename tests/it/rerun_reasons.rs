//! Why a stage reruns, in the user's words: every variant of the typed reason, as the run
//! table shows it (a snapshot), and how the first difference is found.

use edem_pipe::pipeline::dirty::{DirtyReason, dirty_reason};
use edem_pipe::pipeline::spelling::{Spelling, Written};
use serde_json::json;

fn written(key: &str, place: Option<&str>, position: (usize, usize)) -> Written {
    Written {
        key: key.into(),
        place: place.map(String::from),
        position,
    }
}

#[test]
fn every_reason_reads_as_a_sentence() {
    let reasons = [
        DirtyReason::New,
        DirtyReason::Forced,
        DirtyReason::ObjectMissing,
        DirtyReason::SchemeChanged {
            field: "scheme",
            old: "edem-pipe-key-1".into(),
            new: "edem-pipe-key-2".into(),
        },
        DirtyReason::CodeChanged {
            old: "5a6b58b71fb424f9fe13".into(),
            new: "fc4fdf0ebbe98a5d57a6".into(),
        },
        DirtyReason::KindChanged {
            old: "lattice".into(),
            new: "packing".into(),
        },
        DirtyReason::KindVersionChanged {
            kind: "bond".into(),
            old: 1,
            new: 2,
        },
        DirtyReason::ParamChanged {
            field: written("beta", Some("material 'rock'"), (14, 5)),
            file: "pipelines/paper.yaml".into(),
            old: "1.1".into(),
            new: "1.05".into(),
        },
        DirtyReason::ParamChanged {
            field: written("incite.count", None, (40, 22)),
            file: "pipelines/paper.yaml".into(),
            old: "3".into(),
            new: "5".into(),
        },
        DirtyReason::ParamChanged {
            field: written("C", Some("material 'rock' (from its preset)"), (31, 5)),
            file: "pipelines/paper.yaml".into(),
            old: "5000000000000.0".into(),
            new: "(none)".into(),
        },
        DirtyReason::ParamChanged {
            field: written("defaults.dt", None, (14, 3)),
            file: "pipelines/paper.yaml".into(),
            old: "0.0001".into(),
            new: "5e-5".into(),
        },
        DirtyReason::SeedChanged,
        DirtyReason::NeedsChanged { old: 1, new: 2 },
        DirtyReason::UpstreamChanged {
            stage: "fault-bonds".into(),
        },
        DirtyReason::KeyChanged,
    ];
    let text: String = reasons.iter().map(|r| format!("{r}\n")).collect();
    insta::assert_snapshot!(text);
}

fn record(params: serde_json::Value, upstream: &[&str]) -> serde_json::Value {
    json!({
        "scheme": "edem-pipe-key-1", "hash": "sha256", "kind": "lattice", "kind_version": 1,
        "params": params, "upstream": upstream, "seed": null, "code": "c",
    })
}

#[test]
fn the_first_difference_is_named_in_the_users_spelling() {
    let text = "pipeline: p\nseed: 1\nmaterials:\n  rock:\n    preset: paper-table-6-1\n    beta: 1.1\nstages:\n  fault:\n    kind: lattice\n    material: rock\n    rows: 5\n";
    let root: serde_yaml::Value = serde_yaml::from_str(text).unwrap();
    let (serde_yaml::Value::Mapping(mut body), serde_yaml::Value::Mapping(materials)) =
        (root["stages"]["fault"].clone(), root["materials"].clone())
    else {
        panic!("mappings")
    };
    body.remove("kind");
    let spelling = Spelling::of_stage(
        &edem_pipe::pipeline::locate::KeyIndex::new(text),
        "fault",
        &body,
        Some(&materials),
        false,
    );
    let old = record(
        json!({"material": {"critical_strain": 1.1, "friction": 2.0}, "rows": 5}),
        &[],
    );
    let new = record(
        json!({"material": {"critical_strain": 1.05, "friction": 0.6}, "rows": 6}),
        &[],
    );
    let reason = dirty_reason(&old, &new, &[], &spelling, "p.yaml");
    assert_eq!(
        reason.to_string(),
        "beta 1.1 -> 1.05 in material 'rock' at p.yaml:6:5"
    );
    let new = record(
        json!({"material": {"critical_strain": 1.1, "friction": 0.6}, "rows": 5}),
        &[],
    );
    assert_eq!(
        dirty_reason(&old, &new, &[], &spelling, "p.yaml").to_string(),
        "mu 2.0 -> 0.6 in material 'rock' (from its preset) at p.yaml:10:5"
    );
    let a = record(json!({"rows": 5}), &["x1"]);
    let b = record(json!({"rows": 5}), &["x2"]);
    assert_eq!(
        dirty_reason(&a, &b, &["bonds".into()], &spelling, "p.yaml"),
        DirtyReason::UpstreamChanged {
            stage: "bonds".into()
        }
    );
    let mut c = b.clone();
    c["code"] = json!("other");
    assert!(matches!(
        dirty_reason(&b, &c, &[], &spelling, "p.yaml"),
        DirtyReason::CodeChanged { .. }
    ));
}
