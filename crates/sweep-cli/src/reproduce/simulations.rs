//! A study's batch of nonlinear-FEM simulations, each keyed by what it stands for.
//!
//! A study names its runs by a small enum of its own (`open loop`, `actuator moved to x`, …);
//! the claims find an outcome again by that key, never by its label text. The label an outcome
//! carries in `results.json` is the key's `Display`.

use crate::outcome::{self, Outcome};
use crate::Scenario;
use lti::StateSpace;
use std::fmt::Display;
use std::sync::{Arc, Mutex, OnceLock};

/// One simulation of a study: its key, the scenario and the controller (open loop if `None`).
#[derive(Debug, Clone)]
pub struct Job<K> {
    pub key: K,
    pub scenario: Scenario,
    pub controller: Option<StateSpace>,
}

impl<K> Job<K> {
    pub fn new(key: K, scenario: Scenario, controller: Option<StateSpace>) -> Self {
        Self {
            key,
            scenario,
            controller,
        }
    }
}

/// The outcomes of a batch in job order, found by key.
#[derive(Debug, Clone)]
pub struct Simulations<K> {
    keys: Vec<K>,
    outcomes: Vec<Outcome>,
}

/// The simulations of one run (`aeroctl reproduce`), each run once: a study that needs the
/// same loop again (the robust study's tip design at the actuator locations the harmonic case
/// also visits, the default disturbance interval of the location study, the flutter readings
/// that differ only in how they identify or design: their open loops) gets the first outcome,
/// relabelled. Two jobs are the same loop when what the simulation reads of their scenarios
/// (`LoopKey`) is equal and their controllers are equal bit for bit; the simulation reads
/// nothing else, so the outcome is the same bits either way. Safe to share between threads; a
/// second caller of a loop in progress waits for it.
#[derive(Debug, Default)]
pub struct SimulationCache {
    entries: Mutex<Vec<(LoopKey, Option<StateSpace>, CachedOutcome)>>,
}

/// What [`outcome::run`] reads of its scenario: the model sections (beam, flow, disturbance,
/// actuator, sensor, sampling, integrator) and `[simulation]`; `[identification]` and
/// `[synthesis]` reach a simulation only through its controller, which is compared on its own.
#[derive(Debug, Clone, PartialEq)]
struct LoopKey {
    model: beam_fem::ModelConfig,
    simulation: beam_fem::SimulationConfig,
}

impl LoopKey {
    fn of(s: &Scenario) -> Self {
        Self {
            model: s.model(),
            simulation: s.simulation.clone(),
        }
    }
}

type CachedOutcome = Arc<OnceLock<Outcome>>;

/// `a` and `b` are the same system bit for bit (shapes, entries, sample time).
fn same_bits(a: &StateSpace, b: &StateSpace) -> bool {
    let mat = |x: &lti::Mat<f64>, y: &lti::Mat<f64>| {
        x.nrows() == y.nrows()
            && x.ncols() == y.ncols()
            && (0..x.nrows())
                .all(|i| (0..x.ncols()).all(|j| x[(i, j)].to_bits() == y[(i, j)].to_bits()))
    };
    a.dt().to_bits() == b.dt().to_bits()
        && mat(&a.a, &b.a)
        && mat(&a.b, &b.b)
        && mat(&a.c, &b.c)
        && mat(&a.d, &b.d)
}

impl SimulationCache {
    /// [`outcome::run`] of the loop, or the earlier outcome of the same loop, labelled `label`.
    /// (`outcome::run` uses no thread pool, so a worker waiting here for a loop in progress is
    /// never the one that must finish it.)
    pub fn run(
        &self,
        label: &str,
        scenario: &Scenario,
        controller: Option<&StateSpace>,
    ) -> Outcome {
        let key = LoopKey::of(scenario);
        let cell = {
            let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
            let same = |(s, k, _): &&(LoopKey, Option<StateSpace>, CachedOutcome)| {
                *s == key
                    && match (k, controller) {
                        (None, None) => true,
                        (Some(a), Some(b)) => same_bits(a, b),
                        _ => false,
                    }
            };
            match entries.iter().find(same) {
                Some((_, _, cell)) => cell.clone(),
                None => {
                    let cell = CachedOutcome::default();
                    entries.push((key, controller.cloned(), cell.clone()));
                    cell
                }
            }
        };
        let mut o = cell
            .get_or_init(|| outcome::run(label, scenario, controller))
            .clone();
        o.label = label.to_string();
        o
    }

    /// How many distinct loops were simulated.
    pub fn loops(&self) -> usize {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
}

impl<K: PartialEq + Display + Send + Sync> Simulations<K> {
    /// Run `jobs` in parallel (rayon), each loop once through `cache`; the outcomes stay in
    /// job order, the same whatever the thread count.
    pub fn run(jobs: Vec<Job<K>>, cache: &SimulationCache) -> Self {
        use rayon::prelude::*;
        let outcomes = jobs
            .par_iter()
            .map(|j| cache.run(&j.key.to_string(), &j.scenario, j.controller.as_ref()))
            .collect();
        Self {
            keys: jobs.into_iter().map(|j| j.key).collect(),
            outcomes,
        }
    }

    /// The outcome of the job keyed `key` (`None`: no such job was run).
    pub fn get(&self, key: &K) -> Option<&Outcome> {
        self.keys
            .iter()
            .position(|k| k == key)
            .map(|i| &self.outcomes[i])
    }

    /// Take the outcome keyed `key` out of the batch.
    pub fn take(&mut self, key: &K) -> Option<Outcome> {
        let i = self.keys.iter().position(|k| k == key)?;
        self.keys.remove(i);
        Some(self.outcomes.remove(i))
    }

    /// Every outcome, in job order.
    #[cfg(test)]
    pub fn outcomes(&self) -> &[Outcome] {
        &self.outcomes
    }

    /// Every outcome, in job order (the `simulations` stage of `results.json`).
    pub fn into_outcomes(self) -> Vec<Outcome> {
        self.outcomes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Key {
        A,
        B(f64),
    }

    impl Display for Key {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            match self {
                Key::A => write!(f, "a"),
                Key::B(x) => write!(f, "b {x}"),
            }
        }
    }

    /// Reference: the jobs' own order and keys. Outcomes come back in job order, labelled by
    /// the key's `Display`, found by key (an unrun key finds nothing), and taken out once.
    #[test]
    fn outcomes_are_found_by_key_in_job_order() {
        let mut s = Scenario::load("harmonic", &[]).unwrap();
        // eight samples keep the test cheap; only the bookkeeping is under test
        s.simulation.samples = 8;
        let jobs = vec![
            Job::new(Key::B(0.5), s.clone(), None),
            Job::new(Key::A, s.clone(), None),
        ];
        let cache = SimulationCache::default();
        let mut sims = Simulations::run(jobs, &cache);
        let labels: Vec<&str> = sims.outcomes().iter().map(|o| o.label.as_str()).collect();
        assert_eq!(labels, ["b 0.5", "a"]);
        assert_eq!(sims.get(&Key::A).unwrap().label, "a");
        assert_eq!(sims.get(&Key::B(0.5)).unwrap().label, "b 0.5");
        assert!(sims.get(&Key::B(0.7)).is_none());
        assert_eq!(sims.take(&Key::A).unwrap().label, "a");
        assert!(sims.get(&Key::A).is_none());
        assert_eq!(sims.outcomes().len(), 1);
    }

    /// Reference: the uncached simulation of each loop. The same loop asked for twice (equal
    /// scenario, controller equal bit for bit) is simulated once and comes back under each
    /// job's label with the uncached outcome's bits; a controller that differs in one bit is
    /// another loop.
    #[test]
    fn the_same_loop_is_simulated_once() {
        let mut s = Scenario::load("harmonic", &[]).unwrap();
        s.simulation.samples = 64;
        let k = StateSpace::new(
            lti::Mat::from_fn(1, 1, |_, _| 0.5),
            lti::Mat::from_fn(1, 1, |_, _| 1.0),
            lti::Mat::from_fn(1, 1, |_, _| 1.0),
            lti::Mat::from_fn(1, 1, |_, _| -1.0),
            lti::SampleTime::Discrete(s.sampling.dt),
        )
        .unwrap();
        let mut k2 = k.clone();
        k2.d[(0, 0)] = f64::from_bits((-1.0f64).to_bits() + 1);
        let cache = SimulationCache::default();
        let jobs = vec![
            Job::new(Key::A, s.clone(), Some(k.clone())),
            Job::new(Key::B(1.0), s.clone(), Some(k.clone())),
            Job::new(Key::B(2.0), s.clone(), Some(k2.clone())),
        ];
        let sims = Simulations::run(jobs, &cache);
        assert_eq!(cache.loops(), 2);
        let bits = |o: &Outcome| {
            o.series
                .as_ref()
                .map(|x| x.y.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
        };
        let alone = outcome::run("a", &s, Some(&k));
        let (a, b) = (sims.get(&Key::A).unwrap(), sims.get(&Key::B(1.0)).unwrap());
        assert_eq!((a.label.as_str(), b.label.as_str()), ("a", "b 1"));
        assert_eq!(bits(a), bits(&alone));
        assert_eq!(bits(b), bits(&alone));
        assert_eq!(
            a.amplitude.map(f64::to_bits),
            alone.amplitude.map(f64::to_bits)
        );
        let other = outcome::run("c", &s, Some(&k2));
        assert_eq!(bits(sims.get(&Key::B(2.0)).unwrap()), bits(&other));
    }

    /// Reference: the uncached simulation. Two scenarios that differ only in
    /// `[identification]` and `[synthesis]` (as the flutter readings' open loops do) are one
    /// loop, returned with the uncached outcome's bits; one that differs in a model key
    /// (`aero.lambda`) or in `[simulation]` is another loop.
    #[test]
    fn identification_and_synthesis_keys_do_not_make_another_loop() {
        let mut s = Scenario::load("flutter", &[]).unwrap();
        s.simulation.samples = 32;
        let mut other_design = s.clone();
        other_design.identification.samples += 1;
        other_design.synthesis.hinf_relaxation *= 2.0;
        let mut other_flow = s.clone();
        other_flow.aero.lambda = Some(500.0);
        let mut longer = s.clone();
        longer.simulation.samples += 1;
        let cache = SimulationCache::default();
        let jobs = vec![
            Job::new(Key::A, s.clone(), None),
            Job::new(Key::B(1.0), other_design, None),
            Job::new(Key::B(2.0), other_flow, None),
            Job::new(Key::B(3.0), longer, None),
        ];
        let sims = Simulations::run(jobs, &cache);
        assert_eq!(cache.loops(), 3);
        let bits = |o: &Outcome| {
            o.series
                .as_ref()
                .map(|x| x.y.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
        };
        let alone = outcome::run("a", &s, None);
        assert_eq!(bits(sims.get(&Key::B(1.0)).unwrap()), bits(&alone));
        assert_eq!(sims.get(&Key::B(1.0)).unwrap().label, "b 1");
    }
}
