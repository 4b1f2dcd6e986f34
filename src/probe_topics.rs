//! The JSON topics probes publish, so that the output logs any probe, the stock ones and a
//! user's alike, without knowing it.
//!
//! A probe plugin declares its topics when it is built ([`ProbeTopics::declare`]: topic
//! name, JSON schema, fields with their first values) and sets the fields from its system
//! every step ([`ProbeTopics::set`], no allocation). The MCAP output logs every declared
//! topic once per output frame, the fields with the simulated `time` added
//! ([`ProbeTopics::message`]), or after every step for a topic marked
//! [`ProbeTopics::log_every_step`]; it opens the channel of a topic declared after it was
//! built at its next frame.
//!
//! [`ProbeTopics::set`] takes `&self` (each field is an atomic cell): probe systems read the
//! resource with `Res<ProbeTopics>`, so that two probes in `StepSet::Probes` need no order
//! between them, which they would if each took it mutably (the schedule refuses ambiguous
//! order). Setting a field is therefore invisible to bevy's change detection; the output
//! does not need it (it logs every topic at every frame).

use bevy_ecs::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// One field's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProbeValue {
    /// A measured quantity (JSON number).
    Number(f64),
    /// A count (JSON integer).
    Count(u64),
}

/// One field: its name, kind (from its declared value) and latest value.
#[derive(Debug)]
struct ProbeField {
    name: String,
    count: bool,
    bits: AtomicU64,
}

impl ProbeField {
    fn get(&self) -> ProbeValue {
        let bits = self.bits.load(Ordering::Relaxed);
        if self.count {
            ProbeValue::Count(bits)
        } else {
            ProbeValue::Number(f64::from_bits(bits))
        }
    }

    fn set(&self, value: ProbeValue) {
        let bits = match value {
            ProbeValue::Number(x) if !self.count => x.to_bits(),
            ProbeValue::Count(n) if self.count => n,
            _ => panic!(
                "probe field `{}` set to {value:?}, not the kind it was declared with",
                self.name
            ),
        };
        self.bits.store(bits, Ordering::Relaxed);
    }
}

/// A declared topic: where it goes, how it is described, and its latest field values.
#[derive(Debug)]
pub struct ProbeTopic {
    /// MCAP topic, e.g. `/probes/left`.
    pub topic: String,
    /// JSON schema name, e.g. `slosh.ElevationProbe`.
    pub schema_name: String,
    /// The JSON schema of one message, `time` included.
    pub schema: String,
    /// Logged after every time step instead of with each output frame
    /// ([`ProbeTopics::log_every_step`]).
    pub every_step: bool,
    fields: Vec<ProbeField>,
}

/// A handle to a declared topic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ProbeTopicId(usize);

/// Every probe topic of the simulation (inserted by the engine, empty until a probe plugin
/// declares one).
#[derive(Resource, Debug, Default)]
pub struct ProbeTopics {
    topics: Vec<ProbeTopic>,
}

impl ProbeTopics {
    /// Declares a topic with its JSON schema and its fields' first values; a field keeps
    /// the kind (number or count) of its first value. The output adds `time` to every
    /// message, so no field may take that name (a plugin's programming error: panics). The
    /// topic's name is the plugin's to keep apart from the others' (the stock elevation
    /// probes take `/probes/<name>` for each scene probe).
    pub fn declare(
        &mut self,
        topic: impl Into<String>,
        schema_name: impl Into<String>,
        schema: impl Into<String>,
        fields: &[(&str, ProbeValue)],
    ) -> ProbeTopicId {
        let fields = fields
            .iter()
            .map(|&(name, value)| {
                assert!(
                    name != "time",
                    "probe field `time` is the output's own (the simulated time)"
                );
                let field = ProbeField {
                    name: name.to_string(),
                    count: matches!(value, ProbeValue::Count(_)),
                    bits: AtomicU64::new(0),
                };
                field.set(value);
                field
            })
            .collect();
        self.topics.push(ProbeTopic {
            topic: topic.into(),
            schema_name: schema_name.into(),
            schema: schema.into(),
            every_step: false,
            fields,
        });
        ProbeTopicId(self.topics.len() - 1)
    }

    /// Logs topic `id` after every time step rather than with each output frame: for
    /// readings whose events are shorter than the output period (a wall impact lasts
    /// milliseconds).
    pub fn log_every_step(&mut self, id: ProbeTopicId) {
        self.topics[id.0].every_step = true;
    }

    /// Sets field `field` (its index in the declaration) of topic `id`. Panics if the value
    /// is not of the kind the field was declared with (a plugin's programming error).
    pub fn set(&self, id: ProbeTopicId, field: usize, value: ProbeValue) {
        self.topics[id.0].fields[field].set(value);
    }

    /// The latest value of field `field` of topic `id`.
    pub fn get(&self, id: ProbeTopicId, field: usize) -> ProbeValue {
        self.topics[id.0].fields[field].get()
    }

    /// The declared topics, in declaration order.
    pub fn topics(&self) -> &[ProbeTopic] {
        &self.topics
    }

    /// The message of topic `index` (its position in [`Self::topics`]) at simulated time
    /// `time` \[s\]: its fields and `time`.
    pub fn message(&self, index: usize, time: f64) -> serde_json::Value {
        let mut message = serde_json::Map::new();
        message.insert("time".to_string(), time.into());
        for field in &self.topics[index].fields {
            let value = match field.get() {
                ProbeValue::Number(x) => serde_json::Value::from(x),
                ProbeValue::Count(n) => serde_json::Value::from(n),
            };
            message.insert(field.name.clone(), value);
        }
        serde_json::Value::Object(message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_carries_the_time_and_the_latest_fields_as_numbers_and_integers() {
        let mut topics = ProbeTopics::default();
        let id = topics.declare(
            "/probes/a",
            "test.Probe",
            "{}",
            &[
                ("level", ProbeValue::Number(0.0)),
                ("count", ProbeValue::Count(0)),
            ],
        );
        topics.set(id, 0, ProbeValue::Number(-0.25));
        topics.set(id, 1, ProbeValue::Count(7));
        assert_eq!(topics.get(id, 0), ProbeValue::Number(-0.25));
        assert_eq!(
            topics.message(0, 1.5).to_string(),
            r#"{"count":7,"level":-0.25,"time":1.5}"#
        );
        assert_eq!(topics.topics()[0].topic, "/probes/a");
    }

    #[test]
    #[should_panic(expected = "the output's own")]
    fn a_field_may_not_be_named_time() {
        let mut topics = ProbeTopics::default();
        topics.declare(
            "/probes/a",
            "test.Probe",
            "{}",
            &[("time", ProbeValue::Number(0.0))],
        );
    }

    #[test]
    #[should_panic(expected = "not the kind it was declared with")]
    fn a_count_field_refuses_a_number() {
        let mut topics = ProbeTopics::default();
        let id = topics.declare(
            "/probes/a",
            "test.Probe",
            "{}",
            &[("n", ProbeValue::Count(0))],
        );
        topics.set(id, 0, ProbeValue::Number(1.0));
    }
}
