//! `tangent validate moving-square`: SPHERIC Test 6, the square accelerated through a
//! closed box, at each Reynolds number against the reference force coefficients of
//! Colagrossi and Colicchio (data/reference/spheric6_force_re*.csv): per run
//! `drag.csv` (the drag coefficient's pressure and viscous parts in 0.1 s bins beside the
//! reference's) and `drag.png`; over the runs `moving_square.csv`.

use crate::output::{csv, plot};
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;

/// The width of the bins the drag is compared in, s (the reference's records carry
/// high-frequency oscillations: SPHExample compares over such bins).
pub const BIN: f64 = 0.1;

/// The reference's (t, cd_p, cd_v) at Reynolds number `re`, where it has them.
pub fn reference(re: u32) -> Option<Vec<[f64; 3]>> {
    let text = match re {
        50 => include_str!("../../data/reference/spheric6_force_re050.csv"),
        100 => include_str!("../../data/reference/spheric6_force_re100.csv"),
        150 => include_str!("../../data/reference/spheric6_force_re150.csv"),
        _ => return None,
    };
    Some(
        text.lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
            .filter_map(|l| {
                let c: Vec<f64> = l.split(',').filter_map(|x| x.trim().parse().ok()).collect();
                (c.len() == 3).then(|| [c[0], c[1], c[2]])
            })
            .collect(),
    )
}

/// The means of (t, a, b) samples over the bins [k BIN, (k + 1) BIN) up to `end`: the
/// integral of the record, linear between samples, over the part of the bin it covers,
/// over that part's length; a bin the record does not reach is NaN. A count of samples
/// per bin would weigh a record by where its samples fall: the reference's come 0.03 s
/// apart, a run's on its output steps, and on the start's steep rise a bin's samples
/// centred 0.015 s apart differ by a fifth.
pub fn bins(samples: &[[f64; 3]], end: f64) -> Vec<[f64; 2]> {
    let count = (end / BIN).round() as usize;
    let mut sum = vec![[0.0; 2]; count];
    let mut covered = vec![0.0; count];
    for w in samples.windows(2) {
        let (s0, s1) = (w[0], w[1]);
        if s1[0] <= s0[0] {
            continue;
        }
        let at = |t: f64, c: usize| s0[c] + (s1[c] - s0[c]) * (t - s0[0]) / (s1[0] - s0[0]);
        let first = (s0[0] / BIN).floor().max(0.0) as usize;
        for (k, (sum, covered)) in sum.iter_mut().zip(&mut covered).enumerate().skip(first) {
            let (lo, hi) = (s0[0].max(k as f64 * BIN), s1[0].min((k + 1) as f64 * BIN));
            if lo >= s1[0] {
                break;
            }
            if hi > lo {
                let mid = 0.5 * (lo + hi);
                sum[0] += at(mid, 1) * (hi - lo);
                sum[1] += at(mid, 2) * (hi - lo);
                *covered += hi - lo;
            }
        }
    }
    sum.iter()
        .zip(&covered)
        .map(|(s, &c)| match c > 0.0 {
            true => [s[0] / c, s[1] / c],
            false => [f64::NAN; 2],
        })
        .collect()
}

/// One row of `tangent validate moving-square`.
#[derive(Clone, Debug, Serialize)]
pub struct MovingSquareRow {
    pub case: String,
    pub reynolds: u32,
    /// The mean |C_D - C_D,ref| over the bins of 2 <= t <= 8 s, over the reference's mean
    /// C_D there (NaN where the run or the reference has no such bin).
    pub drag_error_2_to_8: f64,
    /// The largest pressure part of the bins before t = 1 s, the run's and the
    /// reference's (the start's peak, near t = 0.5 s).
    pub pressure_peak: f64,
    pub pressure_peak_reference: f64,
    /// The means of the parts over the bins of 2 <= t <= 8 s: the run's pressure and
    /// viscous parts, then the reference's.
    pub pressure_mean_2_to_8: f64,
    pub viscous_mean_2_to_8: f64,
    pub pressure_mean_2_to_8_reference: f64,
    pub viscous_mean_2_to_8_reference: f64,
    pub steps: u64,
    pub wall_crossings: u64,
    pub wall_time_s: f64,
    pub status: String,
}

/// The square's drag from a run's forces.csv: (t, cd_p, cd_v) with the drag against its
/// motion along +x (minus the x-force).
fn drag_of(dir: &Path) -> Result<Vec<[f64; 3]>, super::SweepError> {
    let path = dir.join("forces.csv");
    let bad = |message: String| super::SweepError::Summary {
        path: path.clone(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| bad(format!("no column {name}")))
    };
    let (p, v) = (column("walls0_cx_p")?, column("walls0_cx_v")?);
    Ok(lines
        .map(|l| {
            let c: Vec<f64> = l
                .split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect();
            [c[0], -c[p], -c[v]]
        })
        .collect())
}

/// Runs (or, with `reuse`, reads) `cases/moving-square-re<N>.toml` for each N under
/// `out/re<N>/`, writes each run's drag.csv and drag.png, and `out/moving_square.csv`.
pub fn sweep(
    cases: &Path,
    reynolds: &[u32],
    extra: &[String],
    out: &Path,
    backend: &mut super::BackendFactory,
    opts: &super::SweepOptions,
) -> Result<Vec<MovingSquareRow>, super::SweepError> {
    let mut rows = Vec::new();
    for &re in reynolds {
        let scene = Scene::open(&cases.join(format!("moving-square-re{re}.toml")), extra)?;
        let end = scene.time.end;
        let dir = out.join(format!("re{re}"));
        let finished = |v: &serde_json::Value| v.pointer("/forces").is_some_and(|x| x.is_array());
        let summary = super::run_or_reuse(scene.clone(), &dir, finished, backend, opts)?;
        let run = bins(&drag_of(&dir)?, end);
        let reference = reference(re).map(|r| bins(&r, end));
        // Bin edges as the decimals they are (k times 0.1 is not, in binary).
        let edge = |k: usize| (k as f64 * BIN * 1e9).round() / 1e9;
        let mut table = Vec::new();
        for (k, b) in run.iter().enumerate() {
            let r = reference.as_ref().map_or([f64::NAN; 2], |r| r[k]);
            table.push(vec![
                edge(k),
                edge(k + 1),
                b[0],
                b[1],
                b[0] + b[1],
                r[0],
                r[1],
                r[0] + r[1],
            ]);
        }
        csv::write_table(
            &dir.join("drag.csv"),
            &format!(
                "{}: the square's drag coefficient F / (0.5 rho U^2 D) against its motion, pressure and viscous parts, in {BIN} s bins, beside the reference (Colagrossi and Colicchio, SPHERIC Test 6)",
                scene.name
            ),
            &[
                "t_start_s",
                "t_end_s",
                "cd_p",
                "cd_v",
                "cd",
                "reference_cd_p",
                "reference_cd_v",
                "reference_cd",
            ],
            &table,
        )?;
        let curve = |c: usize| -> Vec<(f64, f64)> {
            table
                .iter()
                .filter(|r| r[c].is_finite())
                .map(|r| (0.5 * (r[0] + r[1]), r[c]))
                .collect()
        };
        plot::drag_curves(
            &dir.join("drag.png"),
            &format!("{}: drag coefficient, {BIN} s bins", scene.name),
            &[
                ("tangent C_D,p", curve(2)),
                ("tangent C_D,v", curve(3)),
                ("reference C_D,p", curve(5)),
                ("reference C_D,v", curve(6)),
            ],
        )?;
        let late: Vec<&Vec<f64>> = table
            .iter()
            .filter(|r| r[0] >= 2.0 - 1e-9 && r[4].is_finite() && r[7].is_finite())
            .collect();
        let late_mean = |f: &dyn Fn(&[f64]) -> f64| match late.len() {
            0 => f64::NAN,
            n => late.iter().map(|r| f(r)).sum::<f64>() / n as f64,
        };
        let drag_error_2_to_8 = late_mean(&|r| (r[4] - r[7]).abs()) / late_mean(&|r| r[7]);
        let peak = |c: usize| {
            table
                .iter()
                .filter(|r| r[1] <= 1.0 + 1e-9 && r[c].is_finite())
                .map(|r| r[c])
                .fold(f64::NAN, f64::max)
        };
        let num = |k: &str| {
            summary
                .pointer(k)
                .and_then(|x| x.as_f64())
                .unwrap_or(f64::NAN)
        };
        rows.push(MovingSquareRow {
            case: scene.name.clone(),
            reynolds: re,
            drag_error_2_to_8,
            pressure_peak: peak(2),
            pressure_peak_reference: peak(5),
            pressure_mean_2_to_8: late_mean(&|r| r[2]),
            viscous_mean_2_to_8: late_mean(&|r| r[3]),
            pressure_mean_2_to_8_reference: late_mean(&|r| r[5]),
            viscous_mean_2_to_8_reference: late_mean(&|r| r[6]),
            steps: num("/steps") as u64,
            wall_crossings: num("/wall_crossings") as u64,
            wall_time_s: num("/wall_time_s"),
            status: summary
                .pointer("/status")
                .and_then(|x| x.as_str())
                .unwrap_or("")
                .to_string(),
        });
    }
    let table: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            vec![
                r.reynolds as f64,
                r.drag_error_2_to_8,
                r.pressure_peak,
                r.pressure_peak_reference,
                r.pressure_mean_2_to_8,
                r.viscous_mean_2_to_8,
                r.pressure_mean_2_to_8_reference,
                r.viscous_mean_2_to_8_reference,
                r.steps as f64,
                r.wall_crossings as f64,
                r.wall_time_s,
            ]
        })
        .collect();
    csv::write_table(
        &out.join("moving_square.csv"),
        "SPHERIC Test 6: per Reynolds number, the mean |C_D - C_D,ref| over the 0.1 s bins of 2 <= t <= 8 s over the reference's mean there, the pressure part's largest bin before t = 1 s, the run's and the reference's, and the means of the pressure and viscous parts over the bins of 2 <= t <= 8 s, the run's and the reference's",
        &[
            "reynolds",
            "drag_error_2_to_8",
            "pressure_peak",
            "pressure_peak_reference",
            "pressure_mean_2_to_8",
            "viscous_mean_2_to_8",
            "pressure_mean_2_to_8_reference",
            "viscous_mean_2_to_8_reference",
            "steps",
            "wall_crossings",
            "wall_time_s",
        ],
        &table,
    )?;
    Ok(rows)
}

/// The table as text.
pub fn format_table(rows: &[MovingSquareRow]) -> String {
    let mut s = String::from(
        "   Re  |dC_D|/C_D (2-8 s)  C_D,p peak  reference  steps  crossings  wall (s)  status\n",
    );
    // A run that ends before t = 2 s has no drag error over 2-8 s: "-" rather than NaN.
    let cell = |x: f64| match x.is_finite() {
        true => format!("{x:.3}"),
        false => "-".to_string(),
    };
    for r in rows {
        s += &format!(
            "{:>5} {:>18} {:>11.3} {:>10.3} {:>6} {:>10} {:>9.0}  {}\n",
            r.reynolds,
            cell(r.drag_error_2_to_8),
            r.pressure_peak,
            r.pressure_peak_reference,
            r.steps,
            r.wall_crossings,
            r.wall_time_s,
            r.status
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_references_read_and_bin() {
        for re in [50, 100, 150] {
            let r = reference(re).unwrap();
            assert!(r.len() > 250, "{re}: {}", r.len());
            let b = bins(&r, 8.0);
            assert_eq!(b.len(), 80);
            // After the start the drag settles near 1 to 2 (Colagrossi and Colicchio).
            assert!(b[50][0] + b[50][1] > 0.5 && b[50][0] + b[50][1] < 3.0);
        }
        assert!(reference(70).is_none());
    }

    #[test]
    fn bins_do_not_depend_on_where_the_samples_fall() {
        // A line sampled 0.03 s apart and 0.02 s apart has the same bin means: the
        // line's value at each bin's middle.
        let line = |dt: f64| -> Vec<[f64; 3]> {
            (0..=(1.0 / dt).round() as usize)
                .map(|k| {
                    let t = k as f64 * dt;
                    [t, 3.0 * t, 1.0 - t]
                })
                .collect()
        };
        for dt in [0.03, 0.02] {
            let b = bins(&line(dt), 1.2);
            for (k, b) in b.iter().enumerate().take(9) {
                let mid = (k as f64 + 0.5) * BIN;
                assert!((b[0] - 3.0 * mid).abs() < 1e-12, "{dt}: bin {k} {b:?}");
                assert!((b[1] - (1.0 - mid)).abs() < 1e-12, "{dt}: bin {k} {b:?}");
            }
            assert!(b[11][0].is_nan(), "past the record: {:?}", b[11]);
        }
    }
}
