//! The studies behind `slosh-ecs study`: what accuracy each configuration buys for its cost
//! ([`speed_accuracy`]), and where and how the scheme's variants fail ([`stability`]). Both
//! reuse the validation cases' runs and measurements, write a CSV, PNG charts and a
//! markdown summary into their output folder.

pub mod speed_accuracy;
pub mod stability;
