//! PNG charts for the validation report and the studies: a figure is a column of panels,
//! each with line or marker series and labelled vertical markers, drawn with plotters'
//! bitmap backend and a compiled-in DejaVu Sans (so no system font is needed).
//!
//! Logarithmic axes are drawn by plotting log₁₀ of the values and labelling the ticks with
//! the values themselves.

use crate::output::csv;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesKind {
    /// A polyline through the points.
    Line,
    /// A marker at each point.
    Points,
}

/// One data series of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub kind: SeriesKind,
}

impl Series {
    /// A line series.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            kind: SeriesKind::Line,
        }
    }

    /// A marker series.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            kind: SeriesKind::Points,
        }
    }
}

/// One chart: axes, series, vertical markers.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Labelled vertical lines (x, label), e.g. ω₁ on a spectrum.
    pub markers: Vec<(f64, String)>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
}

impl Panel {
    /// A panel with a title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// Adds a series.
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a labelled vertical marker.
    pub fn marker(mut self, x: f64, label: impl Into<String>) -> Self {
        self.markers.push((x, label.into()));
        self
    }
}

/// A column of panels saved as one PNG.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

impl Figure {
    /// A figure of one panel.
    pub fn single(panel: Panel) -> Self {
        Self {
            panels: vec![panel],
        }
    }

    /// The figure's data as CSV, one row per point: `panel,series,x,y`, so that every curve
    /// of the PNG can be read back and replotted, or compared, without the run.
    pub fn csv(&self) -> String {
        let mut out = String::new();
        csv::push_record(&mut out, ["panel", "series", "x", "y"]);
        for panel in &self.panels {
            for series in &panel.series {
                for (x, y) in &series.points {
                    let (x, y) = (x.to_string(), y.to_string());
                    csv::push_record(&mut out, [&panel.title, &series.label, &x, &y]);
                }
            }
        }
        out
    }
}

const WIDTH: u32 = 1100;
const PANEL_HEIGHT: u32 = 420;
pub(crate) const FONT: &str = "sans-serif";
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("fonts/DejaVuSans.ttf");
        // The compiled-in font is valid (tested); a failure would leave text undrawn.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, bytes);
    });
}

/// Draws `figure` into a PNG at `path`. Non-finite points (and non-positive ones on a log
/// axis) are left out.
pub fn render(figure: &Figure, path: &Path) -> Result<(), String> {
    register_font();
    let height = PANEL_HEIGHT * figure.panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((figure.panels.len().max(1), 1));
    for (panel, area) in figure.panels.iter().zip(areas) {
        draw_panel(panel, &area).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    root.present()
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn axis(v: f64, log: bool) -> Option<f64> {
    let v = if log {
        (v > 0.0).then(|| v.log10())?
    } else {
        v
    };
    v.is_finite().then_some(v)
}

fn tick_label(v: f64, log: bool) -> String {
    let v = if log { 10f64.powf(v) } else { v };
    let a = v.abs();
    if !log && a < 1e-12 {
        // A tick at zero computed as a rounding residue (e.g. -2.8e-17).
        return "0".to_string();
    }
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-9)
    };
    (lo - pad, hi + pad)
}

fn draw_panel(
    panel: &Panel,
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
) -> Result<(), Box<dyn std::error::Error>> {
    let data: Vec<Vec<(f64, f64)>> = panel
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .filter_map(|&(x, y)| Some((axis(x, panel.log_x)?, axis(y, panel.log_y)?)))
                .collect()
        })
        .collect();
    let xs = data
        .iter()
        .flatten()
        .map(|p| p.0)
        .chain(panel.markers.iter().filter_map(|m| axis(m.0, panel.log_x)));
    let (x0, x1) = range(xs);
    let (y0, y1) = range(data.iter().flatten().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&|v| tick_label(*v, panel.log_x))
        .y_label_formatter(&|v| tick_label(*v, panel.log_y))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (k, (series, points)) in panel.series.iter().zip(&data).enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let drawn = match series.kind {
            SeriesKind::Line => chart.draw_series(LineSeries::new(
                points.iter().copied(),
                colour.stroke_width(2),
            ))?,
            SeriesKind::Points => {
                chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?
            }
        };
        drawn
            .label(series.label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 16, y + 4)], colour.filled()));
    }
    for (k, (x, label)) in panel.markers.iter().enumerate() {
        if let Some(x) = axis(*x, panel.log_x) {
            let grey = RGBColor(90, 90, 90);
            chart.draw_series(LineSeries::new([(x, y0), (x, y1)], grey.stroke_width(1)))?;
            // Labels step down so that markers close together stay readable.
            let drop = 0.04 + 0.06 * (k % 5) as f64;
            chart.draw_series(std::iter::once(Text::new(
                label.clone(),
                (x, y1 - drop * (y1 - y0)),
                (FONT, 14).into_font().color(&grey),
            )))?;
        }
    }
    if !panel.series.is_empty() {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_panel_figure_renders_to_a_png() {
        let dir = std::env::temp_dir().join(format!("slosh-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("figure.png");
        let line: Vec<(f64, f64)> = (0..100)
            .map(|k| (k as f64 * 0.1, (k as f64 * 0.1).sin()))
            .collect();
        let figure = Figure {
            panels: vec![
                Panel::new("signal", "t [s]", "x [m]")
                    .with(Series::line("sin", line))
                    .marker(3.0, "mark"),
                Panel {
                    log_x: true,
                    log_y: true,
                    ..Panel::new("log-log", "cost", "error")
                }
                .with(Series::points(
                    "runs",
                    vec![(1.0, 0.1), (10.0, 0.01), (-1.0, 5.0)],
                )),
            ],
        };
        render(&figure, &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(bytes.len() > 10_000, "{} bytes", bytes.len());
        std::fs::remove_dir_all(&dir).unwrap();
        let csv = figure.csv();
        let rows: Vec<&str> = csv.lines().collect();
        assert_eq!(rows[0], "panel,series,x,y");
        assert_eq!(rows.len(), 1 + 100 + 3);
        assert_eq!(rows[101], "log-log,runs,1,0.1");
    }
}
