//! Wall time per system set, measured inside the real step (`slosh-ecs bench --profile`).
//!
//! Criterion's benches time each part alone, back to back, with its data hot in the cache;
//! inside the step the same part runs after other passes have used the cache, and the
//! parallel ones wait for their slowest task. [`Simulation::enable_profile`] measures the
//! step as it runs: it adds one *stamp* system before the first set of each schedule and one
//! after every set, and each stamp adds the time since the one before it to the set between
//! them. Systems a plugin adds to a set are timed with it; the time between two sets (the
//! executor's own work) is part of the later set. A stamp reads the clock once (tens of
//! nanoseconds; 37 stamps per step: 17 in the step, 8 in each of the two evaluations, 4 in
//! the neighbour search).
//!
//! The [`Evaluation`] schedule runs twice per step: its sets hold the sum of both runs, and
//! the `PredictorEvaluation` and `CorrectorEvaluation` sets of the [`Step`] schedule hold
//! each run whole. `NeighbourGrid` likewise holds the whole [`NeighbourSearch`] schedule.

use crate::schedule::{EvalSet, Evaluation, NeighbourSearch, SearchSet, Step, StepSet};
use crate::simulation::Simulation;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use std::time::{Duration, Instant};

/// The time spent in each set of the three schedules since the last [`SetProfile::reset`].
#[derive(Resource, Debug, Clone)]
pub struct SetProfile {
    schedules: [ScheduleTimes; 3],
}

/// One schedule's sets, their accumulated times and the last stamp.
#[derive(Debug, Clone)]
struct ScheduleTimes {
    name: &'static str,
    sets: Vec<(String, Duration)>,
    last: Option<Instant>,
}

impl ScheduleTimes {
    fn new(name: &'static str, sets: &[impl SystemSet]) -> Self {
        Self {
            name,
            sets: sets
                .iter()
                .map(|s| (format!("{s:?}"), Duration::ZERO))
                .collect(),
            last: None,
        }
    }
}

impl SetProfile {
    fn new() -> Self {
        Self {
            schedules: [
                ScheduleTimes::new("Step", &StepSet::ORDER),
                ScheduleTimes::new("Evaluation", &EvalSet::ORDER),
                ScheduleTimes::new("NeighbourSearch", &SearchSet::ORDER),
            ],
        }
    }

    /// Stamp `k` of schedule `schedule`: stamp 0 runs before the first set, stamp k after
    /// set k − 1.
    fn stamp(&mut self, schedule: usize, k: usize) {
        let now = Instant::now();
        let times = &mut self.schedules[schedule];
        if k > 0
            && let Some(last) = times.last
        {
            times.sets[k - 1].1 += now - last;
        }
        times.last = Some(now);
    }

    /// Zeroes every set's time (after a warm-up).
    pub fn reset(&mut self) {
        for times in &mut self.schedules {
            times.sets.iter_mut().for_each(|(_, t)| *t = Duration::ZERO);
            times.last = None;
        }
    }

    /// The accumulated time of `set` in the schedule named `schedule` (`"Step"`,
    /// `"Evaluation"`, `"NeighbourSearch"`), if both exist.
    pub fn time(&self, schedule: &str, set: &str) -> Option<Duration> {
        self.schedules
            .iter()
            .find(|t| t.name == schedule)?
            .sets
            .iter()
            .find(|(name, _)| name == set)
            .map(|&(_, t)| t)
    }

    /// `{schedule: {set: microseconds per step}}` over `steps` steps, to 0.1 µs (sets
    /// under 0.05 µs left out; JSON objects list their keys by name).
    pub fn per_step_micros(&self, steps: u64) -> serde_json::Value {
        let per_step = |t: Duration| t.as_secs_f64() * 1e6 / steps.max(1) as f64;
        let mut out = serde_json::Map::new();
        for times in &self.schedules {
            let sets: serde_json::Map<String, serde_json::Value> = times
                .sets
                .iter()
                .filter(|(_, t)| per_step(*t) >= 0.05)
                .map(|(name, t)| (name.clone(), serde_json::json!(round(per_step(*t)))))
                .collect();
            out.insert(times.name.to_owned(), sets.into());
        }
        out.into()
    }
}

/// `x` to 0.1.
fn round(x: f64) -> f64 {
    (x * 10.0).round() / 10.0
}

impl Simulation {
    /// Times every set of the three schedules from now on, into the [`SetProfile`]
    /// resource (module docs). Calling it again does nothing.
    pub fn enable_profile(&mut self) -> &mut Self {
        if self.world.contains_resource::<SetProfile>() {
            return self;
        }
        self.insert_resource(SetProfile::new());
        self.add_stamps(Step, 0, &StepSet::ORDER);
        self.add_stamps(Evaluation, 1, &EvalSet::ORDER);
        self.add_stamps(NeighbourSearch, 2, &SearchSet::ORDER);
        self
    }

    fn add_stamps(
        &mut self,
        label: impl ScheduleLabel + Clone,
        schedule: usize,
        sets: &[impl SystemSet + Copy],
    ) {
        // A stamp's place comes from the sets around it; it touches nothing but the profile,
        // which no other system reads, so it is declared free of ambiguity with every system
        // (the schedules refuse ambiguous order otherwise).
        for k in 0..=sets.len() {
            let stamp = move |mut p: ResMut<SetProfile>| p.stamp(schedule, k);
            let stamp = stamp.ambiguous_with_all();
            match (k.checked_sub(1).map(|i| sets[i]), sets.get(k)) {
                (None, Some(&first)) => self.add_systems(label.clone(), stamp.before(first)),
                (Some(prev), Some(&next)) => {
                    self.add_systems(label.clone(), stamp.after(prev).before(next))
                }
                (Some(prev), None) => self.add_systems(label.clone(), stamp.after(prev)),
                (None, None) => self,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::bundled;

    #[test]
    fn the_sets_add_up_to_the_step_and_the_evaluations_to_their_sets() {
        let scene = bundled("case1.ron", &["fluid.spacing=0.04".to_owned()]);
        let mut sim = Simulation::from_scene(&scene);
        sim.enable_profile();
        sim.run_steps(3).unwrap();
        sim.world.resource_mut::<SetProfile>().reset();
        let start = Instant::now();
        sim.run_steps(20).unwrap();
        let wall = start.elapsed();
        let p = sim.world.resource::<SetProfile>();
        let step: Duration = StepSet::ORDER
            .iter()
            .map(|s| p.time("Step", &format!("{s:?}")).unwrap())
            .sum();
        assert!(step <= wall, "{step:?} > {wall:?}");
        assert!(
            step.as_secs_f64() > 0.5 * wall.as_secs_f64(),
            "{step:?} of {wall:?}"
        );
        let evaluations = p.time("Step", "PredictorEvaluation").unwrap()
            + p.time("Step", "CorrectorEvaluation").unwrap();
        let eval_sets: Duration = EvalSet::ORDER
            .iter()
            .map(|s| p.time("Evaluation", &format!("{s:?}")).unwrap())
            .sum();
        assert!(eval_sets <= evaluations, "{eval_sets:?} > {evaluations:?}");
        assert!(p.time("Evaluation", "Rates").unwrap() > Duration::ZERO);
        assert!(p.time("Step", "Rates").is_none());
        let json = p.per_step_micros(20);
        assert!(json["Evaluation"]["Rates"].as_f64().unwrap() > 0.0);
    }
}
