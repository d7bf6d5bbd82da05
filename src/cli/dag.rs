//! `edem-pipe dag`: the stages and what they need, as text or Graphviz dot.

use std::fmt::Write as _;

use super::Loaded;

/// The graph as text (`stage (kind) <- needs`) or as Graphviz dot.
pub fn dag(loaded: &Loaded, dot: bool) -> String {
    let p = &loaded.pipeline;
    let mut out = String::new();
    if dot {
        let _ = writeln!(out, "digraph \"{}\" {{", p.name);
        for s in &loaded.dag.order {
            let stage = &p.stages[*s];
            let _ = writeln!(
                out,
                "  \"{}\" [label=\"{}\\n({})\"];",
                stage.name, stage.name, stage.kind.name
            );
            for need in &stage.needs {
                let _ = writeln!(out, "  \"{need}\" -> \"{}\";", stage.name);
            }
        }
        out.push_str("}\n");
    } else {
        for s in &loaded.dag.order {
            let stage = &p.stages[*s];
            let needs = if stage.needs.is_empty() {
                String::new()
            } else {
                format!(" <- {}", stage.needs.join(", "))
            };
            let _ = writeln!(out, "{} ({}){needs}", stage.name, stage.kind.name);
        }
    }
    out
}
