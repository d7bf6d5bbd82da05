//! `edem-pipe dag`: the stages and what they need, as text or Graphviz dot.

use std::path::Path;

use super::{Exit, load};

/// Prints the graph.
pub fn dag(pipeline: &Path, dot: bool) -> Exit {
    let loaded = match load(pipeline, None) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::BadInput;
        }
    };
    let p = &loaded.pipeline;
    if dot {
        println!("digraph \"{}\" {{", p.name);
        for s in &loaded.dag.order {
            let stage = &p.stages[*s];
            println!(
                "  \"{}\" [label=\"{}\\n({})\"];",
                stage.name, stage.name, stage.kind.name
            );
            for need in &stage.needs {
                println!("  \"{need}\" -> \"{}\";", stage.name);
            }
        }
        println!("}}");
    } else {
        for s in &loaded.dag.order {
            let stage = &p.stages[*s];
            let needs = if stage.needs.is_empty() {
                String::new()
            } else {
                format!(" <- {}", stage.needs.join(", "))
            };
            println!("{} ({}){needs}", stage.name, stage.kind.name);
        }
    }
    Exit::Ok
}
