//! cost_accuracy.png: a study's error against wall time, log-log, a line per series (the
//! points that share the values of every axis but the resolution, in resolution order),
//! with the Pareto front marked.

use super::{Row, StudyRecord, reached_end, series};
use crate::output::plot::{register_font, to_io};
use plotters::prelude::*;
use std::path::Path;

/// The (wall time, error) of a row that can sit on log axes.
fn plotted(r: &Row) -> Option<(f64, f64)> {
    let (t, e) = (r.wall_time_s?, r.error?);
    (reached_end(&r.status) && t > 0.0 && e > 0.0 && t.is_finite() && e.is_finite())
        .then_some((t, e))
}

/// A log axis's span over `values`, widened so that no point sits on the frame, and its
/// ticks: m 10^k for m in 1..9, else in 1, 2, 5, else 1 alone, the densest that gives at
/// most 12 (a log axis's own ticks skip all but the powers of ten on a short span).
fn span(values: impl Iterator<Item = f64>) -> (std::ops::Range<f64>, Vec<f64>) {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let (lo, hi) = if hi == 0.0 {
        (1.0, 10.0)
    } else {
        (lo / 1.4, hi * 1.4)
    };
    let ticks = |mantissas: &[f64]| -> Vec<f64> {
        let first = lo.log10().floor() as i32;
        let last = hi.log10().ceil() as i32;
        (first..=last)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|t| *t >= lo && *t <= hi)
            .collect()
    };
    let all: Vec<f64> = (1..=9).map(f64::from).collect();
    let picked = [all, vec![1.0, 2.0, 5.0], vec![1.0]]
        .into_iter()
        .map(|m| ticks(&m))
        .find(|t| t.len() <= 12)
        .unwrap_or_default();
    (lo..hi, picked)
}

/// A log axis's tick, short at every magnitude.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.0e}")
    } else if a >= 1.0 {
        format!("{v:.0}")
    } else {
        let digits = (-a.log10().floor()) as usize;
        format!("{v:.digits$}")
    }
}

/// Writes the plot of `record`'s rows to `path`.
pub fn cost_accuracy(path: &Path, record: &StudyRecord) -> std::io::Result<()> {
    register_font();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let groups = series(record);
    let points: Vec<(f64, f64)> = record.rows.iter().filter_map(plotted).collect();
    let (x, x_ticks) = span(points.iter().map(|p| p.0));
    let (y, y_ticks) = span(points.iter().map(|p| p.1));
    // Each point is labelled with its resolution: particles across, or the spacing.
    let resolution = record
        .columns
        .iter()
        .position(|c| c.starts_with("resolution"));
    let prefix = match resolution.map(|i| record.columns[i].as_str()) {
        Some("resolution.spacing") => "dx = ",
        _ => "N = ",
    };
    let tmp = path.with_extension("tmp.png");
    {
        let root = BitMapBackend::new(&tmp, (960, 680)).into_drawing_area();
        root.fill(&WHITE).map_err(to_io)?;
        let caption = if points.is_empty() {
            format!("study {}: no point reached its end", record.name)
        } else {
            format!("study {}: what accuracy costs", record.name)
        };
        let mut chart = ChartBuilder::on(&root)
            .margin(20)
            .caption(caption, ("sans-serif", 22))
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(
                x.log_scale().with_key_points(x_ticks),
                y.log_scale().with_key_points(y_ticks),
            )
            .map_err(to_io)?;
        chart
            .configure_mesh()
            .x_desc("wall time (s)")
            .y_desc(record.error_label.as_str())
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .light_line_style(TRANSPARENT)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(to_io)?;
        let palette = [BLUE, RED, GREEN, MAGENTA, CYAN, RGBColor(230, 140, 0)];
        for (k, (label, rows)) in groups.iter().enumerate() {
            let c = palette[k % palette.len()];
            let shown: Vec<(f64, f64, String)> = rows
                .iter()
                .filter_map(|r| {
                    let (t, e) = plotted(r)?;
                    let n = match resolution {
                        Some(i) => r.values[i].clone(),
                        None => String::new(),
                    };
                    Some((t, e, n))
                })
                .collect();
            chart
                .draw_series(LineSeries::new(
                    shown.iter().map(|p| (p.0, p.1)),
                    ShapeStyle::from(&c).stroke_width(2),
                ))
                .map_err(to_io)?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart
                .draw_series(shown.iter().map(|p| Circle::new((p.0, p.1), 5, c.filled())))
                .map_err(to_io)?;
            chart
                .draw_series(shown.iter().filter(|p| !p.2.is_empty()).map(|p| {
                    EmptyElement::at((p.0, p.1))
                        + Text::new(format!("{prefix}{}", p.2), (12, -22), ("sans-serif", 13))
                }))
                .map_err(to_io)?;
        }
        let mut front: Vec<(f64, f64)> = record
            .rows
            .iter()
            .filter(|r| r.pareto)
            .filter_map(plotted)
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(
                front.iter().copied(),
                ShapeStyle::from(&BLACK.mix(0.6)).stroke_width(1),
            ))
            .map_err(to_io)?
            .label("Pareto front")
            .legend(|(x, y)| Circle::new((x + 10, y), 8, BLACK.stroke_width(2)));
        chart
            .draw_series(
                front
                    .iter()
                    .map(|p| Circle::new(*p, 9, BLACK.stroke_width(2))),
            )
            .map_err(to_io)?;
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerLeft)
            .draw()
            .map_err(to_io)?;
        root.present().map_err(to_io)?;
    }
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short_at_every_magnitude() {
        assert_eq!(tick(&20000.0), "2e4");
        assert_eq!(tick(&30.0), "30");
        assert_eq!(tick(&0.02), "0.02");
        assert_eq!(tick(&0.5), "0.5");
        assert_eq!(tick(&0.0002), "2e-4");
        let (range, ticks) = span([0.05, 0.07].into_iter());
        assert!(range.start < 0.05 && range.end > 0.07);
        // 0.05 / 1.4 to 0.07 * 1.4: every hundredth from 0.04 to 0.09.
        assert_eq!(ticks.len(), 6, "{ticks:?}");
        assert!((ticks[0] - 0.04).abs() < 1e-12 && (ticks[5] - 0.09).abs() < 1e-12);
        let (_, ticks) = span([1.0, 5e4].into_iter());
        assert!(ticks.contains(&10.0) && !ticks.contains(&20.0), "{ticks:?}");
    }
}
