//! The order in which ready stages start: the one with the most planned work on the longest
//! chain from it to the end of the pipeline first (its "upward rank", the list scheduling of
//! Topcuoglu et al.'s HEFT), ties in the order they became ready.
//!
//! A stage's work is its plan's element-steps (`budget::element_steps`): planned time steps, an
//! upper bound, times its model's elements. They are poor durations (a stage that stops when
//! its model comes to rest plans its whole allowance; the shear box's scalar bond turns cost
//! five times a rupture's per element-step) but they rank the chains well: in a simulation of the
//! paper pipeline's graph two at a time, with its stages' measured times scattered by 0.6-1.4,
//! this order ends within 1.3% of the lower bound, where the order in which stages became ready
//! ended up to 19% above it (README, "Stages side by side").

use std::collections::VecDeque;

use super::backend::Task;
use crate::pipeline::budget;
use crate::pipeline::dag::Dag;
use crate::pipeline::spec::Pipeline;

/// Every stage's upward rank in the pipeline, from its plans.
pub fn ranks(pipeline: &Pipeline, dag: &Dag) -> Vec<f64> {
    upward(
        &budget::element_steps(pipeline, dag),
        &dag.upstream,
        &dag.order,
    )
}

/// Sorts the queue by rank, highest first; ties keep their order.
pub fn order(queue: &mut VecDeque<Task>, rank: &[f64]) {
    order_by(queue, |t| t.s, rank);
}

fn order_by<T>(queue: &mut VecDeque<T>, stage: impl Fn(&T) -> usize, rank: &[f64]) {
    let at = |s: usize| rank.get(s).copied().unwrap_or(0.0);
    queue
        .make_contiguous()
        .sort_by(|a, b| at(stage(b)).total_cmp(&at(stage(a))));
}

/// A stage's work plus the largest rank among the stages that need it, computed from the end
/// of the run order (`order`, upstream first) backwards.
fn upward(work: &[f64], upstream: &[Vec<usize>], order: &[usize]) -> Vec<f64> {
    let mut below = vec![0.0f64; work.len()];
    let mut rank = vec![0.0f64; work.len()];
    for &s in order.iter().rev() {
        rank[s] = work[s] + below[s];
        for &u in &upstream[s] {
            below[u] = below[u].max(rank[s]);
        }
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0 -> 1 -> {2, 3 -> 4}, and 5 alone: the paper's crust branch (packing, bonds, the shear
    /// box, the pre-shear, the fracture) beside a stage with nothing below it.
    fn graph() -> (Vec<f64>, Vec<Vec<usize>>, Vec<usize>) {
        let work = vec![10.0, 0.0, 3.0, 2.0, 4.0, 7.0];
        let upstream = vec![vec![], vec![0], vec![1], vec![1], vec![3], vec![]];
        (work, upstream, vec![0, 5, 1, 2, 3, 4])
    }

    #[test]
    fn a_rank_is_the_work_of_the_longest_chain_from_the_stage_to_the_end() {
        let (work, upstream, order) = graph();
        assert_eq!(
            upward(&work, &upstream, &order),
            [16.0, 6.0, 3.0, 6.0, 4.0, 7.0]
        );
    }

    #[test]
    fn the_queue_starts_the_longest_chain_first_and_keeps_the_order_of_ties() {
        let (work, upstream, order) = graph();
        let rank = upward(&work, &upstream, &order);
        let mut queue: VecDeque<usize> = [5, 2, 3, 0].into();
        order_by(&mut queue, |&s| s, &rank);
        assert_eq!(Vec::from(queue), [0, 5, 3, 2]);
        let mut ties: VecDeque<usize> = [3, 1, 9].into();
        order_by(&mut ties, |&s| s, &rank);
        assert_eq!(Vec::from(ties), [3, 1, 9], "6, 6 and an unknown stage's 0");
    }
}
