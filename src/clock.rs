//! Simulated time: the step counter, Δt, and which evaluation of the step is running.

use bevy_ecs::prelude::*;

/// Which of the two evaluations of the predictor-corrector step is running.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// The evaluation at the start of the step (time tⁿ, state n).
    Predictor,
    /// The evaluation at the midpoint (time tⁿ + Δt/2, predicted state).
    Corrector,
}

/// The simulation clock. `time` is the time at the start of the current step; systems that
/// need the time of the running evaluation use [`SimClock::stage_time`].
#[derive(Resource, Clone, Debug)]
pub struct SimClock {
    /// Time at the start of the current step \[s\].
    pub time: f64,
    /// Fixed time step Δt \[s\].
    pub dt: f64,
    /// Steps completed so far.
    pub step: u64,
    /// The evaluation now running.
    pub stage: Stage,
    /// True during the initialisation run of the step schedule, before the first step.
    pub initialising: bool,
}

impl SimClock {
    /// A clock at t = 0 with step Δt.
    pub fn new(dt: f64) -> Self {
        Self {
            time: 0.0,
            dt,
            step: 0,
            stage: Stage::Predictor,
            initialising: false,
        }
    }

    /// Time of the evaluation now running: tⁿ for the predictor, tⁿ + Δt/2 for the corrector.
    pub fn stage_time(&self) -> f64 {
        match self.stage {
            Stage::Predictor => self.time,
            Stage::Corrector => self.time + 0.5 * self.dt,
        }
    }
}
