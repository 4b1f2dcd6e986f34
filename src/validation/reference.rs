//! The reference data sets, compiled in: verbatim copies of the files in
//! `../shared/reference/` (their `#` headers give source, licence and meaning) and of the
//! SPHERIC Test 10 record (`reference/spheric-tc10/`, with its SOURCE.md), so that
//! `slosh-ecs validate` runs anywhere.

/// A parsed reference CSV: its `#` header lines skipped, one row of column names, numbers.
#[derive(Clone, Debug)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parses the reference CSV format. Panics on a malformed compiled-in file (a build
    /// defect, caught by this module's tests).
    pub fn parse(text: &str) -> Self {
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let columns: Vec<String> = lines
            .next()
            .expect("reference CSV has a header row")
            .split(',')
            .map(|c| c.trim().to_string())
            .collect();
        let rows = lines
            .map(|l| {
                l.split(',')
                    .map(|v| v.trim().parse::<f64>().expect("reference CSV value"))
                    .collect()
            })
            .collect();
        Self { columns, rows }
    }

    /// One column by name.
    pub fn column(&self, name: &str) -> Vec<f64> {
        let c = self
            .columns
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("reference column {name} missing"));
        self.rows.iter().map(|r| r[c]).collect()
    }
}

/// Martin & Moyce (1952), n² = 2, a = 2.25 in: T = t√(2g/a), Z = x/a.
pub fn martin_moyce_a2p25in() -> Table {
    Table::parse(include_str!(
        "reference/martin_moyce1952_n2_a2p25in_front_pysph.csv"
    ))
}

/// Martin & Moyce (1952), n² = 2, a = 1.125 in: T = t√(2g/a), Z = x/a.
pub fn martin_moyce_a1p125in() -> Table {
    Table::parse(include_str!(
        "reference/martin_moyce1952_n2_a1p125in_front_pysph.csv"
    ))
}

/// Lobovsky et al. (2014), H = 0.3 m, peak event 5: τ = t√(g/H), p/(ρgH) per sensor.
pub fn lobovsky_event5() -> Table {
    Table::parse(include_str!(
        "reference/lobovsky2014_H300_pressure_event5_tnlsph.csv"
    ))
}

/// Bouscasse et al. (2013), Series 5: t/T and the elevation η \[m\] 0.05 m from the left wall.
pub fn bouscasse_series5() -> Table {
    Table::parse(include_str!(
        "reference/bouscasse2013_series5_shallow_sway_wave_elevation_pysph.csv"
    ))
}

/// SPHERIC Test 10, lateral impact, water, 18 % fill, at 1 kHz (`reference/spheric-tc10/`,
/// its SOURCE.md): time \[s\], sensor 1's pressure (the mean over each 1 ms) \[Pa\] and the
/// smoothed roll angle \[deg\].
pub struct Spheric10 {
    /// Time of each 1 ms block's start \[s\].
    pub time: Vec<f64>,
    /// Sensor 1's pressure, the block's mean, as recorded (not zeroed) \[Pa\].
    pub pressure: Vec<f64>,
    /// The spline-smoothed roll angle \[deg\].
    pub roll_deg: Vec<f64>,
}

/// Reads the tab-separated record (a header line, then 7 columns: time, pressure mean
/// \[mbar\], smoothed angle, velocity, acceleration, raw angle, pressure max).
pub fn spheric10_lateral_water() -> Spheric10 {
    let text = include_str!("reference/spheric-tc10/lateral_water_1kHz.txt");
    let mut data = Spheric10 {
        time: Vec::new(),
        pressure: Vec::new(),
        roll_deg: Vec::new(),
    };
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line
            .split('\t')
            .map(|x| x.trim().parse().expect("SPHERIC record value"))
            .collect();
        data.time.push(v[0]);
        data.pressure.push(100.0 * v[1]);
        data.roll_deg.push(v[2]);
    }
    data
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_compiled_in_table_parses() {
        let mm = martin_moyce_a2p25in();
        assert_eq!(mm.columns, ["T", "Z"]);
        assert!(mm.rows.len() > 10);
        assert!(martin_moyce_a1p125in().rows.len() > 5);
        let lob = lobovsky_event5();
        assert!(lob.column("p_star_sensor_1").len() > 20_000);
        let b = bouscasse_series5();
        assert_eq!(b.columns, ["t_over_T", "eta_m"]);
        assert!(b.rows.iter().all(|r| r.len() == 2));
        let s = spheric10_lateral_water();
        assert_eq!(s.time.len(), 8350);
        assert_eq!((s.time[0], s.time[8349]), (0.0, 8.349));
        assert!(s.roll_deg.iter().all(|a| a.abs() < 4.1));
    }

    #[test]
    fn the_shipped_spheric_roll_table_is_the_records_smoothed_angle() {
        let record = spheric10_lateral_water();
        let table = crate::motion::MotionTable::parse(
            include_str!("../../scenes/motions/spheric10_lateral_roll.csv"),
            1.0,
            crate::scene::Interpolation::Linear,
        )
        .unwrap();
        for k in [0, 572, 4000, 8349] {
            assert_eq!(table.at(record.time[k])[0], record.roll_deg[k]);
        }
    }
}
