//! The code fingerprints: which source a stage's results can depend on, hashed without what
//! cannot change a result. build.rs includes this file (`#[path]`) and hashes the crate at
//! build time; the crate's tests run it on small source trees. It uses std and sha2 only.
//!
//! A stage kind's fingerprint covers, in this order:
//! - `Cargo.lock` (dependency versions) and the `[dependencies]` of `Cargo.toml`;
//! - the code every kind runs: `src/tables`, `src/analysis`, `src/words.rs` and everything
//!   under `src/stages` that no kind owns (its `mod.rs`, `params`, the shared scene, rest,
//!   random draws);
//! - the files the kind owns ([`KINDS`]): an edit to one kind's code reruns its stages only,
//!   and what depends on them if their tables change;
//! - the kernel: all of `src/kernel` for a kind that steps a model, and only the files that
//!   build one ([`MODEL_FILES`]) for a kind that builds one without stepping it (lattice,
//!   packing, bond), and none of it for the report.
//!
//! Never covered: comments and doc comments, whitespace between tokens (so `cargo fmt` reruns
//! nothing), `src/cli`, `src/pipeline` (how a run is driven: what it changes of a result
//! reaches the key through the resolved parameters and the key scheme's version), `src/main.rs`,
//! `src/lib.rs`, README and every other document. `src/stages/plan.rs` (checks before a run,
//! which refuse or accept but never change a result) is not covered either.

use std::fs;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

/// What of the kernel a kind runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// All of it: the kind steps a model.
    Steps,
    /// The files that build a model ([`MODEL_FILES`]).
    Builds,
    /// None of it (the report reads tables).
    None,
}

use Kernel::{Builds, Steps};

/// Each kind, what of the kernel it runs, and the files under `src/stages` it owns.
pub const KINDS: &[(&str, Kernel, &[&str])] = &[
    ("lattice", Builds, &["fault/lattice.rs"]),
    (
        "packing",
        Builds,
        &["crust/packing.rs", "crust/placement.rs"],
    ),
    ("bond", Builds, &["shared/bond.rs"]),
    (
        "press",
        Steps,
        &[
            "shared/drive.rs",
            "shared/support_motion.rs",
            "shared/demand.rs",
        ],
    ),
    (
        "preshear",
        Steps,
        &[
            "shared/drive.rs",
            "shared/support_motion.rs",
            "shared/demand.rs",
        ],
    ),
    (
        "critical",
        Steps,
        &["shared/critical.rs", "shared/demand.rs"],
    ),
    (
        "rupture",
        Steps,
        &[
            "fault/rupture.rs",
            "fault/rupture_figures.rs",
            "fault/front.rs",
            "fault/incite.rs",
            "fault/barrier.rs",
        ],
    ),
    (
        "second-crack",
        Steps,
        &["fault/second_crack.rs", "fault/incite.rs"],
    ),
    (
        "crack-swarm",
        Steps,
        &["fault/crack_swarm.rs", "fault/incite.rs"],
    ),
    (
        "wave-speed",
        Steps,
        &["fault/wave_speed.rs", "fault/wave_measure.rs"],
    ),
    ("report", Kernel::None, &["report.rs"]),
    ("collect", Kernel::None, &["collect.rs"]),
    (
        "calibrate",
        Kernel::None,
        &[
            "calibrate/mod.rs",
            "calibrate/design.rs",
            "calibrate/misfit.rs",
            "calibrate/outcome.rs",
            "calibrate/params.rs",
            "calibrate/search.rs",
            "calibrate/simplex.rs",
        ],
    ),
    ("compress", Steps, &["crust/compress.rs"]),
    (
        "shear-box",
        Steps,
        &["crust/shear_box.rs", "crust/compress.rs"],
    ),
    ("fracture-by-beta", Steps, &["crust/fracture_by_beta.rs"]),
];

/// The kernel files that build a model without stepping it (elements, lattices, materials,
/// pore springs and their laws' types).
pub const MODEL_FILES: &[&str] = &[
    "mod.rs",
    "elements.rs",
    "lattice.rs",
    "material.rs",
    "pore_springs.rs",
    "pore_law.rs",
    "strength.rs",
];

/// Under `src/stages`, never covered: checks, not results (`plan.rs`), the fidelity
/// presets, whose values reach a result only through the resolved parameters that the key
/// hashes anyway (`dt_fraction`, `integrator`, `effects`), and the pictures drawn from the
/// tables (`figures/`, covered by [`figures_fingerprint`] instead).
const NOT_RESULTS: &[&str] = &["plan.rs", "params/fidelity.rs"];

/// Under `src/stages`, folders never covered (see [`NOT_RESULTS`]).
const NOT_RESULTS_FOLDERS: &[&str] = &["figures/"];

/// The fingerprint of what draws the pictures: `src/stages/figures` and `src/report/chart.rs`
/// with its font. A cached stage whose `figures/` were drawn by other code is redrawn.
pub fn figures_fingerprint(root: &Path) -> String {
    let src = root.join("src");
    let mut paths = Vec::new();
    files(&src.join("stages").join("figures"), &mut paths);
    paths.push(src.join("report").join("chart.rs"));
    paths.sort();
    let mut h = Sha256::new();
    hash_file(&mut h, root, &root.join("Cargo.lock"), false);
    for path in &paths {
        hash_file(&mut h, root, path, true);
    }
    if let Ok(font) = fs::read(src.join("report").join("DejaVuSans.ttf")) {
        h.update(&font);
    }
    hex(&h.finalize())
}

/// The fingerprints of a source tree: one per kind, and the whole (a hash of them all).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fingerprints {
    /// (kind, sha256 hex), in [`KINDS`] order.
    pub kinds: Vec<(String, String)>,
    /// sha256 hex of every kind's fingerprint: what `--version` prints.
    pub whole: String,
}

/// The fingerprints of the crate at `root`.
pub fn fingerprints(root: &Path) -> Fingerprints {
    let src = root.join("src");
    let mut common = Sha256::new();
    hash_file(&mut common, root, &root.join("Cargo.lock"), false);
    let manifest = fs::read_to_string(root.join("Cargo.toml")).unwrap_or_default();
    common.update(dependencies(&manifest).as_bytes());
    let owned: Vec<&str> = KINDS.iter().flat_map(|k| k.2.iter().copied()).collect();
    let mut shared = Vec::new();
    files(&src.join("tables"), &mut shared);
    files(&src.join("analysis"), &mut shared);
    shared.push(src.join("words.rs"));
    let mut stages = Vec::new();
    files(&src.join("stages"), &mut stages);
    stages.retain(|p| {
        let rel = relative(&src.join("stages"), p);
        !owned.contains(&rel.as_str())
            && !NOT_RESULTS.contains(&rel.as_str())
            && !NOT_RESULTS_FOLDERS.iter().any(|f| rel.starts_with(f))
    });
    shared.extend(stages);
    shared.sort();
    for path in &shared {
        hash_file(&mut common, root, path, true);
    }
    let mut kernel = Vec::new();
    files(&src.join("kernel"), &mut kernel);
    kernel.sort();
    let mut kinds = Vec::new();
    let mut whole = Sha256::new();
    for (kind, steps, own) in KINDS {
        let mut h = common.clone();
        h.update(b"\0kind\0");
        for file in own.iter() {
            hash_file(&mut h, root, &src.join("stages").join(file), true);
        }
        h.update(b"\0kernel\0");
        for path in &kernel {
            let rel = relative(&src.join("kernel"), path);
            let runs = match steps {
                Steps => true,
                Builds => MODEL_FILES.contains(&rel.as_str()),
                Kernel::None => false,
            };
            if runs {
                hash_file(&mut h, root, path, true);
            }
        }
        let hex = hex(&h.finalize());
        whole.update(kind.as_bytes());
        whole.update(hex.as_bytes());
        kinds.push((kind.to_string(), hex));
    }
    Fingerprints {
        kinds,
        whole: hex(&whole.finalize()),
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files(&path, out);
        } else {
            out.push(path);
        }
    }
}

fn relative(base: &Path, path: &Path) -> String {
    let rel = path.strip_prefix(base).unwrap_or(path);
    rel.to_string_lossy().replace('\\', "/")
}

/// Hashes a file's path (relative to `root`) and its bytes, or its tokens if `code` and it is
/// Rust source. A missing file hashes as absent.
fn hash_file(h: &mut Sha256, root: &Path, path: &Path, code: bool) {
    h.update(relative(root, path).as_bytes());
    h.update([0u8]);
    let Ok(bytes) = fs::read(path) else {
        h.update(b"absent");
        return;
    };
    let rust = path.extension().is_some_and(|x| x == "rs");
    let content = match std::str::from_utf8(&bytes) {
        Ok(text) if code && rust => tokens(text).into_bytes(),
        _ => bytes,
    };
    h.update((content.len() as u64).to_le_bytes());
    h.update(&content);
}

/// The `[dependencies]` section of a Cargo.toml, comments and blank lines dropped: dev and
/// build dependencies, profiles and package metadata change no result.
pub fn dependencies(manifest: &str) -> String {
    let mut out = String::new();
    let mut inside = false;
    for line in manifest.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') {
            inside = line == "[dependencies]";
            continue;
        }
        if inside && !line.is_empty() {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// Rust source without its comments, and with each run of whitespace between tokens made one
/// space: what the compiler sees, as far as a fingerprint needs. String and character
/// literals are kept as written.
pub fn tokens(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut k = 0;
    let mut space = false;
    let push = |out: &mut String, space: &mut bool, s: &[char]| {
        if *space && !out.is_empty() {
            out.push(' ');
        }
        *space = false;
        out.extend(s.iter());
    };
    while k < c.len() {
        let next = c.get(k + 1).copied();
        if c[k] == '/' && next == Some('/') {
            while k < c.len() && c[k] != '\n' {
                k += 1;
            }
            space = true;
        } else if c[k] == '/' && next == Some('*') {
            let mut depth = 0;
            while k < c.len() {
                let after = c.get(k + 1).copied();
                if c[k] == '/' && after == Some('*') {
                    depth += 1;
                    k += 2;
                } else if c[k] == '*' && after == Some('/') {
                    depth -= 1;
                    k += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    k += 1;
                }
            }
            space = true;
        } else if c[k].is_whitespace() {
            k += 1;
            space = true;
        } else if c[k] == '"' || raw_string_start(&c, k).is_some() {
            let end = literal_end(&c, k);
            push(&mut out, &mut space, &c[k..end]);
            k = end;
        } else if c[k] == '\'' {
            let end = char_literal_end(&c, k).unwrap_or(k + 1);
            push(&mut out, &mut space, &c[k..end]);
            k = end;
        } else {
            let mut end = k + 1;
            if is_ident(c[k]) {
                while end < c.len() && is_ident(c[end]) && raw_string_start(&c, end).is_none() {
                    end += 1;
                }
            }
            push(&mut out, &mut space, &c[k..end]);
            k = end;
        }
    }
    out
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// If a raw string (`r"`, `r#"`, `br"`) starts at `k`: the number of `#`.
fn raw_string_start(c: &[char], k: usize) -> Option<usize> {
    if k > 0 && is_ident(c[k - 1]) && !(c[k - 1] == 'b' && c[k] == 'r') {
        return None;
    }
    let mut j = k;
    if c.get(j) == Some(&'b') {
        j += 1;
    }
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let mut hashes = 0;
    while c.get(j) == Some(&'#') {
        hashes += 1;
        j += 1;
    }
    (c.get(j) == Some(&'"')).then_some(hashes)
}

/// The end (exclusive) of the string literal that starts at `k`.
fn literal_end(c: &[char], k: usize) -> usize {
    if let Some(hashes) = raw_string_start(c, k) {
        let mut j = k;
        while c[j] != '"' {
            j += 1;
        }
        j += 1;
        while j < c.len() {
            if c[j] == '"' && (1..=hashes).all(|h| c.get(j + h) == Some(&'#')) {
                return j + 1 + hashes;
            }
            j += 1;
        }
        return c.len();
    }
    let mut j = k + 1;
    while j < c.len() {
        match c[j] {
            '\\' => j += 2,
            '"' => return j + 1,
            _ => j += 1,
        }
    }
    c.len()
}

/// The end (exclusive) of a character literal at `k`, or None for a lifetime.
fn char_literal_end(c: &[char], k: usize) -> Option<usize> {
    if c.get(k + 1) == Some(&'\\') {
        let mut j = k + 2;
        while j < c.len() && c[j] != '\'' {
            j += 1;
        }
        return Some((j + 1).min(c.len()));
    }
    (c.get(k + 2) == Some(&'\'')).then_some(k + 3)
}
