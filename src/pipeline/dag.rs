//! The stage graph: built from `needs`, checked for unknown names and cycles (the error prints
//! the cycle), ordered topologically with file order breaking ties.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use super::input_error::InputError;
use super::spec::Pipeline;
use crate::words::suggestion;

/// The order to run a pipeline's stages in (indices into `pipeline.stages`), and each stage's
/// upstream indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dag {
    /// Topological order.
    pub order: Vec<usize>,
    /// `upstream[s]`: the stages s needs, in its `needs` order.
    pub upstream: Vec<Vec<usize>>,
}

impl Dag {
    /// The stages downstream of `s` (transitively), in run order.
    pub fn descendants(&self, s: usize) -> Vec<usize> {
        let mut marked = vec![false; self.upstream.len()];
        marked[s] = true;
        let mut out = Vec::new();
        for &t in &self.order {
            if t != s && self.upstream[t].iter().any(|&u| marked[u]) {
                marked[t] = true;
                out.push(t);
            }
        }
        out
    }

    /// The stages `s` depends on (transitively) and `s` itself, in run order.
    pub fn ancestors_and_self(&self, s: usize) -> Vec<usize> {
        let mut marked = vec![false; self.upstream.len()];
        let mut stack = vec![s];
        while let Some(t) = stack.pop() {
            if !marked[t] {
                marked[t] = true;
                stack.extend(&self.upstream[t]);
            }
        }
        self.order.iter().copied().filter(|&t| marked[t]).collect()
    }
}

/// Builds and checks the graph.
pub fn build(p: &Pipeline) -> Result<Dag, InputError> {
    let by_name: HashMap<&str, usize> = p
        .stages
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.as_str(), i))
        .collect();
    let index = |name: &str| by_name.get(name).copied();
    let mut upstream = Vec::with_capacity(p.stages.len());
    for s in &p.stages {
        let mut ups = Vec::new();
        for need in &s.needs {
            let err = |message: String| {
                InputError::at(&p.file, s.position, message)
                    .in_stage(&s.name)
                    .on_field("needs")
            };
            let u = index(need).ok_or_else(|| {
                let hint = suggestion(need, p.stages.iter().map(|t| t.name.as_str()));
                err(format!(
                    "needs '{need}', which is not a stage of this pipeline{hint}"
                ))
            })?;
            if p.stages[u].name == s.name {
                return Err(err("a stage cannot need itself".into()));
            }
            if ups.contains(&u) {
                return Err(err(format!("needs '{need}' twice")));
            }
            ups.push(u);
        }
        for table in s.kind.reads {
            let writers: Vec<&str> = ups
                .iter()
                .filter(|&&u| p.stages[u].kind.writes.contains(table))
                .map(|&u| p.stages[u].name.as_str())
                .collect();
            // one model in: a whole matrix (or two stages writing one table) is ambiguous for
            // a kind that does not read each stage it needs by name
            if writers.len() > 1 && !s.kind.names_upstream {
                return Err(InputError::at(&p.file, s.position, format!(
                    "needs {} stages that write the '{table}' table ({}): a {} stage reads one; name one of them (an expansion by its name, quoted: \"{}\")",
                    writers.len(),
                    writers.join(", "),
                    s.kind.name,
                    writers[0]
                ))
                .in_stage(&s.name)
                .on_field("needs"));
            }
            if writers.is_empty() {
                return Err(InputError::at(&p.file, s.position, format!(
                    "kind '{}' reads the '{table}' table, which none of the stages it needs writes; add one to 'needs'",
                    s.kind.name
                ))
                .in_stage(&s.name)
                .on_field("needs"));
            }
        }
        upstream.push(ups);
    }
    // Kahn's algorithm, lowest file index first: linear in stages and needs (a heap of the
    // ready ones), so 10,000 stages plan in milliseconds.
    let n = p.stages.len();
    let mut remaining: Vec<usize> = upstream.iter().map(Vec::len).collect();
    let mut downstream: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (t, ups) in upstream.iter().enumerate() {
        for &u in ups {
            downstream[u].push(t);
        }
    }
    let mut ready: BinaryHeap<Reverse<usize>> =
        (0..n).filter(|&s| remaining[s] == 0).map(Reverse).collect();
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while let Some(Reverse(next)) = ready.pop() {
        done[next] = true;
        order.push(next);
        for &t in &downstream[next] {
            remaining[t] -= 1;
            if remaining[t] == 0 {
                ready.push(Reverse(t));
            }
        }
    }
    if order.len() < n {
        let cycle = find_cycle(&upstream, &done);
        let names: Vec<&str> = cycle.iter().map(|&s| p.stages[s].name.as_str()).collect();
        let first = cycle[0];
        return Err(InputError::at(
            &p.file,
            p.stages[first].position,
            format!("the stages form a cycle: {}", names.join(" -> ")),
        )
        .in_stage(&p.stages[first].name)
        .on_field("needs"));
    }
    Ok(Dag { order, upstream })
}

/// A cycle among the stages not yet done, as a closed path a -> b -> ... -> a.
fn find_cycle(upstream: &[Vec<usize>], done: &[bool]) -> Vec<usize> {
    let start = (0..upstream.len())
        .find(|&s| !done[s])
        .expect("some stage is left");
    // Walk to a needed, not-done stage until a stage repeats.
    let mut path = vec![start];
    loop {
        let last = *path.last().expect("non-empty");
        let next = upstream[last]
            .iter()
            .copied()
            .find(|&u| !done[u])
            .expect("a stage left over in Kahn's algorithm needs another left over");
        if let Some(at) = path.iter().position(|&s| s == next) {
            let mut cycle: Vec<usize> = path[at..].to_vec();
            cycle.reverse(); // needs point upstream; print in run direction
            cycle.push(cycle[0]);
            return cycle;
        }
        path.push(next);
    }
}
