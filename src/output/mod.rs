//! Output: run statistics, the probes' topics, the MCAP file, and CSV tables.
//!
//! Output happens at a fixed rate in simulated time (the scene's `output.rate`), independent
//! of Δt: after the first step that reaches each output time, and once at t = 0.

pub mod csv;
mod mcap_file;

pub use mcap_file::{McapOutputPlugin, RunMetadata, close_output};
// The engine's, which the output writes; re-exported under their first paths.
pub use crate::probe_topics::{ProbeTopic, ProbeTopicId, ProbeTopics, ProbeValue};
pub use crate::run_stats::RunStats;

use crate::clock::SimClock;
use bevy_ecs::prelude::*;

/// When the next output is due.
#[derive(Resource, Clone, Debug)]
pub struct OutputClock {
    /// Output period \[s\].
    pub period: f64,
    /// Outputs written so far.
    pub frames: u64,
}

impl OutputClock {
    /// Time of the next output \[s\].
    pub fn next_time(&self) -> f64 {
        self.frames as f64 * self.period
    }
}

/// Run condition: an output is due at the clock's time (within half a step).
pub fn output_due(clock: Res<SimClock>, out: Res<OutputClock>) -> bool {
    clock.time >= out.next_time() - 0.5 * clock.dt
}
