//! A bounded fuzz of `fathom merge`'s input, as `spec_fuzz` is of specs: two real shard reports
//! of one study (the paper's scenario, 4 samples, shards 1/2 and 2/2), mutated in their JSON
//! (a leaf replaced by a hostile value, an array element dropped or repeated), then read and
//! merged as `fathom merge` does. Whatever the mutation, the merge never panics, and what it
//! accepts is a whole study: the range [0, N), each index once, every sample of the study's
//! shape (one outcome per controller, one value per index when it completed, one factor per
//! parameter) and identifier index names (they become file names).

use crate::common::root;
use proptest::prelude::*;
use serde_json::Value;
use std::sync::OnceLock;
use verify::sim::{merge, run_study, study_key, Outcome, Shard, Study};

const N: usize = 4;

/// The two shard reports, as JSON (computed once).
fn shards() -> &'static [Value; 2] {
    static SHARDS: OnceLock<[Value; 2]> = OnceLock::new();
    SHARDS.get_or_init(|| {
        let model = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
        let mut scenario = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
        scenario.duration = 5.0;
        let nominal = verify::model_on(&model, None).unwrap();
        let u = verify::stability::Uncertainty::uniform(10.0);
        let run = |k| {
            let key = study_key(&model, &scenario, N, &u, 1);
            let s = run_study(
                &model,
                nominal.as_ref(),
                &scenario,
                key,
                Shard::new(k, 2).unwrap(),
                true,
                &|| {},
            )
            .unwrap();
            serde_json::to_value(s).unwrap()
        };
        [run(1), run(2)]
    })
}

/// Every leaf's JSON pointer, and every array's (for drops and repeats).
fn paths(v: &Value, at: String, leaves: &mut Vec<String>, arrays: &mut Vec<String>) {
    match v {
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| paths(x, format!("{at}/{k}"), leaves, arrays)),
        Value::Array(a) => {
            arrays.push(at.clone());
            a.iter()
                .enumerate()
                .for_each(|(i, x)| paths(x, format!("{at}/{i}"), leaves, arrays));
        }
        _ => leaves.push(at),
    }
}

/// Values that keep the JSON well-formed but attack the reader and the merge.
fn hostile() -> Vec<Value> {
    serde_json::from_str(
        r#"[0, -1, 1, 3, 4, 5, 18446744073709551615, 1e308, -1e308, 0.5, "", "x/../../ESCAPED",
            "J_z", "ok", "failed", null, true, [], {}, [0, 4], [2, 2], [4, 0]]"#,
    )
    .unwrap()
}

/// Apply one mutation to shard `s`: (kind, which path, which value).
fn mutate(shards: &mut [Value; 2], s: usize, kind: usize, pick: usize, value: usize) {
    let (mut leaves, mut arrays) = (Vec::new(), Vec::new());
    paths(&shards[s], String::new(), &mut leaves, &mut arrays);
    match kind {
        0 | 1 => {
            let p = &leaves[pick % leaves.len()];
            let h = hostile();
            if let Some(x) = shards[s].pointer_mut(p) {
                *x = h[value % h.len()].clone();
            }
        }
        _ => {
            let p = &arrays[pick % arrays.len()];
            if let Some(Value::Array(a)) = shards[s].pointer_mut(p) {
                if !a.is_empty() {
                    let i = value % a.len();
                    if kind == 2 {
                        a.remove(i);
                    } else {
                        let x = a[i].clone();
                        a.insert(i, x);
                    }
                }
            }
        }
    }
}

/// What `fathom merge` accepts is a whole study of the right shape.
fn check_whole(m: &Study) {
    let n = m.study.samples;
    assert_eq!(m.range, (0, n));
    assert_eq!(m.samples.len(), n);
    for (i, s) in m.samples.iter().enumerate() {
        assert_eq!(s.index, i);
        assert_eq!(s.outcomes.len(), m.study.controllers.len());
        assert_eq!(s.factors.len(), m.study.sampler.parameters.len());
        for o in &s.outcomes {
            if let Outcome::Ok { values, .. } = o {
                assert_eq!(values.len(), m.study.metrics.len());
            }
        }
    }
    for name in &m.study.metrics {
        assert!(name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_'));
    }
}

#[test]
fn unmutated_shards_merge_to_the_whole_study() {
    let [a, b] = shards().clone();
    let parts: Vec<Study> = [a, b]
        .into_iter()
        .map(|v| serde_json::from_value(v).unwrap())
        .collect();
    let m = merge(parts).unwrap();
    assert_eq!(m.study.samples, N);
    check_whole(&m);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// One to three mutations in either shard: an error or a whole study, never a panic.
    #[test]
    fn mutated_shards_merge_or_are_refused(muts in prop::collection::vec((0usize..2, 0usize..4, any::<usize>(), any::<usize>()), 1..4)) {
        let mut sh = shards().clone();
        for (s, kind, pick, value) in muts {
            mutate(&mut sh, s, kind, pick, value);
        }
        let parts: Result<Vec<Study>, _> = sh
            .iter()
            .map(|v| serde_json::from_str::<Study>(&v.to_string()))
            .collect();
        if let Ok(parts) = parts {
            if let Ok(m) = merge(parts) {
                check_whole(&m);
            }
        }
    }
}
