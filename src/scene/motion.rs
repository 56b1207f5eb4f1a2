//! Walls that move through the fluid (`[[walls]] motion.*`): a translation and a rotation
//! about a centre that travels with it, each constant or tabled in time.
//!
//! Every law is a function of time alone, and positions come from the integrals of the
//! laws from t = 0, never from summed steps: a wall is where its law puts it at any time,
//! so a resumed run and an uninterrupted one place it alike.

use super::case::MotionSection;
use super::error::CaseError;
use super::geometry::Shape;
use glam::DVec2;
use std::path::Path;

/// A value in time: constant, or linear between rows (t, value) and held beyond the
/// first and the last.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    times: Vec<f64>,
    values: Vec<f64>,
}

impl Series {
    pub fn constant(value: f64) -> Series {
        Series {
            times: vec![0.0],
            values: vec![value],
        }
    }

    /// Rows whose times increase strictly (checked by the parser).
    fn table(times: Vec<f64>, values: Vec<f64>) -> Series {
        Series { times, values }
    }

    pub fn value(&self, t: f64) -> f64 {
        let (ts, vs) = (&self.times, &self.values);
        let last = ts.len() - 1;
        if t <= ts[0] {
            return vs[0];
        }
        if t >= ts[last] {
            return vs[last];
        }
        let k = ts.partition_point(|&x| x <= t) - 1;
        let s = (t - ts[k]) / (ts[k + 1] - ts[k]);
        vs[k] + s * (vs[k + 1] - vs[k])
    }

    /// The integral of the value from 0 to `t`: exact, piece by piece (trapezoids on the
    /// linear pieces, rectangles on the held ends).
    pub fn integral(&self, t: f64) -> f64 {
        let (lo, hi, sign) = if t >= 0.0 {
            (0.0, t, 1.0)
        } else {
            (t, 0.0, -1.0)
        };
        // The breakpoints of the piecewise-linear value inside (lo, hi), with both ends.
        let mut cuts = vec![lo];
        cuts.extend(self.times.iter().copied().filter(|&x| x > lo && x < hi));
        cuts.push(hi);
        let sum: f64 = cuts
            .windows(2)
            .map(|w| 0.5 * (w[1] - w[0]) * (self.value(w[0]) + self.value(w[1])))
            .sum();
        sign * sum
    }

    /// The largest |value| the law takes.
    pub fn largest(&self) -> f64 {
        self.values.iter().fold(0.0, |m, v| m.max(v.abs()))
    }
}

/// How one wall moves.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// The wall's index in [`super::Scene::walls`].
    pub wall: usize,
    /// The translation velocity's two components, m/s.
    pub velocity: [Series; 2],
    /// The angular velocity, rad/s counter-clockwise; none for a wall that only translates.
    pub angular_velocity: Option<Series>,
    /// The centre of rotation at t = 0 (the point torques are taken about), m.
    pub center: DVec2,
}

/// Where a moving body is at one time: what the wall-motion stage needs to place its
/// particles (the same few numbers the GPU pass reads).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// The centre of rotation now, m.
    pub center: DVec2,
    /// The translation velocity now, m/s.
    pub velocity: DVec2,
    /// The angle turned since t = 0, rad.
    pub angle: f64,
    /// The angular velocity now, rad/s.
    pub angular_velocity: f64,
}

impl Motion {
    pub fn rotates(&self) -> bool {
        self.angular_velocity.is_some()
    }

    pub fn state(&self, t: f64) -> BodyState {
        let displacement = DVec2::new(self.velocity[0].integral(t), self.velocity[1].integral(t));
        let (angle, angular_velocity) = match &self.angular_velocity {
            Some(w) => (w.integral(t), w.value(t)),
            None => (0.0, 0.0),
        };
        BodyState {
            center: self.center + displacement,
            velocity: DVec2::new(self.velocity[0].value(t), self.velocity[1].value(t)),
            angle,
            angular_velocity,
        }
    }

    /// The fastest any point within `reach` of the centre moves, m/s: a bound on the
    /// wall's speed for the scene's reference speed.
    pub fn largest_speed(&self, reach: f64) -> f64 {
        let u = self.velocity[0].largest().hypot(self.velocity[1].largest());
        u + self
            .angular_velocity
            .as_ref()
            .map_or(0.0, |w| w.largest() * reach)
    }
}

impl BodyState {
    /// Where a point of the body that was at `x0` at t = 0 is now, and its velocity
    /// (translation plus omega x r).
    pub fn place(&self, x0: DVec2, center0: DVec2) -> (DVec2, DVec2) {
        let r = DVec2::from_angle(self.angle).rotate(x0 - center0);
        let velocity = self.velocity + self.angular_velocity * r.perp();
        (self.center + r, velocity)
    }

    /// A direction of the body at t = 0 (a wall normal), turned with it.
    pub fn turn(&self, n0: DVec2) -> DVec2 {
        DVec2::from_angle(self.angle).rotate(n0)
    }
}

/// Reads `walls[entry].motion` into the [`Motion`] of scene wall `wall`; `centroid` is the
/// wall's own centre, the torque's reference where the case gives no centre. `err` makes
/// a refusal at a key.
pub fn parse(
    case_file: &str,
    entry: usize,
    wall: usize,
    m: &MotionSection,
    centroid: DVec2,
    err: &dyn Fn(&str, String) -> CaseError,
) -> Result<Motion, CaseError> {
    let key = |field: &str| format!("walls[{entry}].motion.{field}");
    let one_of = |fields: &[(&str, bool)]| -> Result<(), CaseError> {
        let given: Vec<&str> = fields.iter().filter(|f| f.1).map(|f| f.0).collect();
        if given.len() > 1 {
            return Err(err(
                &key(given[1]),
                format!(
                    "expected one of {}, found both `{}` and `{}`",
                    fields
                        .iter()
                        .map(|f| format!("`{}`", f.0))
                        .collect::<Vec<_>>()
                        .join(", "),
                    given[0],
                    given[1]
                ),
            ));
        }
        Ok(())
    };
    one_of(&[
        ("velocity", m.velocity.is_some()),
        ("velocity_table", m.velocity_table.is_some()),
        ("velocity_file", m.velocity_file.is_some()),
    ])?;
    one_of(&[
        ("angular_velocity", m.angular_velocity.is_some()),
        ("angular_velocity_table", m.angular_velocity_table.is_some()),
        ("angular_velocity_file", m.angular_velocity_file.is_some()),
    ])?;
    let finite = |field: &str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(err(
                &key(field),
                format!("expected a finite number, found {v}"),
            ))
        }
    };
    let velocity = if let Some(v) = m.velocity {
        [
            Series::constant(finite("velocity", v[0])?),
            Series::constant(finite("velocity", v[1])?),
        ]
    } else if let Some(rows) = &m.velocity_table {
        let rows: Vec<Vec<f64>> = rows.iter().map(|r| r.to_vec()).collect();
        table_of(&rows, &key("velocity_table"), None, err)?
    } else if let Some(name) = &m.velocity_file {
        let csv = read_csv(case_file, name, 3, &key("velocity_file"), err)?;
        table_of(&csv.rows, &key("velocity_file"), Some(&csv), err)?
    } else {
        [Series::constant(0.0), Series::constant(0.0)]
    };
    let angular_velocity = if let Some(w) = m.angular_velocity {
        Some(Series::constant(finite("angular_velocity", w)?))
    } else if let Some(rows) = &m.angular_velocity_table {
        let rows: Vec<Vec<f64>> = rows.iter().map(|r| r.to_vec()).collect();
        let [w] = table_of(&rows, &key("angular_velocity_table"), None, err)?;
        Some(w)
    } else if let Some(name) = &m.angular_velocity_file {
        let csv = read_csv(case_file, name, 2, &key("angular_velocity_file"), err)?;
        let [w] = table_of(&csv.rows, &key("angular_velocity_file"), Some(&csv), err)?;
        Some(w)
    } else {
        None
    };
    let translates =
        m.velocity.is_some() || m.velocity_table.is_some() || m.velocity_file.is_some();
    if !translates && angular_velocity.is_none() {
        return Err(err(
            &format!("walls[{entry}].motion"),
            "expected a translation (`velocity`, `velocity_table` or `velocity_file`) or a rotation (`angular_velocity`, `angular_velocity_table` or `angular_velocity_file`)".into(),
        ));
    }
    let center = match m.center {
        Some(c) if c.iter().all(|x| x.is_finite()) => DVec2::from(c),
        Some(c) => {
            return Err(err(
                &key("center"),
                format!("expected two finite numbers, found {c:?}"),
            ));
        }
        None if angular_velocity.is_some() => {
            return Err(err(
                &key("center"),
                "required for a rotating wall: the centre of rotation at t = 0, m".into(),
            ));
        }
        None => centroid,
    };
    Ok(Motion {
        wall,
        velocity,
        angular_velocity,
        center,
    })
}

/// A shape's own centre: a circle's centre, a polygon's mean corner, a segment's middle.
pub fn centroid(shape: &Shape) -> DVec2 {
    match shape {
        Shape::Segment { from, to, .. } => 0.5 * (*from + *to),
        Shape::Polygon { points, .. } => {
            points.iter().copied().sum::<DVec2>() / points.len() as f64
        }
        Shape::Circle { center, .. } => *center,
    }
}

/// The farthest a shape's points lie from `center`, m.
pub fn reach(shape: &Shape, center: DVec2) -> f64 {
    match shape {
        Shape::Segment { from, to, .. } => (*from - center).length().max((*to - center).length()),
        Shape::Polygon { points, .. } => points
            .iter()
            .map(|p| (*p - center).length())
            .fold(0.0, f64::max),
        Shape::Circle { center: c, radius } => (*c - center).length() + radius,
    }
}

/// `N` series from rows (t, value_1, ..., value_N) whose times increase strictly, from
/// the case's key or from `csv`, whose lines the messages name.
fn table_of<const N: usize>(
    rows: &[Vec<f64>],
    key: &str,
    csv: Option<&Csv>,
    err: &dyn Fn(&str, String) -> CaseError,
) -> Result<[Series; N], CaseError> {
    let row = |i: usize| match csv {
        Some(c) => format!("{}:{}", c.path, c.lines[i]),
        None => format!("row {}", i + 1),
    };
    if rows.is_empty() {
        let at = csv.map_or(String::new(), |c| format!(" in {}", c.path));
        return Err(err(
            key,
            format!("expected at least one row{at}, found none"),
        ));
    }
    for (i, r) in rows.iter().enumerate() {
        if let Some(x) = r.iter().find(|x| !x.is_finite()) {
            return Err(err(
                key,
                format!("expected finite numbers, found {x} at {}", row(i)),
            ));
        }
        if i > 0 && r[0] <= rows[i - 1][0] {
            return Err(err(
                key,
                format!(
                    "expected times increasing row by row, found t = {} after t = {} at {}",
                    r[0],
                    rows[i - 1][0],
                    row(i)
                ),
            ));
        }
    }
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    Ok(std::array::from_fn(|c| {
        Series::table(times.clone(), rows.iter().map(|r| r[c + 1]).collect())
    }))
}

/// A CSV file's rows of numbers, with the line each stands on.
struct Csv {
    path: String,
    rows: Vec<Vec<f64>>,
    lines: Vec<usize>,
}

/// The rows of a CSV file beside the case: `columns` numbers a row; blank lines, lines
/// starting with `#` and one header line of words before the first row are skipped.
fn read_csv(
    case_file: &str,
    name: &str,
    columns: usize,
    key: &str,
    err: &dyn Fn(&str, String) -> CaseError,
) -> Result<Csv, CaseError> {
    let path = Path::new(case_file)
        .parent()
        .unwrap_or(Path::new(""))
        .join(name);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| err(key, format!("cannot read {}: {e}", path.display())))?;
    let (mut rows, mut lines, mut header) = (Vec::new(), Vec::new(), false);
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let numbers: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
        match numbers {
            Ok(row) if row.len() == columns => {
                rows.push(row);
                lines.push(n + 1);
            }
            Err(_)
                if rows.is_empty()
                    && !header
                    && cells.iter().all(|c| c.parse::<f64>().is_err()) =>
            {
                header = true;
            }
            _ => {
                return Err(err(
                    key,
                    format!(
                        "{}:{}: expected {columns} numbers separated by commas, found `{line}`",
                        path.display(),
                        n + 1
                    ),
                ));
            }
        }
    }
    Ok(Csv {
        path: path.display().to_string(),
        rows,
        lines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_linear_between_rows_and_integrate_exactly() {
        let s = Series::table(vec![1.0, 2.0, 4.0], vec![0.0, 2.0, 2.0]);
        assert_eq!(s.value(0.5), 0.0);
        assert_eq!(s.value(1.5), 1.0);
        assert_eq!(s.value(3.0), 2.0);
        assert_eq!(s.value(9.0), 2.0);
        // 0 up to t = 1, a ramp of area 1 to t = 2, then 2 per second.
        assert!((s.integral(1.0) - 0.0).abs() < 1e-15);
        assert!((s.integral(1.5) - 0.25).abs() < 1e-15);
        assert!((s.integral(3.0) - 3.0).abs() < 1e-15);
        assert!((s.integral(5.0) - 7.0).abs() < 1e-15);
        assert_eq!(Series::constant(3.0).integral(2.0), 6.0);
    }

    #[test]
    fn a_rotating_body_turns_its_points_and_normals() {
        let m = Motion {
            wall: 0,
            velocity: [Series::constant(1.0), Series::constant(0.0)],
            angular_velocity: Some(Series::constant(std::f64::consts::FRAC_PI_2)),
            center: DVec2::ZERO,
        };
        let s = m.state(1.0);
        let (x, v) = s.place(DVec2::new(1.0, 0.0), m.center);
        assert!((x - DVec2::new(1.0, 1.0)).length() < 1e-15);
        // omega x r = (pi/2) (-1, 0) for r = (0, 1), plus the translation.
        assert!((v - DVec2::new(1.0 - std::f64::consts::FRAC_PI_2, 0.0)).length() < 1e-15);
        assert!((s.turn(DVec2::X) - DVec2::Y).length() < 1e-15);
    }
}
