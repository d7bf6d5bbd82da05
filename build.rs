//! Build script: the code fingerprints (src/pipeline/code_parts.rs says what each covers). One
//! per stage kind, so that an edit to one kind's code reruns only its stages, a comment or a
//! CLI edit reruns nothing, and an edit to the kernel reruns every stage that steps a model.

#[path = "src/pipeline/code_parts.rs"]
#[allow(dead_code)]
mod code_parts;

use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    for input in ["src", "Cargo.lock", "Cargo.toml"] {
        println!("cargo:rerun-if-changed={input}");
    }
    let f = code_parts::fingerprints(&root);
    let kinds: Vec<String> = f.kinds.iter().map(|(k, h)| format!("{k}={h}")).collect();
    println!("cargo:rustc-env=EDEM_CODE_FINGERPRINT={}", f.whole);
    println!("cargo:rustc-env=EDEM_KIND_FINGERPRINTS={}", kinds.join(";"));
    println!(
        "cargo:rustc-env=EDEM_FIGURES_FINGERPRINT={}",
        code_parts::figures_fingerprint(&root)
    );
}
