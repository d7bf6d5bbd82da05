//! The code fingerprint reruns only what an edit can change: a comment, formatting, the CLI or
//! a document reruns nothing; an edit to one stage kind's code reruns that kind's stages; an
//! edit to the kernel reruns every stage that steps a model (and an edit to the code that
//! builds models, the stages that build them too). Run on a copy of this crate's own source.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use edem_pipe::pipeline::code_parts::{KINDS, Kernel, fingerprints, tokens};

use crate::support::copy_dir;

fn tree(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("edem-code-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    copy_dir(&root.join("src"), &dir.join("src"));
    for file in ["Cargo.toml", "Cargo.lock", "README.md"] {
        std::fs::copy(root.join(file), dir.join(file)).unwrap();
    }
    dir
}

/// The kinds whose fingerprint changes when `edit` is applied to `file` of a copy.
fn rerun_by(name: &str, file: &str, edit: impl Fn(&str) -> String) -> BTreeSet<String> {
    let dir = tree(name);
    let before = fingerprints(&dir);
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = edit(&text);
    assert_ne!(edited, text, "the edit of {file} changes the file");
    std::fs::write(&path, edited).unwrap();
    let after = fingerprints(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    let changed: BTreeSet<String> = before
        .kinds
        .iter()
        .zip(&after.kinds)
        .filter(|(a, b)| a != b)
        .map(|(a, _)| a.0.clone())
        .collect();
    assert_eq!(changed.is_empty(), before.whole == after.whole);
    changed
}

fn all_kinds() -> BTreeSet<String> {
    KINDS.iter().map(|k| k.0.to_string()).collect()
}

fn set(kinds: &[&str]) -> BTreeSet<String> {
    kinds.iter().map(|k| k.to_string()).collect()
}

/// Appends a real item to a Rust file.
fn code(text: &str) -> String {
    format!("{text}\nconst _EDITED: u8 = 1;\n")
}

#[test]
fn comments_formatting_cli_and_documents_rerun_nothing() {
    let comment = |t: &str| t.replacen("\n//", "\n// an added comment line\n//", 1);
    let doc = |t: &str| t.replacen("/// ", "/// Reworded: ", 1);
    let block = |t: &str| format!("/* a block /* nested */ comment */\n{t}");
    let spaces = |t: &str| t.replacen(";\n", ";\n\n    \n", 3);
    assert_eq!(rerun_by("c1", "src/kernel/pair_pass.rs", comment), set(&[]));
    assert_eq!(rerun_by("c2", "src/stages/fault/rupture.rs", doc), set(&[]));
    assert_eq!(rerun_by("c3", "src/tables/summary.rs", block), set(&[]));
    assert_eq!(rerun_by("c4", "src/kernel/simulation.rs", spaces), set(&[]));
    assert_eq!(rerun_by("c5", "src/cli/run.rs", code), set(&[]));
    assert_eq!(
        rerun_by("c6", "src/pipeline/executor/mod.rs", code),
        set(&[])
    );
    assert_eq!(rerun_by("c7", "src/stages/plan.rs", code), set(&[]));
    // the figures are views of the tables: their code has its own fingerprint
    assert_eq!(
        rerun_by("c10", "src/stages/figures/maps.rs", code),
        set(&[])
    );
    assert_eq!(rerun_by("c11", "src/report/chart.rs", code), set(&[]));
    assert_eq!(
        rerun_by("c8", "README.md", |t| format!("{t}\nmore\n")),
        set(&[])
    );
    let dev = |t: &str| t.replacen("[dev-dependencies]", "[dev-dependencies]\nextra = \"1\"", 1);
    assert_eq!(rerun_by("c9", "Cargo.toml", dev), set(&[]));
}

#[test]
fn an_edit_to_one_kind_reruns_that_kind_only() {
    assert_eq!(
        rerun_by("k1", "src/stages/fault/rupture.rs", code),
        set(&["rupture"])
    );
    assert_eq!(
        rerun_by("k2", "src/stages/report.rs", code),
        set(&["report"])
    );
    // A file two kinds share reruns both.
    assert_eq!(
        rerun_by("k3", "src/stages/fault/incite.rs", code),
        set(&["crack-swarm", "rupture", "second-crack"])
    );
    assert_eq!(
        rerun_by("k4", "src/stages/shared/drive.rs", code),
        set(&["press", "preshear"])
    );
}

#[test]
fn a_kernel_edit_reruns_the_stages_that_step_a_model() {
    let stepping: BTreeSet<String> = KINDS
        .iter()
        .filter(|k| k.1 == Kernel::Steps)
        .map(|k| k.0.to_string())
        .collect();
    assert_eq!(rerun_by("n1", "src/kernel/pair_pass.rs", code), stepping);
    // The code that builds a model reruns the stages that build one too (not the report).
    let mut building = stepping.clone();
    building.extend(set(&["lattice", "packing", "bond"]));
    assert_eq!(rerun_by("n2", "src/kernel/elements.rs", code), building);
    // Code every kind runs reruns every kind; so does a dependency.
    assert_eq!(rerun_by("n3", "src/tables/summary.rs", code), all_kinds());
    let dep = |t: &str| t.replacen("[dependencies]", "[dependencies]\nextra = \"1\"", 1);
    assert_eq!(rerun_by("n4", "Cargo.toml", dep), all_kinds());
}

#[test]
fn tokens_keep_literals_and_drop_comments() {
    assert_eq!(
        tokens("let a = 1; // one\n/* two */ let  b =\n 2;"),
        "let a = 1; let b = 2;"
    );
    // A comment marker inside a string is part of the string.
    assert_eq!(tokens(r#"f( "a // b  c" )"#), r#"f( "a // b  c" )"#);
    assert_ne!(tokens(r#"f("a // b")"#), tokens(r#"f("a // c")"#));
    assert_eq!(tokens(r###"r#"x "y" // z"#"###), r###"r#"x "y" // z"#"###);
    let lifetimes = "fn f<'a>(c: &'a str) -> char { '/' } // '";
    assert_eq!(tokens(lifetimes), "fn f<'a>(c: &'a str) -> char { '/' }");
}

#[test]
fn every_registered_kind_has_its_fingerprint_and_its_files_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/stages");
    for kind in edem_pipe::stages::REGISTRY {
        let entry = KINDS.iter().find(|k| k.0 == kind.name);
        let (_, kernel, files) =
            entry.unwrap_or_else(|| panic!("{} has no fingerprint", kind.name));
        // A kind that integrates a model in time steps it.
        assert_eq!(kind.dynamic, *kernel == Kernel::Steps, "{}", kind.name);
        for f in files.iter() {
            assert!(root.join(f).is_file(), "{}: {f} is not a file", kind.name);
        }
    }
    assert_eq!(KINDS.len(), edem_pipe::stages::REGISTRY.len());
}

#[test]
fn a_figure_edit_changes_the_figures_fingerprint_only() {
    let dir = tree("f1");
    let before = edem_pipe::pipeline::code_parts::figures_fingerprint(&dir);
    let path = dir.join("src/stages/figures/series.rs");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, code(&text)).unwrap();
    let after = edem_pipe::pipeline::code_parts::figures_fingerprint(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_ne!(before, after);
}
