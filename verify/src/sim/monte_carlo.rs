//! Monte Carlo simulation: N full closed-loop runs of a scenario on perturbed plants, with the
//! controllers designed on the nominal model (as the stability Monte Carlo does), summarised
//! per controller as the distribution of every index of `metrics`.
//!
//! **Samples.** What is perturbed and by how much is an [`Uncertainty`] (groups with their own
//! ranges, W and B optionally correlated; [`crate::uncertainty`]), resolved into the
//! study's [`UncertainParameter`]s, which take D draws per sample. Sample i (0-based) takes
//! draws iD, …, iD + D − 1 of the SplitMix64 stream seeded with the user's seed: its own seed
//! s_i = seed + iD·γ ([`sample_seed`]) starts SplitMix64 exactly there, and its factors are
//! 1 + (P_j/100)·u_{draw_j} ([`sample_factors`]). A sample therefore depends only on (seed, i,
//! D): any subset of samples can be run anywhere, in any order, and the samples are
//! consecutive, non-overlapping pieces of one stream (so the stability Monte Carlo, which
//! shares this sampler, draws what it drew when it read the stream sequentially).
//!
//! **Shards.** [`Shard`] K/M runs the K-th (1-based) of M contiguous index ranges,
//! [⌊(K−1)N/M⌋, ⌊KN/M⌋). [`merge`] joins the [`Study`] reports of all M shards into the report
//! of the unsharded run: the samples are the same values, and the summary is recomputed from
//! them in index order, so the merged report equals the unsharded one bit for bit (the
//! `timing` field aside).
//!
//! **Summary.** Per controller and index: min, the 5th, 25th, 50th, 75th and 95th percentiles
//! (linear interpolation between order statistics, Hyndman & Fan type 7), max and mean (summed
//! in index order), over the samples whose run completed; the failed samples are counted per
//! [`FailureKind`] and listed (index, seed, category, time, error, factors). The worst sample is the one with the largest J_E.

use super::run::{run_indices, Plant, RunIndices};
use super::setup::Setup;
use super::{FailureKind, SimError};
use crate::indices as metrics;
use crate::model::VehicleModel;
use crate::scenario::Scenario;
use crate::uncertainty::{
    draws, perturbed_plant, uncertain_parameters, SplitMix64, UncertainParameter, Uncertainty,
};
use fathom_control::{Controller, Structure};
use model_spec::Model;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Largest number of samples of one study (the memory of the per-sample records, about
/// 0.5 kB each, stays below 100 MB).
pub const MAX_SAMPLES: usize = 100_000;

/// SplitMix64's increment (the golden-ratio constant).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The seed of sample `i` of a study whose samples take `n_draws` draws each: the SplitMix64
/// state after the i·n_draws draws of the earlier samples from the stream seeded with
/// `seed`, i.e. seed + i·n_draws·γ (wrapping).
pub fn sample_seed(seed: u64, i: usize, n_draws: usize) -> u64 {
    seed.wrapping_add((i as u64).wrapping_mul(n_draws as u64).wrapping_mul(GAMMA))
}

/// The parameter factors of the sample with seed `s`: 1 + (P_j/100)·u_{draw_j} per parameter,
/// u_0, u_1, … the uniform [−1, 1] draws of SplitMix64(s).
pub fn sample_factors(s: u64, params: &[UncertainParameter]) -> Vec<f64> {
    let mut rng = SplitMix64::new(s);
    let u: Vec<f64> = (0..draws(params)).map(|_| rng.uniform_pm1()).collect();
    params
        .iter()
        .map(|p| 1.0 + p.pct / 100.0 * u[p.draw])
        .collect()
}

/// The samples of one study: its seed, what is uncertain and the resolved parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sampler {
    /// The user's seed; sample i's stream seed is the i-th SplitMix64 output from it.
    pub seed: u64,
    /// What is uncertain and by how much (± percent per group, W/B correlation).
    pub uncertainty: Uncertainty,
    /// The perturbed parameters (SNAME names, nominal values, group, range, draw).
    pub parameters: Vec<UncertainParameter>,
}

impl Sampler {
    /// The sampler of `model` under `uncertainty`, seeded with `seed`.
    pub fn new(model: &Model, uncertainty: &Uncertainty, seed: u64) -> Self {
        Sampler {
            seed,
            uncertainty: uncertainty.clone(),
            parameters: uncertain_parameters(model, uncertainty),
        }
    }
    /// Sample `i`'s seed s_i ([`sample_seed`]).
    pub fn seed_of(&self, i: usize) -> u64 {
        sample_seed(self.seed, i, draws(&self.parameters))
    }
    /// Sample `i`'s seed and factors.
    pub fn sample(&self, i: usize) -> (u64, Vec<f64>) {
        let s = self.seed_of(i);
        (s, sample_factors(s, &self.parameters))
    }
    /// The perturbed parameter values (name, nominal × factor) of a sample's `factors`.
    pub fn overrides(&self, factors: &[f64]) -> Vec<(String, f64)> {
        self.parameters
            .iter()
            .zip(factors)
            .map(|(p, f)| (p.name.clone(), p.nominal * f))
            .collect()
    }
    /// (parameter, factor) of a sample's `factors`.
    pub fn named_factors(&self, factors: &[f64]) -> Vec<(String, f64)> {
        self.parameters
            .iter()
            .zip(factors)
            .map(|(p, f)| (p.name.clone(), *f))
            .collect()
    }
}

/// The K-th of M contiguous sample ranges (1 ≤ K ≤ M ≤ [`MAX_SAMPLES`]); made by
/// [`Shard::new`], which refuses other values (the CLI parses the `--shard K/M` text).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// The `index`-th (1-based) of `count` shards.
    ///
    /// # Errors
    /// Unless 1 ≤ `index` ≤ `count` ≤ [`MAX_SAMPLES`].
    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if index == 0 || index > count || count > MAX_SAMPLES {
            return Err(format!(
                "shard {index}/{count}: expected integers 1 <= K <= M <= {MAX_SAMPLES}"
            ));
        }
        Ok(Shard { index, count })
    }

    /// K, 1-based.
    pub fn index(&self) -> usize {
        self.index
    }

    /// M.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The sample indices [start, end) of this shard of `n` samples.
    pub fn range(&self, n: usize) -> (usize, usize) {
        let at = |k: usize| ((k as u128 * n as u128) / self.count as u128) as usize;
        (at(self.index - 1), at(self.index))
    }
}

/// What a study is: everything that determines its samples. Two shards merge only when their
/// studies are equal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyKey {
    /// The vehicle's name and its spec fingerprint (`codegen::fingerprint`).
    pub vehicle: String,
    /// The spec fingerprint (`codegen::fingerprint`, hex).
    pub fingerprint: String,
    /// The scenario's name.
    pub scenario: String,
    /// A fingerprint of everything in the scenario that determines a run
    /// ([`scenario_fingerprint`]): two files of one name with other contents differ here.
    /// (Reports written before it existed read as empty.)
    #[serde(default)]
    pub scenario_fingerprint: String,
    /// N, the number of samples of the whole study.
    pub samples: usize,
    /// Seed, uncertainty and the perturbed parameters.
    pub sampler: Sampler,
    /// Controllers, in scenario order.
    pub controllers: Vec<String>,
    /// Index names, in the order of [`Outcome::Ok`]'s values: the tracking indices
    /// (`J_z` heave, `J_theta` pitch, `J_<dof>` otherwise), `J_E`, `E_total_kWs`.
    pub metrics: Vec<String>,
}

/// One controller's run of one sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// The run completed; the indices in the order of [`StudyKey::metrics`], and the longest
    /// time any thruster spent clamped at its speed limit (s; 0 when none saturated).
    Ok {
        /// The indices, in the order of [`StudyKey::metrics`].
        values: Vec<f64>,
        /// The longest time any thruster was at its speed limit, s.
        saturated_s: f64,
    },
    /// The run stopped (diverged, saturated, …) or an index was not finite.
    Failed {
        /// The failure's category.
        kind: FailureKind,
        /// When it failed, s of simulated time (absent for a set-up failure, before the
        /// run, and for an index that is not finite, which is a property of the whole run).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        t: Option<f64>,
        /// What failed.
        error: String,
    },
}

impl Outcome {
    /// The failed outcome of a run that stopped with `e`.
    pub fn failed(e: &SimError) -> Outcome {
        Outcome::Failed {
            kind: e.kind(),
            t: e.time(),
            error: e.to_string(),
        }
    }
}

/// A failed sample of one controller, as the summary lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedSample {
    /// Sample index i (0-based).
    pub index: usize,
    /// The sample's seed s_i.
    pub seed: u64,
    /// The failure's category.
    pub kind: FailureKind,
    /// When it failed, s (absent: before the run, or a property of the whole run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// What failed.
    pub error: String,
    /// (parameter, factor) of the sample.
    pub factors: Vec<(String, f64)>,
}

/// One perturbed plant and every controller's run on it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleRecord {
    /// i, 0-based.
    pub index: usize,
    /// s_i ([`sample_seed`]).
    pub seed: u64,
    /// The parameter factors, in the order of [`Sampler::parameters`].
    pub factors: Vec<f64>,
    /// Per controller, in the order of [`StudyKey::controllers`].
    pub outcomes: Vec<Outcome>,
}

/// Order statistics of one index over the completed samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Smallest value.
    pub min: f64,
    /// 5th percentile (Hyndman & Fan type 7).
    pub p05: f64,
    /// 25th percentile.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75th percentile.
    pub p75: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
    /// Arithmetic mean, summed in sample-index order.
    pub mean: f64,
}

/// The worst sample of a controller (largest J_E).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Worst {
    /// Sample index i (0-based).
    pub index: usize,
    /// The sample's seed s_i.
    pub seed: u64,
    /// Its J_E, (rev/s)²·s.
    pub j_e: f64,
    /// (parameter, factor) of the sample.
    pub factors: Vec<(String, f64)>,
}

/// The summary of one controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerSummary {
    /// The controller's scenario name.
    pub controller: String,
    /// Samples whose run completed with finite indices.
    pub n_ok: usize,
    /// Samples whose run failed.
    pub n_failed: usize,
    /// Completed samples in which some thruster reached its speed limit (the simulator clamps
    /// it there), and the longest such time over the samples, s.
    pub n_saturated: usize,
    /// The longest time any thruster spent at its speed limit over the samples, s.
    pub max_saturated_s: f64,
    /// (category, number of failed samples), the categories with at least one, in the order
    /// of [`FailureKind::ALL`].
    pub failure_counts: Vec<(FailureKind, usize)>,
    /// Every failed sample, in index order.
    pub failures: Vec<FailedSample>,
    /// (index name, statistics), in the order of [`StudyKey::metrics`]; empty if no run
    /// completed.
    pub stats: Vec<(String, Stats)>,
    /// The sample with the largest J_E (`None` if no run completed).
    pub worst: Option<Worst>,
}

/// A study's report: its key, the sample range it covers, every sample, the summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// What the study is (equal for all shards of one study).
    pub study: StudyKey,
    /// [start, end) of the sample indices held; [0, N) for a whole (or merged) study.
    pub range: (usize, usize),
    /// Per controller, in scenario order.
    pub summary: Vec<ControllerSummary>,
    /// The samples of `range`, in index order.
    pub samples: Vec<SampleRecord>,
}

/// The index names of a scenario's controlled DOFs (see [`StudyKey::metrics`]).
pub fn metric_names(scenario: &Scenario) -> Vec<String> {
    let mut names: Vec<String> = scenario
        .controlled
        .iter()
        .map(|d| match d.value.name() {
            "heave" => "J_z".to_string(),
            "pitch" => "J_theta".to_string(),
            other => format!("J_{other}"),
        })
        .collect();
    names.push("J_E".into());
    names.push("E_total_kWs".into());
    names
}

/// FNV-1a (64-bit, 16 hex digits) of the scenario's contents that determine a run: timing,
/// integrator and evaluation, initial state, references, disturbances, controlled DOFs,
/// allocation and its keys, and each controller's name, type and configuration. Not the file
/// name, nor where in the file each value was written (reformatting a file keeps it).
pub fn scenario_fingerprint(s: &Scenario) -> String {
    fn values<T: std::fmt::Debug>(v: &[crate::scenario::Located<T>]) -> Vec<&T> {
        v.iter().map(|l| &l.value).collect()
    }
    let controllers: Vec<_> = s
        .controllers
        .iter()
        .map(|c| (&c.name, &c.kind, &c.config))
        .collect();
    let text = format!(
        "{:?}",
        (
            (&s.name, s.duration, s.step, s.integrator, s.evaluation),
            values(&s.initial),
            values(&s.references),
            values(&s.disturbances),
            values(&s.controlled),
            s.uncontrolled,
            values(&s.fixed_speed),
            (values(&s.priority), values(&s.weights), &s.allocation.value),
            controllers,
        )
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The key of a study of `scenario` on `model` with `n` samples under `uncertainty`.
pub fn study_key(
    model: &Model,
    scenario: &Scenario,
    n: usize,
    uncertainty: &Uncertainty,
    seed: u64,
) -> StudyKey {
    StudyKey {
        vehicle: model.name.clone(),
        fingerprint: codegen::fingerprint(model),
        scenario: scenario.name.clone(),
        scenario_fingerprint: scenario_fingerprint(scenario),
        samples: n,
        sampler: Sampler::new(model, uncertainty, seed),
        controllers: scenario
            .controllers
            .iter()
            .map(|c| c.name.clone())
            .collect(),
        metrics: metric_names(scenario),
    }
}

/// Run the samples of `shard` of the study `key` (in parallel; `progress` is called once per
/// finished sample, from any thread). `nominal` is the controllers' model; `compiled` picks
/// the compiled model for the perturbed plants when the spec is compiled in.
///
/// # Errors
/// Set-up errors that hold for every sample (the scenario does not fit the model, a
/// parameter cannot be set). A run that fails is recorded in its sample, not returned.
pub fn run_study(
    model: &Model,
    nominal: &dyn VehicleModel,
    scenario: &Scenario,
    key: StudyKey,
    shard: Shard,
    compiled: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<Study, String> {
    check_samples(&key)?;
    let setup = Setup::new(nominal, scenario).map_err(|e| e.to_string())?;
    let controllers = scenario
        .controllers
        .iter()
        .map(|c| super::build_controller(c, &setup))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    run_study_of(
        model,
        nominal,
        scenario,
        &setup,
        key,
        shard,
        compiled,
        progress,
        &controllers,
    )
}

/// [`run_study`] for a law of your own: `make_law` builds it on the scenario's PFL structure
/// on `nominal` (as [`super::simulate_law`]); the study's controllers are that one law (its
/// name replaces the scenario's controller names in `key`). The same samples, perturbed
/// plants, step loop, indices and summary as `fathom simulate --monte-carlo`.
#[allow(clippy::too_many_arguments)]
pub fn run_study_law(
    model: &Model,
    nominal: &dyn VehicleModel,
    scenario: &Scenario,
    mut key: StudyKey,
    shard: Shard,
    compiled: bool,
    progress: &(dyn Fn() + Sync),
    make_law: impl FnOnce(Structure) -> Box<dyn Controller>,
) -> Result<Study, String> {
    check_samples(&key)?;
    let setup = Setup::new(nominal, scenario).map_err(|e| e.to_string())?;
    let law = make_law(setup.structure.clone());
    super::check_law(law.as_ref(), &setup).map_err(|e| e.to_string())?;
    key.controllers = vec![law.name().to_string()];
    run_study_of(
        model,
        nominal,
        scenario,
        &setup,
        key,
        shard,
        compiled,
        progress,
        &[law],
    )
}

/// At most [`MAX_SAMPLES`] samples in the study `key`.
fn check_samples(key: &StudyKey) -> Result<(), String> {
    if key.samples > MAX_SAMPLES {
        return Err(format!(
            "--monte-carlo {}: at most {MAX_SAMPLES} samples per study (split a larger study \
             into several seeds)",
            key.samples
        ));
    }
    Ok(())
}

/// The samples of `shard` for `controllers` (built on `setup`, the nominal model's).
#[allow(clippy::too_many_arguments)]
fn run_study_of(
    model: &Model,
    nominal: &dyn VehicleModel,
    scenario: &Scenario,
    setup: &Setup,
    key: StudyKey,
    shard: Shard,
    compiled: bool,
    progress: &(dyn Fn() + Sync),
    controllers: &[Box<dyn Controller>],
) -> Result<Study, String> {
    let energy = metrics::EnergySource::of(model);
    let (start, end) = shard.range(key.samples);
    let samples: Vec<SampleRecord> = (start..end)
        .into_par_iter()
        .map(|i| {
            let (seed, factors) = key.sampler.sample(i);
            let outcomes = match sample_plant(model, scenario, &key, &factors, compiled) {
                Err(error) => vec![
                    Outcome::Failed {
                        kind: FailureKind::Setup,
                        t: None,
                        error,
                    };
                    controllers.len()
                ],
                Ok((p, ps)) => controllers
                    .iter()
                    .map(|ctrl| {
                        let plant = Plant {
                            model: p.as_ref(),
                            setup: &ps,
                        };
                        outcome(run_indices(
                            nominal,
                            setup,
                            plant,
                            ctrl.as_ref(),
                            scenario.evaluation,
                            &energy,
                        ))
                    })
                    .collect(),
            };
            progress();
            SampleRecord {
                index: i,
                seed,
                factors,
                outcomes,
            }
        })
        .collect();
    let summary = summarize(&key, &samples);
    Ok(Study {
        study: key,
        range: (start, end),
        summary,
        samples,
    })
}

/// The perturbed plant of a sample with `factors` ([`sample_factors`]) and its set-up for
/// `scenario` (B and M⁻¹ of the perturbed parameters): compiled when `compiled` and the spec
/// is compiled in, else interpreted.
pub fn sample_plant(
    model: &Model,
    scenario: &Scenario,
    key: &StudyKey,
    factors: &[f64],
    compiled: bool,
) -> Result<(Box<dyn VehicleModel>, Setup), String> {
    let plant = perturbed_plant(model, compiled, &key.sampler.overrides(factors))
        .map_err(|e| e.to_string())?;
    let setup = Setup::new(plant.as_ref(), scenario).map_err(|e| e.to_string())?;
    Ok((plant, setup))
}

/// The indices of one run (integrated in its step loop, no log kept), or why there are none.
fn outcome(run: Result<RunIndices, SimError>) -> Outcome {
    let run = match run {
        Ok(r) => r,
        Err(e) => return Outcome::failed(&e),
    };
    let m = &run.metrics;
    let mut values: Vec<f64> = m.tracking.iter().map(|(_, v)| *v).collect();
    values.push(m.j_e);
    values.push(m.e_total_kws);
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Outcome::Failed {
            kind: FailureKind::Diverged,
            t: None,
            error: format!(
                "index {i} of the run ({}) is not finite: the run diverged",
                crate::fmt::num(values[i])
            ),
        },
        None => Outcome::Ok {
            values,
            saturated_s: run.saturated_time.iter().copied().fold(0.0, f64::max),
        },
    }
}

/// The type-7 quantile q ∈ [0, 1] of sorted, non-empty `v`.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let h = (v.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// Statistics of `values` (non-empty, any order; the mean summed in the given order).
pub fn stats(values: &[f64]) -> Stats {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Stats {
        min: v[0],
        p05: quantile(&v, 0.05),
        p25: quantile(&v, 0.25),
        p50: quantile(&v, 0.50),
        p75: quantile(&v, 0.75),
        p95: quantile(&v, 0.95),
        max: v[v.len() - 1],
        mean: values.iter().sum::<f64>() / values.len() as f64,
    }
}

/// The per-controller summary of `samples` (in index order).
pub fn summarize(key: &StudyKey, samples: &[SampleRecord]) -> Vec<ControllerSummary> {
    let j_e_at = key.metrics.iter().position(|m| m == "J_E");
    key.controllers
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let mut columns: Vec<Vec<f64>> = vec![Vec::new(); key.metrics.len()];
            let (mut failures, mut worst) = (Vec::new(), None::<(f64, usize)>);
            let (mut n_saturated, mut max_saturated_s) = (0, 0.0f64);
            for (k, s) in samples.iter().enumerate() {
                match s.outcomes.get(c) {
                    Some(Outcome::Ok {
                        values,
                        saturated_s,
                    }) => {
                        if *saturated_s > 0.0 {
                            n_saturated += 1;
                            max_saturated_s = max_saturated_s.max(*saturated_s);
                        }
                        for (col, v) in columns.iter_mut().zip(values) {
                            col.push(*v);
                        }
                        if let Some(j) = j_e_at.and_then(|j| values.get(j)) {
                            if worst.is_none_or(|(w, _)| *j > w) {
                                worst = Some((*j, k));
                            }
                        }
                    }
                    Some(Outcome::Failed { kind, t, error }) => failures.push(FailedSample {
                        index: s.index,
                        seed: s.seed,
                        kind: *kind,
                        t: *t,
                        error: error.clone(),
                        factors: key.sampler.named_factors(&s.factors),
                    }),
                    None => {}
                }
            }
            let n_ok = columns.first().map_or(0, Vec::len);
            let stats = if n_ok == 0 {
                Vec::new()
            } else {
                key.metrics
                    .iter()
                    .zip(&columns)
                    .map(|(m, col)| (m.clone(), stats(col)))
                    .collect()
            };
            let worst = worst.map(|(j_e, k)| {
                let s = &samples[k];
                Worst {
                    index: s.index,
                    seed: s.seed,
                    j_e,
                    factors: key.sampler.named_factors(&s.factors),
                }
            });
            let failure_counts = FailureKind::ALL
                .iter()
                .map(|&k| (k, failures.iter().filter(|f| f.kind == k).count()))
                .filter(|(_, n)| *n > 0)
                .collect();
            ControllerSummary {
                controller: name.clone(),
                n_ok,
                n_failed: failures.len(),
                n_saturated,
                max_saturated_s,
                failure_counts,
                failures,
                stats,
                worst,
            }
        })
        .collect()
}

/// Join the reports of the M shards of one study (any order) into the whole study's report.
///
/// # Errors
/// Reports of different studies (spec, scenario, N, uncertainty, seed, parameters), ranges
/// that overlap or leave a gap, or that do not reach [0, N).
pub fn merge(mut parts: Vec<Study>) -> Result<Study, String> {
    let Some(first) = parts.first() else {
        return Err("fathom merge: no shard reports given".into());
    };
    let key = first.study.clone();
    if let Some((i, _)) = parts.iter().enumerate().find(|(_, p)| p.study != key) {
        return Err(format!(
            "shard report {} belongs to another study than the first (vehicle, spec \
             fingerprint, scenario or its contents, sample count, uncertainty, seed, \
             parameters or controllers differ)",
            i + 1
        ));
    }
    // Index names become file names (the histograms): identifiers only.
    let identifier = |m: &str| {
        !m.is_empty() && m.len() <= 64 && m.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_')
    };
    if let Some(m) = key.metrics.iter().find(|m| !identifier(m)) {
        return Err(format!(
            "the shard reports name an index {m:?}, which is not an identifier \
             ([A-Za-z0-9_], 1 to 64 characters): not a report of `fathom simulate`"
        ));
    }
    // Every sample of the study's shape: one outcome per controller, one value per index and
    // one factor per parameter.
    let (nc, nm, np) = (
        key.controllers.len(),
        key.metrics.len(),
        key.sampler.parameters.len(),
    );
    for p in &parts {
        for s in &p.samples {
            let values_ok = s.outcomes.iter().all(|o| match o {
                Outcome::Ok { values, .. } => values.len() == nm,
                Outcome::Failed { .. } => true,
            });
            if s.outcomes.len() != nc || s.factors.len() != np || !values_ok {
                return Err(format!(
                    "sample {} does not have the study's shape ({nc} controllers, {nm} indices \
                     each, {np} parameter factors)",
                    s.index
                ));
            }
        }
    }
    parts.sort_by_key(|p| p.range);
    let mut at = 0;
    for p in &parts {
        let (start, end) = p.range;
        if start != at {
            return Err(if start < at {
                format!("shard reports overlap: samples [{start}, {at}) appear twice")
            } else {
                format!("shard reports leave a gap: samples [{at}, {start}) are missing")
            });
        }
        let indices_ok = p.samples.len() == end - start
            && p.samples.iter().zip(start..end).all(|(s, i)| s.index == i);
        if !indices_ok {
            return Err(format!(
                "shard report of samples [{start}, {end}) does not hold exactly those samples"
            ));
        }
        at = end;
    }
    if at != key.samples {
        return Err(format!(
            "shard reports cover samples [0, {at}) of {}: samples [{at}, {}) are missing",
            key.samples, key.samples
        ));
    }
    let samples: Vec<SampleRecord> = parts.into_iter().flat_map(|p| p.samples).collect();
    let summary = summarize(&key, &samples);
    Ok(Study {
        study: key,
        range: (0, at),
        summary,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_consecutive_pieces_of_one_stream() {
        // Sample i's draws are draws 3i, 3i+1, 3i+2 of the stream seeded with 42.
        let mut r = SplitMix64::new(42);
        let params: Vec<UncertainParameter> = (0..3)
            .map(|j| UncertainParameter {
                name: format!("p{j}"),
                nominal: 1.0,
                group: crate::uncertainty::Group::Damping,
                pct: 10.0,
                draw: j,
            })
            .collect();
        for i in 0..100 {
            let f = sample_factors(sample_seed(42, i, 3), &params);
            for fj in f {
                assert_eq!(fj, 1.0 + 10.0 / 100.0 * r.uniform_pm1());
            }
        }
        // A shared draw gives the same factor; a wider range scales the same u.
        let mut shared = params.clone();
        shared[2].draw = 0;
        shared[2].pct = 20.0;
        let f = sample_factors(sample_seed(42, 5, 2), &shared);
        assert!(((f[2] - 1.0) - 2.0 * (f[0] - 1.0)).abs() < 1e-15);
    }

    #[test]
    fn shards_partition_the_samples() {
        for n in [0, 1, 7, 100, 10_001] {
            for m in 1..=9 {
                let mut at = 0;
                for k in 1..=m {
                    let (s, e) = Shard { index: k, count: m }.range(n);
                    assert_eq!(s, at);
                    assert!(e >= s);
                    at = e;
                }
                assert_eq!(at, n);
            }
        }
        assert!(Shard::new(0, 3).is_err());
        assert!(Shard::new(4, 3).is_err());
        assert!(Shard::new(1, MAX_SAMPLES + 1).is_err());
        assert_eq!(Shard::new(2, 3), Ok(Shard { index: 2, count: 3 }));
    }

    #[test]
    fn quantiles_by_hand() {
        // Type 7 on 1..=5: h = 4q.
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 0.95), 4.8);
        assert_eq!(quantile(&v, 1.0), 5.0);
        let s = stats(&[5.0, 1.0, 4.0, 2.0, 3.0]);
        assert_eq!(
            (s.min, s.p25, s.p75, s.max, s.mean),
            (1.0, 2.0, 4.0, 5.0, 3.0)
        );
    }
}
