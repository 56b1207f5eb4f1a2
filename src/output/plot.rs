//! PNG plots (plotters, bitmap backend, the DejaVu font embedded so that no system font is
//! needed).

use crate::validate::cavity::CavityComparison;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TrueType file; failure here is a build defect.
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans font does not load"));
    });
}

fn to_io(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Both cavity centre lines against Ghia et al. (1982): u(y) on x = L/2 on the left,
/// v(x) on y = L/2 on the right.
pub fn cavity_profiles(path: &Path, title: &str, cmp: &CavityComparison) -> std::io::Result<()> {
    register_font();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("tmp.png");
    {
        let root = BitMapBackend::new(&tmp, (1400, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(to_io)?;
        let root = root.titled(title, ("sans-serif", 24)).map_err(to_io)?;
        let (left, right) = root.split_horizontally(700);
        let line_style = ShapeStyle::from(&BLUE).stroke_width(2);
        {
            let mut chart = ChartBuilder::on(&left)
                .margin(20)
                .x_label_area_size(45)
                .y_label_area_size(55)
                .caption("u / U on x = L/2", ("sans-serif", 20))
                .build_cartesian_2d(-0.5f64..1.05, 0f64..1.0)
                .map_err(to_io)?;
            chart
                .configure_mesh()
                .x_desc("u / U")
                .y_desc("y / L")
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(to_io)?;
            chart
                .draw_series(LineSeries::new(
                    cmp.u
                        .coordinate
                        .iter()
                        .zip(&cmp.u.value)
                        .map(|(y, u)| (*u, *y)),
                    line_style,
                ))
                .map_err(to_io)?
                .label("SPH (MBT)")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
            chart
                .draw_series(
                    cmp.ghia_u
                        .iter()
                        .map(|(y, u, _)| Circle::new((*u, *y), 4, RED.filled())),
                )
                .map_err(to_io)?
                .label("Ghia et al. 1982")
                .legend(|(x, y)| Circle::new((x + 10, y), 4, RED.filled()));
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 14))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(to_io)?;
        }
        {
            let mut chart = ChartBuilder::on(&right)
                .margin(20)
                .x_label_area_size(45)
                .y_label_area_size(55)
                .caption("v / U on y = L/2", ("sans-serif", 20))
                .build_cartesian_2d(0f64..1.0, -0.6f64..0.45)
                .map_err(to_io)?;
            chart
                .configure_mesh()
                .x_desc("x / L")
                .y_desc("v / U")
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(to_io)?;
            chart
                .draw_series(LineSeries::new(
                    cmp.v
                        .coordinate
                        .iter()
                        .zip(&cmp.v.value)
                        .map(|(x, v)| (*x, *v)),
                    line_style,
                ))
                .map_err(to_io)?;
            chart
                .draw_series(
                    cmp.ghia_v
                        .iter()
                        .map(|(x, v, _)| Circle::new((*x, *v), 4, RED.filled())),
                )
                .map_err(to_io)?;
        }
        root.present().map_err(to_io)?;
    }
    std::fs::rename(&tmp, path)
}
