//! The studies behind `slosh-ecs study`: what accuracy each configuration buys for its cost
//! ([`speed_accuracy`]), and where and how the scheme's variants fail ([`stability`]). Both
//! reuse the validation cases' runs and measurements, write a CSV, PNG charts and a
//! markdown summary into their output folder.

pub mod speed_accuracy;
pub mod stability;

use std::io::Write;
use std::path::Path;

/// Writes a CSV: a header row, then rows (fields are written as given; none holds a comma).
pub(crate) fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "{}", header.join(","))?;
    for r in rows {
        writeln!(f, "{}", r.join(","))?;
    }
    f.flush()
}
