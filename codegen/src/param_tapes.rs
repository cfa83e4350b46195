//! The runtime-parameter tapes: one per generated function (per thruster for the per-thruster
//! ones), with the model parameters as *inputs*, not baked constants, so one set of tapes
//! serves every parameter value (the Monte Carlos perturb parameters by name). The JIT
//! (`fathom-jit`) compiles them and the interpreter ([`crate::interp`]) evaluates them; both
//! compute what the compiled runtime-parameter code computes, in the same operations.
//!
//! As the emitter does for runtime-parameter code ([`crate::emit`], hoisting into
//! `Model::new`), parameter-only subexpressions are taken out of the per-call tapes: a node
//! is *parameter-only* when no state, speed, force or per-thruster scalar is reachable from
//! it; the parameter-only operands of the other nodes (and parameter-only outputs) are
//! *hoisted*. The [`ParamTapes::hoist`] tape computes them from the parameters (once per
//! parameter change); in the per-call tapes each hoisted node is replaced by a fresh symbol.
//!
//! Register layout of a per-call tape's inputs: the symbols of the function's `uses` (in
//! [`FUNCTIONS`] order: x, n, τ or n, V_a), then the parameters (in `Plant::param` order),
//! then the hoisted values: the last two groups are the *pre* array
//! [`ParamTapes::pre_values`] returns.

use crate::expr::{schedule, Graph, Id, Node};
use crate::tape::{Tape, TapeError};
use crate::vehicle::functions::{Kind, FUNCTIONS};
use crate::vehicle::VehicleSystem;
use std::collections::{HashMap, HashSet};

/// The per-call tapes of every generated function and the tape of the hoisted values.
pub struct ParamTapes {
    /// Parameters → hoisted parameter-only values.
    pub hoist: Tape,
    /// `functions[i][k]`: [`FUNCTIONS`]`[i]` (for thruster `k` when per thruster), inputs
    /// `uses` symbols ++ parameters ++ hoisted values.
    pub functions: Vec<Vec<Tape>>,
    /// Number of direct inputs of `functions[i]` (the `uses` symbols).
    pub n_direct: Vec<usize>,
    /// Number of parameters.
    pub n_params: usize,
}

impl ParamTapes {
    /// Build the tapes of `sys` (parameters as symbols).
    ///
    /// # Errors
    /// A tape could not be built (an unbound symbol: a bug in the equations).
    pub fn new(sys: &VehicleSystem) -> Result<ParamTapes, TapeError> {
        let g = &sys.graph;
        let groups = output_groups(sys);
        let roots: Vec<Id> = groups.iter().flatten().flatten().copied().collect();
        let params: Vec<Id> = sys.params.iter().map(|p| p.symbol).collect();
        let pre = parameter_only(g, &roots, &params);
        // Hoisted: parameter-only non-leaf operands of per-call nodes, and parameter-only
        // non-leaf outputs, in order of first use.
        let mut hoisted: Vec<Id> = Vec::new();
        let mut seen: HashSet<Id> = HashSet::new();
        let mut hoist = |id: Id| {
            if pre.contains(&id) && !g.node(id).is_leaf() && seen.insert(id) {
                hoisted.push(id);
            }
        };
        for outs in groups.iter().flatten() {
            for id in schedule(g, outs) {
                if !pre.contains(&id) {
                    g.node(id).operands().into_iter().for_each(&mut hoist);
                }
            }
            outs.iter().copied().for_each(&mut hoist);
        }
        let hoist_tape = Tape::new(g, &params, &hoisted)?;
        // The per-call graph: each hoisted node replaced by a symbol of its own.
        let mut g2: Graph = g.clone();
        let mut map = HashMap::new();
        let mut hsyms = Vec::with_capacity(hoisted.len());
        for (k, &h) in hoisted.iter().enumerate() {
            let s = g2.symbol(&format!("fathom::hoisted[{k}]"));
            map.insert(h, s);
            hsyms.push(s);
        }
        let new_roots = g2.substitute(&roots, &map);
        let mut it = new_roots.into_iter();
        let mut functions = Vec::with_capacity(FUNCTIONS.len());
        let mut n_direct = Vec::with_capacity(FUNCTIONS.len());
        for (f, group) in FUNCTIONS.iter().zip(&groups) {
            let mut inputs: Vec<Id> = f.uses.iter().flat_map(|u| u.symbols(sys)).collect();
            n_direct.push(inputs.len());
            inputs.extend_from_slice(&params);
            inputs.extend_from_slice(&hsyms);
            let mut per = Vec::with_capacity(group.len());
            for outs in group {
                let outs: Vec<Id> = it.by_ref().take(outs.len()).collect();
                per.push(Tape::new(&g2, &inputs, &outs)?);
            }
            functions.push(per);
        }
        Ok(ParamTapes {
            hoist: hoist_tape,
            functions,
            n_direct,
            n_params: params.len(),
        })
    }

    /// The *pre* array for parameter values `values`: the values, then the hoisted values.
    ///
    /// # Errors
    /// `values` does not have one value per parameter.
    pub fn pre_values(&self, values: &[f64]) -> Result<Vec<f64>, TapeError> {
        let mut hoisted = vec![0.0; self.hoist.n_outputs()];
        self.hoist.try_eval(values, &mut hoisted, &mut Vec::new())?;
        let mut pre = values.to_vec();
        pre.extend_from_slice(&hoisted);
        Ok(pre)
    }
}

/// `groups[i][k]`: the flattened outputs of [`FUNCTIONS`]`[i]` (for thruster `k` when per
/// thruster) in `sys`.
fn output_groups(sys: &VehicleSystem) -> Vec<Vec<Vec<Id>>> {
    FUNCTIONS
        .iter()
        .map(|f| match f.kind {
            Kind::Model => vec![f.shape(sys, 0).flatten()],
            Kind::PerThruster => (0..sys.n_thrusters())
                .map(|k| f.shape(sys, k).flatten())
                .collect(),
        })
        .collect()
}

/// The tapes of the *baked* code: every parameter replaced by its value in `values` (in
/// `sys.params` order) and folded ([`Graph::substitute`], as [`crate::emit`] does in its baked
/// mode), each tape's inputs the `uses` symbols alone. `tapes[i][k]` as in
/// [`ParamTapes::functions`].
///
/// # Errors
/// A tape could not be built (an unbound symbol: a bug in the equations).
pub fn folded_tapes(sys: &VehicleSystem, values: &[f64]) -> Result<Vec<Vec<Tape>>, TapeError> {
    let mut g: Graph = sys.graph.clone();
    let mut map = HashMap::new();
    for (p, &v) in sys.params.iter().zip(values) {
        let c = g.constant(v);
        map.insert(p.symbol, c);
    }
    let groups = output_groups(sys);
    let all: Vec<Id> = groups.iter().flatten().flatten().copied().collect();
    let mut it = g.substitute(&all, &map).into_iter();
    let mut tapes = Vec::with_capacity(FUNCTIONS.len());
    for (f, group) in FUNCTIONS.iter().zip(&groups) {
        let inputs: Vec<Id> = f.uses.iter().flat_map(|u| u.symbols(sys)).collect();
        let mut per = Vec::with_capacity(group.len());
        for outs in group {
            let outs: Vec<Id> = it.by_ref().take(outs.len()).collect();
            per.push(Tape::new(&g, &inputs, &outs)?);
        }
        tapes.push(per);
    }
    Ok(tapes)
}

/// The nodes reachable from `roots` that depend on no symbol other than `params`
/// (constants excluded: they stay literals).
fn parameter_only(g: &Graph, roots: &[Id], params: &[Id]) -> HashSet<Id> {
    let params: HashSet<Id> = params.iter().copied().collect();
    let mut pre = HashSet::new();
    let mut varying = HashSet::new();
    // Ascending ids: operands before the nodes that use them.
    for id in g.reachable(roots) {
        match g.node(id) {
            Node::Const(_) => {}
            Node::Sym(_) => {
                if params.contains(&id) {
                    pre.insert(id);
                } else {
                    varying.insert(id);
                }
            }
            node => {
                if node.operands().into_iter().any(|a| varying.contains(&a)) {
                    varying.insert(id);
                } else {
                    pre.insert(id);
                }
            }
        }
    }
    pre
}
