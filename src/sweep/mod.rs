//! Sweeps: many runs of one scene over a grid of settings, and their response curves.
//!
//! `slosh-ecs sweep SCENE --over PATH=START:STOP:N --over PATH=V1,V2,...` runs the Cartesian
//! product of the axes' values (any scene path, as `--set` takes it), each case a full run
//! with its own MCAP file, J at a time; [`metrics`] reads each run's file after it ends, and
//! `DIR/sweep.csv` and `DIR/response.png` collect them. A case already in `sweep.csv` with
//! exit status 0 is not rerun.

pub mod metrics;

use crate::validation::linear_theory::RectangularTank;

/// One swept scene path and its values, as `--set` takes them.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The scene path, e.g. `motion.frequency`.
    pub path: String,
    /// The values, as written into the scene.
    pub values: Vec<String>,
    /// The values as numbers where they are (for the plot's x axis), else their index.
    pub numbers: Vec<f64>,
}

impl Axis {
    /// Parses `PATH=START:STOP:N` (N values, ends included) or `PATH=V1,V2,...`. With
    /// `w1` after START and STOP (`motion.frequency=0.6w1:1.4w1:17`) they are multiples of
    /// the first natural frequency ω₁ = `first_mode` (Eq. 12).
    pub fn parse(arg: &str, first_mode: Option<f64>) -> Result<Self, String> {
        let (path, spec) = arg
            .split_once('=')
            .ok_or_else(|| format!("--over {arg}: expected PATH=START:STOP:N or PATH=V1,V2,..."))?;
        let path = path.trim().to_string();
        if path.is_empty() {
            return Err(format!("--over {arg}: the path is empty"));
        }
        let number = |s: &str| -> Result<f64, String> {
            let s = s.trim();
            let (s, scale) = match s.strip_suffix("w1") {
                Some(rest) => (
                    rest,
                    first_mode.ok_or_else(|| {
                        format!(
                            "--over {arg}: `w1` needs a scene with a fluid layer (ω₁ of Eq. 12)"
                        )
                    })?,
                ),
                None => (s, 1.0),
            };
            s.parse::<f64>()
                .map(|v| v * scale)
                .map_err(|_| format!("--over {arg}: `{s}` is not a number"))
        };
        let parts: Vec<&str> = spec.split(':').collect();
        if parts.len() == 3 && parts[..2].iter().any(|p| p.trim().ends_with("w1")) {
            number(parts[0])?;
            number(parts[1])?;
        }
        let range = (parts.len() == 3)
            .then(|| {
                Some((
                    number(parts[0]).ok()?,
                    number(parts[1]).ok()?,
                    parts[2].trim(),
                ))
            })
            .flatten();
        let (values, numbers): (Vec<String>, Vec<f64>) = if let Some((start, stop, n)) = range {
            let n: usize = n
                .parse()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| format!("--over {arg}: N must be a whole number ≥ 1"))?;
            (0..n)
                .map(|k| {
                    let v = if n == 1 {
                        start
                    } else {
                        start + (stop - start) * k as f64 / (n - 1) as f64
                    };
                    (format!("{v}"), v)
                })
                .unzip()
        } else {
            let listed = top_level_items(spec);
            let mut values = Vec::with_capacity(listed.len());
            let mut numbers = Vec::with_capacity(listed.len());
            for (k, v) in listed.iter().enumerate() {
                let v = v.trim();
                if v.ends_with("w1") {
                    // A `w1` value is written as the number it stands for.
                    let n = number(v)?;
                    values.push(format!("{n}"));
                    numbers.push(n);
                } else {
                    values.push(v.to_string());
                    numbers.push(v.parse().unwrap_or(k as f64));
                }
            }
            (values, numbers)
        };
        if values.iter().any(|v| v.is_empty()) {
            return Err(format!("--over {arg}: an empty value"));
        }
        Ok(Self {
            path,
            values,
            numbers,
        })
    }
}

/// `text` split at the commas outside brackets: `None, Some((a: 1, b: 2))` is two items.
fn top_level_items(text: &str) -> Vec<&str> {
    let (mut items, mut depth, mut start) = (Vec::new(), 0i32, 0);
    for (k, c) in text.char_indices() {
        match c {
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&text[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    items.push(&text[start..]);
    items
}

/// One case of a sweep: its number and the value of each axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// 0-based, in the product's order (the first axis varies fastest).
    pub index: usize,
    /// The value index along each axis.
    pub at: Vec<usize>,
}

impl Case {
    /// The `--set` overrides of this case.
    pub fn overrides(&self, axes: &[Axis]) -> Vec<String> {
        axes.iter()
            .zip(&self.at)
            .map(|(a, &k)| format!("{}={}", a.path, a.values[k]))
            .collect()
    }

    /// The case's name, for its run file: `case_007`.
    pub fn name(&self) -> String {
        format!("case_{:03}", self.index)
    }
}

/// The Cartesian product of the axes, the first varying fastest.
pub fn cases(axes: &[Axis]) -> Vec<Case> {
    let total: usize = axes.iter().map(|a| a.values.len()).product();
    (0..total)
        .map(|index| {
            let mut rest = index;
            let at = axes
                .iter()
                .map(|a| {
                    let k = rest % a.values.len();
                    rest /= a.values.len();
                    k
                })
                .collect();
            Case { index, at }
        })
        .collect()
}

/// ω₁ of a scene's fluid layer (Eq. 12), for `w1` values; `None` for a column.
pub fn first_mode(scene: &crate::scene::Scene) -> Option<f64> {
    match scene.fluid.body {
        crate::scene::FluidBody::Layer { depth, .. } => Some(
            RectangularTank {
                length: scene.tank.length,
                depth,
                gravity: scene.scheme.gravity,
            }
            .natural_frequency(1),
        ),
        crate::scene::FluidBody::Column { .. } => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_ranges_lists_and_multiples_of_the_first_mode() {
        let a = Axis::parse("motion.frequency=1:2:3", None).unwrap();
        assert_eq!(a.values, ["1", "1.5", "2"]);
        let w = Axis::parse("motion.frequency=0.5w1:1w1:2", Some(3.0)).unwrap();
        assert_eq!(w.numbers, [1.5, 3.0]);
        let l = Axis::parse(
            "scheme.shifting=None, Some((velocity: Local, beta: 1))",
            None,
        );
        let l = l.unwrap();
        assert_eq!(l.values[0], "None");
        assert_eq!(l.numbers, [0.0, 1.0]);
        assert!(Axis::parse("motion.frequency", None).is_err());
        assert!(Axis::parse("motion.frequency=1:2:0", None).is_err());
        assert!(
            Axis::parse("motion.frequency=1w1:2w1:3", None)
                .unwrap_err()
                .contains("ω₁")
        );
    }

    #[test]
    fn the_product_varies_the_first_axis_fastest() {
        let a = Axis::parse("a=1,2,3", None).unwrap();
        let b = Axis::parse("b=10,20", None).unwrap();
        let cases = cases(&[a.clone(), b.clone()]);
        assert_eq!(cases.len(), 6);
        assert_eq!(cases[1].overrides(&[a.clone(), b.clone()]), ["a=2", "b=10"]);
        assert_eq!(cases[4].overrides(&[a, b]), ["a=2", "b=20"]);
        assert_eq!(cases[4].name(), "case_004");
    }
}
