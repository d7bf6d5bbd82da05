//! The layers point one way: cli -> pipeline -> stages -> {tables, analysis, report} -> kernel. A file
//! may use its own layer and the layers below it; `words` (the "did you mean" helper) sits
//! below everything and imports nothing of ours; the kernel imports nothing of ours and does
//! no I/O; the kernel's modules import one another without a loop.
//!
//! The check reads the `use` lines and `crate::` paths of every file under src/ (a small
//! parser over the text: enough for how this crate writes its imports), so that CI fails the
//! moment a lower layer reaches up.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The rank of each layer; a file may import from layers of lower rank and from its own.
/// `tables`, `analysis` and `report` share a rank but are separate: none imports another.
fn rank(layer: &str) -> Option<u8> {
    Some(match layer {
        "words" => 0,
        "kernel" => 1,
        "tables" | "analysis" | "report" => 2,
        "stages" => 3,
        "pipeline" => 4,
        "cli" => 5,
        "lib" | "main" => 6,
        _ => return None,
    })
}

/// A source file: its module path (`["kernel", "pore_law"]`) and text.
struct Source {
    path: String,
    module: Vec<String>,
    text: String,
}

fn sources(root: &Path) -> Vec<Source> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    walk(root, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let relative = p.strip_prefix(root).unwrap().with_extension("");
            let mut module: Vec<String> = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if module.last().is_some_and(|m| m == "mod") {
                module.pop();
            }
            Source {
                path: format!("src/{}", p.strip_prefix(root).unwrap().display()),
                module,
                text: std::fs::read_to_string(&p).unwrap(),
            }
        })
        .collect()
}

/// The modules of ours a file refers to, as absolute module paths, with the line they are on.
/// `super::` is resolved against the file's module (a `mod.rs` is its own module).
fn references(source: &Source) -> Vec<(usize, Vec<String>)> {
    let mut out = Vec::new();
    let mut in_test = false;
    for (n, line) in source.text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        if code.trim_start().starts_with("#[cfg(test)]") {
            in_test = true;
        }
        if in_test {
            continue;
        }
        let mut rest = code;
        while let Some(at) = rest.find("crate::").or_else(|| rest.find("super::")) {
            let (head, tail) = rest.split_at(at);
            let boundary = head
                .chars()
                .last()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            let mut path: Vec<String> = Vec::new();
            let mut segments = tail.split("::").peekable();
            let mut base: Vec<String> = Vec::new();
            match segments.next() {
                Some("crate") => {}
                Some("super") => {
                    base = source.module.clone();
                    base.pop();
                    while segments.peek() == Some(&"super") {
                        segments.next();
                        base.pop();
                    }
                }
                _ => {}
            }
            let mut braces = Vec::new();
            for s in segments {
                if let Some(inside) = s.strip_prefix('{') {
                    // `crate::{kernel, tables::Table}`: each item names a module
                    let list = tail[tail.find('{').unwrap_or(0) + 1..]
                        .split('}')
                        .next()
                        .unwrap_or(inside);
                    for item in list.split(',') {
                        let word: String = item
                            .trim()
                            .chars()
                            .take_while(|c| c.is_alphanumeric() || *c == '_')
                            .collect();
                        if !word.is_empty() && !word.chars().next().is_some_and(char::is_uppercase)
                        {
                            braces.push(word);
                        }
                    }
                    break;
                }
                let word: String = s
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if word.is_empty() || word.chars().next().is_some_and(char::is_uppercase) {
                    break;
                }
                path.push(word.clone());
                if s.len() != word.len() {
                    break;
                }
            }
            if boundary {
                let mut full = base;
                full.extend(path);
                if braces.is_empty() {
                    if !full.is_empty() {
                        out.push((n + 1, full));
                    }
                } else {
                    for b in braces {
                        let mut item = full.clone();
                        item.push(b);
                        out.push((n + 1, item));
                    }
                }
            }
            rest = &tail[tail.find("::").map_or(tail.len(), |i| i + 2)..];
        }
    }
    out
}

/// Every import against the layers, the kernel's I/O and its import loops, in words.
fn violations(sources: &[Source]) -> Vec<String> {
    let mut found = Vec::new();
    let layer = |module: &[String]| -> String {
        match module.first().map(String::as_str) {
            None | Some("lib") => "lib".into(),
            Some(m) => m.to_string(),
        }
    };
    let mut kernel_graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for s in sources {
        let from = layer(&s.module);
        let Some(from_rank) = rank(&from) else {
            found.push(format!("{}: not in any layer", s.path));
            continue;
        };
        for (line, target) in references(s) {
            let to = layer(&target);
            let Some(to_rank) = rank(&to) else { continue };
            let same = to == from;
            if !same && (to_rank > from_rank || (to_rank == from_rank && from != "lib")) {
                found.push(format!(
                    "{}:{line}: {from} imports {} from {to}, a layer above it or beside it",
                    s.path,
                    target.join("::")
                ));
            }
            if from == "kernel"
                && same
                && let (Some(a), Some(b)) = (s.module.get(1), target.get(1))
                && a != b
            {
                kernel_graph.entry(a.clone()).or_default().insert(b.clone());
            }
        }
        if from == "kernel" {
            for (n, line) in s.text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for io in [
                    "std::fs",
                    "std::io",
                    "std::env",
                    "std::time",
                    "println!",
                    "eprintln!",
                    "print!(",
                ] {
                    if code.contains(io) {
                        found.push(format!(
                            "{}:{}: the kernel does no I/O ({io})",
                            s.path,
                            n + 1
                        ));
                    }
                }
            }
        }
    }
    if let Some(cycle) = cycle(&kernel_graph) {
        found.push(format!(
            "the kernel's modules import in a loop: {}",
            cycle.join(" -> ")
        ));
    }
    found
}

/// A loop in a module graph, if there is one.
fn cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == node) {
            let mut c = path[at..].to_vec();
            c.push(node.to_string());
            return Some(c);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|k| visit(k, graph, &mut Vec::new(), &mut done))
}

fn fake(path: &str, text: &str) -> Source {
    let module: Vec<String> = path
        .trim_start_matches("src/")
        .trim_end_matches(".rs")
        .trim_end_matches("/mod")
        .split('/')
        .map(String::from)
        .collect();
    Source {
        path: path.into(),
        module,
        text: text.into(),
    }
}

#[test]
fn every_import_points_down_the_layers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = violations(&sources(&root));
    assert!(
        found.is_empty(),
        "imports against the layers:\n{}",
        found.join("\n")
    );
}

#[test]
fn a_lower_layer_importing_a_higher_one_is_caught() {
    let wrong = [
        fake(
            "src/kernel/pore_law.rs",
            "use crate::pipeline::spec::Pipeline;\n",
        ),
        fake(
            "src/tables/state.rs",
            "fn f() { crate::stages::kind(\"x\"); }\n",
        ),
        fake(
            "src/stages/fault/rupture.rs",
            "use super::super::super::pipeline::dag;\n",
        ),
        fake(
            "src/analysis/rupture_front.rs",
            "use crate::tables::Table;\n",
        ),
        fake(
            "src/kernel/energy.rs",
            "fn f() { std::fs::write(\"x\", \"y\").ok(); }\n",
        ),
        fake("src/kernel/a.rs", "use super::b::X;\n"),
        fake("src/kernel/b.rs", "use super::a::Y;\n"),
        fake("src/words.rs", "use crate::{kernel, tables::Table};\n"),
    ];
    let found = violations(&wrong);
    let expect = [
        "src/kernel/pore_law.rs:1: kernel imports pipeline::spec from pipeline",
        "src/tables/state.rs:1: tables imports stages::kind from stages",
        "src/stages/fault/rupture.rs:1: stages imports pipeline::dag from pipeline",
        "src/analysis/rupture_front.rs:1: analysis imports tables from tables",
        "src/kernel/energy.rs:1: the kernel does no I/O (std::fs)",
        "the kernel's modules import in a loop: a -> b -> a",
        "src/words.rs:1: words imports kernel from kernel",
        "src/words.rs:1: words imports tables from tables",
    ];
    for e in expect {
        assert!(
            found.iter().any(|f| f.starts_with(e)),
            "expected '{e}' among:\n{}",
            found.join("\n")
        );
    }
    let right = [
        fake(
            "src/stages/fault/rupture.rs",
            "use crate::kernel::BreakCause;\nuse super::front::x;\nuse crate::tables::Table;\n",
        ),
        fake("src/cli/run.rs", "use crate::pipeline::executor;\n"),
        fake(
            "src/kernel/pore_springs.rs",
            "use super::pore_law::BreakCause;\n",
        ),
    ];
    assert_eq!(violations(&right), Vec::<String>::new());
}
