//! Where the networks spend their time: per-operator counts and timings of an optimised
//! tract plan.
//!
//! tract's own profiler lives in its command-line tool, which this project does not ship;
//! these two functions give the same answer from inside a program (the `model_profile`
//! bench prints them). The timings wrap each node's evaluation in the plan's normal order,
//! so they add up to the whole run minus the plan's bookkeeping.

use std::collections::BTreeMap;
use std::time::Instant;

use tract_onnx::prelude::*;
use tract_onnx::tract_core::internal::Cost;
use tract_onnx::tract_core::plan::{SimpleState, eval};

/// The time one kind of operator takes in a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct OpCost {
    /// The operator's name as tract reports it (e.g. `OptMatMul`, `DepthWise`).
    pub op: String,
    /// How many nodes of the plan run this operator.
    pub nodes: usize,
    /// Mean time per run over all those nodes (ms).
    pub mean_ms: f64,
}

/// How many nodes of each operator a model has, sorted by name.
///
/// On an optimised model this shows what tract fused: a convolution left next to its bias
/// `Add` and activation `Max`/`Min` nodes means the epilogue was not folded into the
/// matrix product.
pub fn op_counts(model: &TypedModel) -> Vec<(String, usize)> {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for node in model.nodes() {
        *counts.entry(node.op().name().to_string()).or_default() += 1;
    }
    counts.into_iter().collect()
}

/// The time one node of a plan takes.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeCost {
    /// The node's id in the plan's model.
    pub id: usize,
    /// The node's name (from the source graph, with tract's suffixes).
    pub name: String,
    /// Its operator's name.
    pub op: String,
    /// Mean time per run (ms).
    pub mean_ms: f64,
    /// Multiply-adds per run, as the operator declares them (0 for data movement).
    pub multiply_adds: f64,
}

/// The multiply-adds one node declares (tract's `Cost::FMA`), summed over datum types.
fn node_multiply_adds(model: &TypedModel, id: usize) -> f64 {
    let node = model.node(id);
    let Ok(facts) = model.node_input_facts(id) else {
        return 0.0;
    };
    node.op
        .cost(&facts)
        .map(|costs| {
            costs
                .iter()
                .filter(|(c, _)| matches!(c, Cost::FMA(_)))
                .filter_map(|(_, n)| n.to_i64().ok())
                .map(|n| n as f64)
                .sum()
        })
        .unwrap_or(0.0)
}

/// The multiply-adds of one run of a model (its convolutions and matrix products).
pub fn multiply_adds(model: &TypedModel) -> f64 {
    (0..model.nodes().len())
        .map(|id| node_multiply_adds(model, id))
        .sum()
}

/// Wall-clock seconds since an arbitrary start: the default clock of [`profile_plan`].
pub fn wall_clock() -> f64 {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// Runs `plan` on `inputs` `runs` times (after one untimed warm-up run) and returns the
/// mean time of every node, most expensive first, plus the mean total per run (ms).
///
/// `clock` gives seconds: [`wall_clock`], or a per-thread CPU clock, which leaves out the
/// time other processes held the core on a shared machine.
pub fn profile_plan(
    plan: &Arc<TypedRunnableModel>,
    inputs: &TVec<TValue>,
    runs: usize,
    clock: &dyn Fn() -> f64,
) -> TractResult<(Vec<NodeCost>, f64)> {
    let mut state = SimpleState::new(plan)?;
    state.run(inputs.clone())?;
    let mut seconds: BTreeMap<usize, f64> = BTreeMap::new();
    let start = clock();
    for _ in 0..runs {
        state.run_plan_with_eval(inputs.clone(), |ctx, op_state, node, node_inputs| {
            let t = clock();
            let out = eval(ctx, op_state, node, node_inputs);
            *seconds.entry(node.id).or_default() += clock() - t;
            out
        })?;
    }
    let runs_f = runs.max(1) as f64;
    let total_ms = (clock() - start) * 1e3 / runs_f;
    let model = plan.model();
    let mut costs: Vec<NodeCost> = seconds
        .into_iter()
        .map(|(id, s)| {
            let node = model.node(id);
            NodeCost {
                id,
                name: node.name.clone(),
                op: node.op().name().to_string(),
                mean_ms: s * 1e3 / runs_f,
                multiply_adds: node_multiply_adds(model, id),
            }
        })
        .collect();
    costs.sort_by(|a, b| b.mean_ms.total_cmp(&a.mean_ms));
    Ok((costs, total_ms))
}

/// Sums node costs per operator kind, most expensive first.
pub fn by_op(nodes: &[NodeCost]) -> Vec<OpCost> {
    let mut by_op: BTreeMap<&str, (usize, f64)> = BTreeMap::new();
    for n in nodes {
        let entry = by_op.entry(&n.op).or_default();
        entry.0 += 1;
        entry.1 += n.mean_ms;
    }
    let mut costs: Vec<OpCost> = by_op
        .into_iter()
        .map(|(op, (nodes, mean_ms))| OpCost {
            op: op.to_string(),
            nodes,
            mean_ms,
        })
        .collect();
    costs.sort_by(|a, b| b.mean_ms.total_cmp(&a.mean_ms));
    costs
}
