//! A sweep's table (`sweep.csv`, written and read back for resuming) and its response
//! figure, with damped linear theory beside a sway's probe amplitudes.

use super::{Case, QUICK_FREE_DECAY_ZETA, SweepArgs, first_mode};
use crate::output::csv;
use crate::plot::{Figure, Panel, Series};
use crate::scene::{Motion, Scene};
use crate::sweep::Axis;
use crate::validation::linear_theory::RectangularTank;
use std::collections::BTreeMap;
use std::path::Path;

/// One row of `sweep.csv`.
#[derive(Clone, Debug)]
pub(super) struct Row {
    pub(super) status: i32,
    pub(super) wall_s: f64,
    pub(super) diagnosis: String,
    pub(super) metrics: Vec<(String, f64)>,
}

const FIXED: [&str; 4] = ["case", "status", "wall_s", "diagnosis"];

fn metric_names(rows: &BTreeMap<usize, Row>, only: &[String]) -> Vec<String> {
    if !only.is_empty() {
        return only.to_vec();
    }
    let mut names: Vec<String> = Vec::new();
    for row in rows.values() {
        for (name, _) in &row.metrics {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    names
}

pub(super) fn write_csv(
    path: &Path,
    axes: &[Axis],
    all: &[Case],
    rows: &BTreeMap<usize, Row>,
    only: &[String],
) -> Result<(), String> {
    let names = metric_names(rows, only);
    let mut out = String::new();
    let header: Vec<String> = FIXED[..1]
        .iter()
        .map(|s| s.to_string())
        .chain(axes.iter().map(|a| a.path.clone()))
        .chain(FIXED[1..].iter().map(|s| s.to_string()))
        .chain(names.iter().cloned())
        .collect();
    csv::push_record(&mut out, &header);
    for case in all {
        let Some(row) = rows.get(&case.index) else {
            continue;
        };
        let mut fields = vec![case.name()];
        fields.extend(axes.iter().zip(&case.at).map(|(a, &k)| a.values[k].clone()));
        fields.push(row.status.to_string());
        fields.push(format!("{:.2}", row.wall_s));
        fields.push(row.diagnosis.clone());
        for name in &names {
            let v = row.metrics.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
            fields.push(v.map_or(String::new(), |v| format!("{v}")));
        }
        csv::push_record(&mut out, &fields);
    }
    std::fs::write(path, out).map_err(|e| format!("{}: {e}", path.display()))
}

/// The rows of an earlier `sweep.csv` of the same axes, by case name; empty when there is
/// none or its columns are another sweep's.
pub(super) fn read_kept_rows(path: &Path, axes: &[Axis]) -> BTreeMap<String, Row> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return BTreeMap::new();
    };
    let mut lines = text.lines().map(csv::parse_record);
    let Some(header) = lines.next() else {
        return BTreeMap::new();
    };
    let expected: Vec<&str> = FIXED[..1]
        .iter()
        .copied()
        .chain(axes.iter().map(|a| a.path.as_str()))
        .chain(FIXED[1..].iter().copied())
        .collect();
    if header.len() < expected.len() || header[..expected.len()] != expected[..] {
        return BTreeMap::new();
    }
    let first_metric = expected.len();
    lines
        .filter(|f| f.len() == header.len())
        .map(|f| {
            let n = axes.len();
            let row = Row {
                status: f[1 + n].parse().unwrap_or(-1),
                wall_s: f[2 + n].parse().unwrap_or(f64::NAN),
                diagnosis: f[3 + n].clone(),
                metrics: header[first_metric..]
                    .iter()
                    .zip(&f[first_metric..])
                    .filter_map(|(name, v)| v.parse().ok().map(|v| (name.clone(), v)))
                    .collect(),
            };
            (f[0].clone(), row)
        })
        .collect()
}

/// Each amplitude metric (or each `--metric`) against the first axis, one curve per value
/// of the second; damped linear theory beside a sway's probe amplitudes over frequency.
pub(super) fn response_figure(
    args: &SweepArgs,
    axes: &[Axis],
    all: &[Case],
    rows: &BTreeMap<usize, Row>,
    base: &Scene,
) -> Figure {
    let names: Vec<String> = metric_names(rows, &args.metric)
        .into_iter()
        .filter(|n| !args.metric.is_empty() || n.ends_with("amplitude"))
        .collect();
    let x_axis = &axes[0];
    let mut figure = Figure::default();
    for name in &names {
        let mut panel = Panel::new(name.clone(), x_axis.path.clone(), name.clone());
        let curves = axes.get(1).map_or(1, |a| a.values.len());
        for curve in 0..curves {
            let points: Vec<(f64, f64)> = all
                .iter()
                .filter(|c| c.at.get(1).is_none_or(|&k| k == curve))
                .filter_map(|c| {
                    let row = rows.get(&c.index)?;
                    let v = row.metrics.iter().find(|(n, _)| n == name)?.1;
                    Some((x_axis.numbers[c.at[0]], v))
                })
                .collect();
            let label = axes.get(1).map_or_else(
                || "slosh-ecs".to_string(),
                |a| format!("{} = {}", a.path, a.values[curve]),
            );
            panel = panel.with(Series::points(label, points));
        }
        if let Some(theory) = theory_curve(args, x_axis, base, name) {
            panel = panel.with(theory);
        }
        if let (Some(w1), true) = (first_mode(base), x_axis.path == "motion.frequency") {
            panel = panel.marker(w1, "ω₁");
        }
        figure.panels.push(panel);
    }
    figure
}

/// Damped linear theory's steady amplitude at a probe, over the swept sway frequency.
fn theory_curve(args: &SweepArgs, x_axis: &Axis, base: &Scene, metric: &str) -> Option<Series> {
    let probe = metric
        .strip_suffix(".forced_amplitude")
        .or_else(|| metric.strip_suffix(".amplitude"))?;
    if x_axis.path != "motion.frequency" {
        return None;
    }
    let Some(Motion::Sway { amplitude, .. }) = base.motion else {
        return None;
    };
    let crate::scene::FluidBody::Layer { depth, .. } = base.fluid.body else {
        return None;
    };
    let x = crate::validation::cases::probes(base)
        .iter()
        .find(|p| p.name == probe)?
        .x;
    let tank = RectangularTank {
        length: base.tank.length,
        depth,
        gravity: base.scheme.gravity,
    };
    let zeta = args.damping.unwrap_or(QUICK_FREE_DECAY_ZETA);
    let (lo, hi) = x_axis
        .numbers
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let s = x + 0.5 * base.tank.length;
    let points = (0..=200)
        .map(|k| {
            let w = lo + (hi - lo) * f64::from(k) / 200.0;
            (w, tank.sway_steady_amplitude(s, amplitude, w, zeta, 50))
        })
        .collect();
    Some(Series::line(format!("linear theory, ζ = {zeta}"), points))
}
