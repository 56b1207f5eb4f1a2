//! Geometry to particles: wall particles at the fluid spacing with their normals, and the
//! fluid lattice with everything inside obstacles or on walls removed.

use crate::sph::boundary::WallCondition;
use crate::sph::domain::Domain;
use glam::DVec2;

/// A wall's shape, in SI coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Fluid on the left of `from -> to`. `closed_end`: whether the `to` end gets a particle
    /// (not where a periodic axis brings it back onto `from`).
    Segment {
        from: DVec2,
        to: DVec2,
        closed_end: bool,
    },
    /// Closed polygon. `solid`: the interior is an obstacle (normals point out of it);
    /// otherwise it is a container (normals point in).
    Polygon { points: Vec<DVec2>, solid: bool },
    /// A circular obstacle.
    Circle { center: DVec2, radius: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    pub shape: Shape,
    pub condition: WallCondition,
    pub velocity: DVec2,
    /// Where the wall came from, for messages (`domain.sides.top`, `walls[0]`).
    pub label: String,
}

impl Wall {
    /// Centre and radius, for a circle.
    pub fn circle(&self) -> Option<(DVec2, f64)> {
        match self.shape {
            Shape::Circle { center, radius } => Some((center, radius)),
            _ => None,
        }
    }

    /// End points, for a segment.
    pub fn segment(&self) -> Option<(DVec2, DVec2)> {
        match self.shape {
            Shape::Segment { from, to, .. } => Some((from, to)),
            _ => None,
        }
    }
}

/// Where the fluid starts (`[[fluid_regions]]`): a closed polygon (a rectangle is one of
/// four corners), its edges included.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidRegion {
    pub points: Vec<DVec2>,
    /// Where the region came from, for messages (`fluid_regions[0]`).
    pub label: String,
}

impl FluidRegion {
    /// The corners of the region's bounding box, where its points span one.
    pub fn bounds(&self) -> Option<(DVec2, DVec2)> {
        let first = *self.points.first()?;
        Some(
            self.points
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }

    /// The rectangle with corners `min` and `max`.
    pub fn rectangle(min: DVec2, max: DVec2, label: String) -> FluidRegion {
        FluidRegion {
            points: vec![min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)],
            label,
        }
    }

    /// Whether `p` lies inside or within `tol` of an edge: a lattice point on an edge
    /// belongs to the region, whichever way round the edge runs.
    pub fn contains(&self, p: DVec2, tol: f64) -> bool {
        let n = self.points.len();
        inside_polygon(p, &self.points)
            || (0..n).any(|i| segment_distance(p, self.points[i], self.points[(i + 1) % n]) <= tol)
    }

    /// Whether the two regions share area: some point lies inside both. The candidates are
    /// the corners, the centres and the points where edges meet, each probed a distance
    /// `probe` away along the four diagonals, so that regions which only touch along an
    /// edge or at a corner do not overlap.
    pub fn overlaps(&self, other: &FluidRegion, probe: f64) -> bool {
        let edges = |r: &FluidRegion| {
            let n = r.points.len();
            (0..n)
                .map(|i| (r.points[i], r.points[(i + 1) % n]))
                .collect::<Vec<_>>()
        };
        let mut candidates: Vec<DVec2> = self.points.iter().chain(&other.points).copied().collect();
        candidates.push(self.centre());
        candidates.push(other.centre());
        for (p, q) in edges(self) {
            for (r, s) in edges(other) {
                let (d, e) = (q - p, s - r);
                let denom = d.perp_dot(e);
                if denom == 0.0 {
                    continue;
                }
                let t = (r - p).perp_dot(e) / denom;
                let u = (r - p).perp_dot(d) / denom;
                if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
                    candidates.push(p + d * t);
                }
            }
        }
        let diagonals = [
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 1.0),
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
        ];
        candidates.iter().any(|&c| {
            diagonals.iter().any(|&o| {
                let p = c + o * probe;
                inside_polygon(p, &self.points) && inside_polygon(p, &other.points)
            })
        })
    }

    /// The mean of the corners.
    pub fn centre(&self) -> DVec2 {
        self.points.iter().sum::<DVec2>() / self.points.len() as f64
    }
}

/// Wall particles, struct of arrays.
#[derive(Clone, Debug, Default)]
pub struct WallParticles {
    pub position: Vec<DVec2>,
    pub normal: Vec<DVec2>,
    pub velocity: Vec<DVec2>,
    pub condition: Vec<WallCondition>,
    /// Where walls meet: particles merged from two or more walls, whose normal is the
    /// bisector (the wall-crossing guard prefers the faces' own normals).
    pub corner: Vec<bool>,
    /// The index of the wall that placed the particle; where walls meet, the first.
    pub body: Vec<usize>,
    /// The wall the particle stands for, m: half of each wall spacing either side of it
    /// along that side's normal, summed, so that a closed body's sum to zero (a uniform
    /// pressure pushes it nowhere). Kept as (along the particle's normal, along the
    /// normal turned a quarter counter-clockwise): where the two sides' spacings differ,
    /// a corner's sum leans off its bisector, and the two parts turn with the normal.
    pub surface: Vec<DVec2>,
}

impl WallParticles {
    pub fn len(&self) -> usize {
        self.position.len()
    }
    /// Only the particles whose flag in `keep` is set, in their order.
    pub fn retain(self, keep: &[bool]) -> WallParticles {
        fn kept<T>(v: Vec<T>, keep: &[bool]) -> Vec<T> {
            v.into_iter()
                .zip(keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| x)
                .collect()
        }
        WallParticles {
            position: kept(self.position, keep),
            normal: kept(self.normal, keep),
            velocity: kept(self.velocity, keep),
            condition: kept(self.condition, keep),
            corner: kept(self.corner, keep),
            body: kept(self.body, keep),
            surface: kept(self.surface, keep),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
    fn push(&mut self, p: DVec2, n: DVec2, v: DVec2, c: WallCondition, body: usize) {
        self.position.push(p);
        self.normal.push(n);
        self.velocity.push(v);
        self.condition.push(c);
        self.corner.push(false);
        self.body.push(body);
        self.surface.push(DVec2::ZERO);
    }
}

fn left_normal(d: DVec2) -> DVec2 {
    DVec2::new(-d.y, d.x).normalize()
}

/// Where two walls share a particle, the stricter condition holds.
fn stricter(a: WallCondition, b: WallCondition) -> WallCondition {
    use WallCondition::*;
    match (a, b) {
        (NoSlip, _) | (_, NoSlip) => NoSlip,
        (FreeSlip, _) | (_, FreeSlip) => FreeSlip,
        _ => ZeroGradient,
    }
}

fn signed_area(points: &[DVec2]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| points[i].perp_dot(points[(i + 1) % n]))
        .sum::<f64>()
        * 0.5
}

/// Places particles on every wall at spacing close to `dx` (each edge divided evenly).
/// Particles that coincide (shared corners) are merged: their normals are summed and
/// normalised (the bisector), their velocities averaged, the stricter condition kept.
/// A polygon edge that lies along a straight wall (a block standing on the floor) is
/// buried: it gets no particles, and the wall's particles strictly inside it are dropped,
/// so that only the faces the fluid sees carry particles and the feet are corners.
pub fn wall_particles(walls: &[Wall], dx: f64, domain: &Domain) -> WallParticles {
    let tol = 1e-6 * dx;
    let segments: Vec<(DVec2, DVec2)> = walls.iter().filter_map(Wall::segment).collect();
    let along_a_wall = |a: DVec2, b: DVec2| {
        segments
            .iter()
            .any(|&(f, t)| segment_distance(a, f, t) < tol && segment_distance(b, f, t) < tol)
    };
    let mut buried: Vec<(DVec2, DVec2)> = Vec::new();
    let mut out = WallParticles::default();
    let mut weight: Vec<f64> = Vec::new();
    let mut surface: Vec<DVec2> = Vec::new();
    // `length`: the wall length the particle stands for on this wall.
    let mut add = |out: &mut WallParticles,
                   (body, length): (usize, f64),
                   p: DVec2,
                   n: DVec2,
                   v: DVec2,
                   c: WallCondition| {
        let p = domain.wrap(p);
        if let Some(k) = out
            .position
            .iter()
            .position(|q| domain.min_image(*q - p).length() < tol)
        {
            surface[k] += length * n;
            out.normal[k] += n;
            out.velocity[k] = (out.velocity[k] * weight[k] + v) / (weight[k] + 1.0);
            out.condition[k] = stricter(out.condition[k], c);
            out.corner[k] = true;
            weight[k] += 1.0;
        } else {
            out.push(p, n, v, c, body);
            weight.push(1.0);
            surface.push(length * n);
        }
    };
    for (index, wall) in walls.iter().enumerate() {
        let (v, c) = (wall.velocity, wall.condition);
        match &wall.shape {
            Shape::Segment {
                from,
                to,
                closed_end,
            } => {
                let d = *to - *from;
                let n = left_normal(d);
                let k = (d.length() / dx).round().max(1.0) as usize;
                let last = if *closed_end { k } else { k - 1 };
                let ds = d.length() / k as f64;
                for i in 0..=last {
                    // A closed end stands for half a spacing; an open one meets the
                    // segment's start again across the periodic axis.
                    let length = if *closed_end && (i == 0 || i == k) {
                        0.5 * ds
                    } else {
                        ds
                    };
                    let at = *from + d * (i as f64 / k as f64);
                    add(&mut out, (index, length), at, n, v, c);
                }
            }
            Shape::Polygon { points, solid } => {
                // Counter-clockwise polygons have their interior on the left of each edge.
                let ccw = signed_area(points) > 0.0;
                let into_fluid = if *solid == ccw { -1.0 } else { 1.0 };
                let m = points.len();
                for e in 0..m {
                    let (a, b) = (points[e], points[(e + 1) % m]);
                    if along_a_wall(a, b) {
                        buried.push((a, b));
                        continue;
                    }
                    let d = b - a;
                    let n = left_normal(d) * into_fluid;
                    let k = (d.length() / dx).round().max(1.0) as usize;
                    let ds = d.length() / k as f64;
                    for i in 0..=k {
                        let length = if i == 0 || i == k { 0.5 * ds } else { ds };
                        let at = a + d * (i as f64 / k as f64);
                        add(&mut out, (index, length), at, n, v, c);
                    }
                }
            }
            Shape::Circle { center, radius } => {
                let k = ((std::f64::consts::TAU * radius / dx).round() as usize).max(8);
                for i in 0..k {
                    let a = std::f64::consts::TAU * i as f64 / k as f64;
                    let n = DVec2::new(a.cos(), a.sin());
                    let length = std::f64::consts::TAU * radius / k as f64;
                    add(&mut out, (index, length), *center + n * *radius, n, v, c);
                }
            }
        }
    }
    let keep: Vec<bool> = out
        .position
        .iter()
        .map(|&p| {
            !buried.iter().any(|&(a, b)| {
                segment_distance(p, a, b) < tol && (p - a).length() > tol && (p - b).length() > tol
            })
        })
        .collect();
    let mut kept = WallParticles::default();
    for (k, _) in keep.iter().enumerate().filter(|(_, k)| **k) {
        let n = out.normal[k].normalize();
        kept.push(
            out.position[k],
            n,
            out.velocity[k],
            out.condition[k],
            out.body[k],
        );
        if let Some(a) = kept.surface.last_mut() {
            *a = DVec2::new(surface[k].dot(n), surface[k].dot(n.perp()));
        }
        if let Some(c) = kept.corner.last_mut() {
            *c = out.corner[k];
        }
    }
    kept
}

/// The least distance between two walls' lines, m, `b`'s images across the periodic axes
/// included: 0 where they touch or cross.
pub fn clearance(a: &Shape, b: &Shape, domain: &Domain) -> f64 {
    let size = domain.size();
    let shifts = |axis: usize| if domain.periodic[axis] { -1..=1 } else { 0..=0 };
    let (a, b) = (pieces(a), pieces(b));
    let mut least = f64::INFINITY;
    for i in shifts(0) {
        for j in shifts(1) {
            let offset = DVec2::new(i as f64 * size.x, j as f64 * size.y);
            for &pa in &a {
                for &pb in &b {
                    least = least.min(piece_distance(pa, pb.shifted(offset)));
                }
            }
        }
    }
    least
}

/// A wall's line as straight pieces and circles.
#[derive(Clone, Copy)]
enum Piece {
    Line(DVec2, DVec2),
    Circle(DVec2, f64),
}

impl Piece {
    fn shifted(self, d: DVec2) -> Piece {
        match self {
            Piece::Line(p, q) => Piece::Line(p + d, q + d),
            Piece::Circle(c, r) => Piece::Circle(c + d, r),
        }
    }
}

fn pieces(shape: &Shape) -> Vec<Piece> {
    match shape {
        Shape::Segment { from, to, .. } => vec![Piece::Line(*from, *to)],
        Shape::Polygon { points, .. } => (0..points.len())
            .map(|i| Piece::Line(points[i], points[(i + 1) % points.len()]))
            .collect(),
        Shape::Circle { center, radius } => vec![Piece::Circle(*center, *radius)],
    }
}

fn piece_distance(a: Piece, b: Piece) -> f64 {
    // How far a circle of radius r about c lies from the points at distances
    // [near, far] from c: 0 where the circle passes between them.
    let off_circle = |r: f64, near: f64, far: f64| (near - r).max(r - far).max(0.0);
    match (a, b) {
        (Piece::Line(p, q), Piece::Line(u, v)) => {
            let side = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
            let crossing =
                side(p, q, u) * side(p, q, v) < 0.0 && side(u, v, p) * side(u, v, q) < 0.0;
            if crossing {
                0.0
            } else {
                segment_distance(p, u, v)
                    .min(segment_distance(q, u, v))
                    .min(segment_distance(u, p, q))
                    .min(segment_distance(v, p, q))
            }
        }
        (Piece::Line(p, q), Piece::Circle(c, r)) | (Piece::Circle(c, r), Piece::Line(p, q)) => {
            let far = (p - c).length().max((q - c).length());
            off_circle(r, segment_distance(c, p, q), far)
        }
        (Piece::Circle(c1, r1), Piece::Circle(c2, r2)) => {
            let d = (c1 - c2).length();
            (d - r1 - r2).max((r1 - r2).abs() - d).max(0.0)
        }
    }
}

fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    (p - (a + d * t)).length()
}

/// Whether `p` is inside the closed polygon (even-odd rule; a point on an edge may fall
/// either way).
pub fn inside_polygon(p: DVec2, points: &[DVec2]) -> bool {
    let mut inside = false;
    let n = points.len();
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    inside
}

/// Whether a point is fluid: inside the box, outside every obstacle, inside every
/// container polygon, and at least half a spacing from every wall.
pub fn is_fluid(p: DVec2, walls: &[Wall], dx: f64) -> bool {
    let clearance = 0.5 * dx * (1.0 - 1e-9);
    walls.iter().all(|w| match &w.shape {
        Shape::Segment { from, to, .. } => segment_distance(p, *from, *to) >= clearance,
        Shape::Polygon { points, solid } => {
            let n = points.len();
            let near =
                (0..n).any(|i| segment_distance(p, points[i], points[(i + 1) % n]) < clearance);
            !near && inside_polygon(p, points) != *solid
        }
        Shape::Circle { center, radius } => (p - *center).length() >= radius + clearance,
    })
}

/// The fluid particles: the lattice min + (i, j) dx inside the box (along a periodic axis
/// the last column is the first one again, so it is left out), kept where [`is_fluid`] says
/// so, and around every circle `rings` rings at radii R + k dx (k = 1..=rings) with about
/// dx between neighbours, in place of the lattice points within R + (rings + 1/2) dx. A
/// lattice cut by a circle leaves particles between 0.5 and 1.5 dx from the wall, where
/// the kernel over-fills (sum V W up to 1.3 with the ghosts); rings that follow the wall
/// keep it within a few per cent, as on a flat wall.
pub fn fluid_particles(domain: &Domain, walls: &[Wall], dx: f64, rings: usize) -> Vec<DVec2> {
    fluid_particles_in(domain, walls, &[], dx, rings)
}

/// Per wall particle, whether a chain of pairs closer than `support` (fluid to wall, wall
/// to wall) joins it to a fluid particle. Walls no chain reaches share no pair with the
/// fluid, directly or through other walls: nothing they hold reaches the fluid.
pub fn walls_reached(fluid: &[DVec2], walls: &[DVec2], support: f64, domain: &Domain) -> Vec<bool> {
    let size = domain.size();
    let cells = [0, 1].map(|a| ((size[a] / support).floor() as i64).max(1));
    let cell_of = |p: DVec2| {
        [0, 1].map(|a| {
            (((p[a] - domain.min[a]) / size[a] * cells[a] as f64).floor() as i64)
                .clamp(0, cells[a] - 1)
        })
    };
    let mut grid: std::collections::HashMap<[i64; 2], Vec<usize>> = Default::default();
    for (k, &w) in walls.iter().enumerate() {
        grid.entry(cell_of(w)).or_default().push(k);
    }
    let mut reached = vec![false; walls.len()];
    let mut queue = Vec::new();
    let reach = |p: DVec2, reached: &mut [bool], queue: &mut Vec<usize>| {
        let c = cell_of(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let mut key = [c[0] + dx, c[1] + dy];
                for a in 0..2 {
                    if domain.periodic[a] {
                        key[a] = key[a].rem_euclid(cells[a]);
                    }
                }
                for &k in grid.get(&key).into_iter().flatten() {
                    if !reached[k] && domain.min_image(p - walls[k]).length() < support {
                        reached[k] = true;
                        queue.push(k);
                    }
                }
            }
        }
    };
    for &p in fluid {
        reach(p, &mut reached, &mut queue);
    }
    while let Some(k) = queue.pop() {
        reach(walls[k], &mut reached, &mut queue);
    }
    reached
}

/// [`fluid_particles`] kept to the fluid regions, where there are any (a point on a
/// region's edge is in it).
pub fn fluid_particles_in(
    domain: &Domain,
    walls: &[Wall],
    regions: &[FluidRegion],
    dx: f64,
    rings: usize,
) -> Vec<DVec2> {
    let in_regions =
        |p: DVec2| regions.is_empty() || regions.iter().any(|r| r.contains(p, REGION_EDGE * dx));
    let size = domain.size();
    let count = |axis: usize| {
        let n = (size[axis] / dx * (1.0 + 1e-9)).floor() as usize;
        if domain.periodic[axis] { n } else { n + 1 }
    };
    let circles: Vec<(DVec2, f64)> = walls.iter().filter_map(Wall::circle).collect();
    let ring_zone = (rings as f64 + 0.5) * dx;
    let in_ring_zone = |p: DVec2| {
        circles
            .iter()
            .any(|(c, r)| domain.min_image(p - *c).length() < r + ring_zone)
    };
    let (nx, ny) = (count(0), count(1));
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let p = domain.min + DVec2::new(i as f64, j as f64) * dx;
            if is_fluid(p, walls, dx) && !in_ring_zone(p) && in_regions(p) {
                out.push(p);
            }
        }
    }
    for (c, r) in &circles {
        for k in 1..=rings {
            let radius = r + k as f64 * dx;
            let n = (std::f64::consts::TAU * radius / dx).round() as usize;
            for a in 0..n {
                // Alternate rings are turned by half a spacing, so that neighbouring rings
                // interleave rather than line up.
                let angle = std::f64::consts::TAU * (a as f64 + 0.5 * (k % 2) as f64) / n as f64;
                let p = domain.wrap(*c + DVec2::new(angle.cos(), angle.sin()) * radius);
                if is_fluid(p, walls, dx) && in_regions(p) {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// How near a region's edge, in spacings, a lattice point still counts as on it: round-off
/// of the lattice's positions, far below any spacing.
pub const REGION_EDGE: f64 = 1e-6;

/// How far from a corner or a crossing of edges, in spacings, the overlap test probes.
pub const REGION_PROBE: f64 = 1e-3;

/// The mass of each fluid particle: the box's lattice carries rho dx^2 per point, less the
/// obstacles' true area, shared evenly over the fluid particles that are left (the seed's
/// redistribution, §4). A circle's wall particles own the band R..R + dx / 2, as a flat
/// wall's own half a spacing, so the area taken away is pi (R + dx / 2)^2. Without circles
/// this is rho dx^2.
pub fn fluid_mass(domain: &Domain, walls: &[Wall], dx: f64, density: f64, fluid: usize) -> f64 {
    let circles: Vec<f64> = walls
        .iter()
        .filter_map(|w| match w.shape {
            Shape::Circle { radius, .. } => Some(radius),
            _ => None,
        })
        .collect();
    if circles.is_empty() || fluid == 0 {
        return density * dx * dx;
    }
    let others: Vec<Wall> = walls
        .iter()
        .filter(|w| !matches!(w.shape, Shape::Circle { .. }))
        .cloned()
        .collect();
    let lattice = fluid_particles(domain, &others, dx, 0).len() as f64;
    let taken: f64 = circles
        .iter()
        .map(|r| std::f64::consts::PI * (r + 0.5 * dx).powi(2))
        .sum();
    density * (lattice * dx * dx - taken) / fluid as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walls_are_reached_across_a_periodic_axis_and_through_other_walls() {
        let periodic = Domain {
            min: DVec2::ZERO,
            max: DVec2::ONE,
            periodic: [true, false],
        };
        let fluid = [DVec2::new(0.95, 0.5)];
        // 0.07 from the fluid across the wrap; 0.08 from the first; far from both.
        let walls = [
            DVec2::new(0.02, 0.5),
            DVec2::new(0.02, 0.58),
            DVec2::new(0.5, 0.5),
        ];
        assert_eq!(
            walls_reached(&fluid, &walls, 0.1, &periodic),
            [true, true, false]
        );
        let closed = Domain {
            periodic: [false, false],
            ..periodic
        };
        assert_eq!(
            walls_reached(&fluid, &walls, 0.1, &closed),
            [false, false, false]
        );
    }

    fn square() -> (Domain, Vec<Wall>) {
        let d = Domain {
            min: DVec2::ZERO,
            max: DVec2::ONE,
            periodic: [false; 2],
        };
        let c = [DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
        let walls = (0..4)
            .map(|k| Wall {
                shape: Shape::Segment {
                    from: c[k],
                    to: c[(k + 1) % 4],
                    closed_end: true,
                },
                condition: WallCondition::NoSlip,
                velocity: if k == 2 { DVec2::X } else { DVec2::ZERO },
                label: format!("side {k}"),
            })
            .collect::<Vec<_>>();
        (d, walls)
    }

    #[test]
    fn a_box_has_shared_corners_with_bisector_normals() {
        let (d, walls) = square();
        let w = wall_particles(&walls, 0.1, &d);
        assert_eq!(w.len(), 40);
        let k = w.position.iter().position(|p| p.length() < 1e-12).unwrap();
        assert!((w.normal[k] - DVec2::ONE.normalize()).length() < 1e-12);
        let top = w
            .position
            .iter()
            .position(|p| (*p - DVec2::ONE).length() < 1e-12)
            .unwrap();
        assert!((w.velocity[top].x - 0.5).abs() < 1e-12);
        let fluid = fluid_particles(&d, &walls, 0.1, 3);
        assert_eq!(fluid.len(), 81);
    }

    #[test]
    fn a_block_on_the_floor_buries_its_bottom_edge() {
        let (d, mut walls) = square();
        let block = [[0.3, 0.0], [0.7, 0.0], [0.7, 0.4], [0.3, 0.4]];
        walls.push(Wall {
            shape: Shape::Polygon {
                points: block.iter().map(|p| DVec2::from(*p)).collect(),
                solid: true,
            },
            condition: WallCondition::NoSlip,
            velocity: DVec2::ZERO,
            label: "block".into(),
        });
        let w = wall_particles(&walls, 0.1, &d);
        assert!(w.normal.iter().all(|n| n.is_finite()));
        // The floor under the block is gone (3 particles); its three faces add 4 + 4 + 3.
        assert!(
            w.position
                .iter()
                .all(|p| !(p.y.abs() < 1e-12 && p.x > 0.31 && p.x < 0.69))
        );
        assert_eq!(w.len(), 40 - 3 + 11);
        for (x, n) in [(0.3, DVec2::new(-1.0, 1.0)), (0.7, DVec2::new(1.0, 1.0))] {
            let k = w
                .position
                .iter()
                .position(|p| (*p - DVec2::new(x, 0.0)).length() < 1e-12)
                .unwrap();
            assert!(w.corner[k]);
            assert!(
                (w.normal[k] - n.normalize()).length() < 1e-12,
                "{}",
                w.normal[k]
            );
        }
    }

    #[test]
    fn obstacles_remove_the_fluid_inside_them() {
        let (d, mut walls) = square();
        walls.push(Wall {
            shape: Shape::Circle {
                center: DVec2::splat(0.5),
                radius: 0.2,
            },
            condition: WallCondition::NoSlip,
            velocity: DVec2::ZERO,
            label: "c".into(),
        });
        let fluid = fluid_particles(&d, &walls, 0.05, 3);
        assert!(
            fluid
                .iter()
                .all(|p| (*p - DVec2::splat(0.5)).length() >= 0.225 - 1e-9)
        );
        let w = wall_particles(&walls[4..], 0.05, &d);
        assert_eq!(w.len(), 25);
        assert!(
            w.position
                .iter()
                .zip(&w.normal)
                .all(|(p, n)| (*p - DVec2::splat(0.5)).normalize().dot(*n) > 0.999)
        );
    }

    #[test]
    fn tilted_polygons_and_segments_get_normals_into_the_fluid() {
        let (d, mut walls) = square();
        // A square obstacle turned by 30 degrees, given clockwise, and a tilted baffle.
        let c = DVec2::splat(0.5);
        let (sin, cos) = 30f64.to_radians().sin_cos();
        let corner = |x: f64, y: f64| c + DVec2::new(cos * x - sin * y, sin * x + cos * y);
        let points = vec![
            corner(-0.1, -0.1),
            corner(-0.1, 0.1),
            corner(0.1, 0.1),
            corner(0.1, -0.1),
        ];
        walls.push(Wall {
            shape: Shape::Polygon {
                points: points.clone(),
                solid: true,
            },
            condition: WallCondition::FreeSlip,
            velocity: DVec2::ZERO,
            label: "p".into(),
        });
        let obstacle = wall_particles(&walls[4..], 0.02, &d);
        for (p, n) in obstacle.position.iter().zip(&obstacle.normal) {
            assert!(
                (*p - c).dot(*n) > 0.0,
                "normal at {p} points into the obstacle"
            );
        }
        let fluid = fluid_particles(&d, &walls, 0.02, 3);
        assert!(fluid.iter().all(|p| !inside_polygon(*p, &points)));
        assert!(
            fluid
                .iter()
                .all(|p| points.iter().enumerate().all(|(k, a)| segment_distance(
                    *p,
                    *a,
                    points[(k + 1) % 4]
                ) >= 0.01 - 1e-9))
        );
        let baffle = Wall {
            shape: Shape::Segment {
                from: DVec2::new(0.2, 0.2),
                to: DVec2::new(0.4, 0.3),
                closed_end: true,
            },
            condition: WallCondition::NoSlip,
            velocity: DVec2::ZERO,
            label: "s".into(),
        };
        let w = wall_particles(&[baffle], 0.02, &d);
        let left = DVec2::new(-0.1, 0.2).normalize();
        assert!(
            w.normal.iter().all(|n| (*n - left).length() < 1e-12),
            "fluid on the left of from -> to"
        );
    }

    #[test]
    fn clearance_is_the_gap_between_lines_and_zero_where_they_meet() {
        let circle = |x: f64, r: f64| Shape::Circle {
            center: DVec2::new(x, 0.0),
            radius: r,
        };
        let segment = |a: [f64; 2], b: [f64; 2]| Shape::Segment {
            from: DVec2::from(a),
            to: DVec2::from(b),
            closed_end: true,
        };
        let box_ = |periodic: bool| Domain {
            min: DVec2::splat(-10.0),
            max: DVec2::splat(10.0),
            periodic: [periodic, false],
        };
        let gap = |a: &Shape, b: &Shape| clearance(a, b, &box_(false));
        // A ring about a cylinder, two cylinders apart, two that cross.
        assert!((gap(&circle(0.0, 1.0), &circle(0.1, 3.0)) - 1.9).abs() < 1e-12);
        assert!((gap(&circle(0.0, 1.0), &circle(5.0, 1.5)) - 2.5).abs() < 1e-12);
        assert_eq!(gap(&circle(0.0, 1.0), &circle(1.5, 1.0)), 0.0);
        // A segment beside a circle, one inside it, one through it.
        assert!((gap(&circle(0.0, 1.0), &segment([2.0, -1.0], [2.0, 1.0])) - 1.0).abs() < 1e-12);
        assert!((gap(&circle(0.0, 1.0), &segment([0.0, 0.0], [0.5, 0.0])) - 0.5).abs() < 1e-12);
        assert_eq!(
            gap(&circle(0.0, 1.0), &segment([0.0, 0.0], [2.0, 0.0])),
            0.0
        );
        // Two crossing segments, and two apart.
        assert_eq!(
            gap(
                &segment([-1.0, 0.0], [1.0, 0.0]),
                &segment([0.0, -1.0], [0.0, 1.0])
            ),
            0.0
        );
        assert!(
            (gap(
                &segment([-1.0, 0.0], [1.0, 0.0]),
                &segment([0.0, 0.5], [0.0, 1.0])
            ) - 0.5)
                .abs()
                < 1e-12
        );
        // Across a periodic axis the image is the nearer one: 0.2 through the seam.
        let (a, b) = (circle(-9.5, 0.4), circle(9.5, 0.4));
        assert!((gap(&a, &b) - 18.2).abs() < 1e-12);
        assert!((clearance(&a, &b, &box_(true)) - 0.2).abs() < 1e-12);
    }
}
