//! ParaView output: one XML PolyData file (.vtp) per output step, points as vertices, and
//! a .pvd collection that lists them with their times.
//!
//! Both formats hold the same arrays with the same VTK types: the time as field data
//! `TimeValue` (Float64), the points (Float64 x 3, z = 0), point data `velocity` (Float64 x
//! 3, z = 0), `pressure` (Float64), under WCSPH `density` (Float64, kg/m^3), and `wall`
//! (UInt8, 1 on a wall particle), and one vertex
//! per point (Int64 `connectivity` and `offsets`). They differ in the encoding
//! (`output.vtk_format`):
//!
//! - `binary` (the default): `format="appended"` arrays, raw little-endian bytes after the
//!   XML in `<AppendedData encoding="raw">`, each behind a UInt64 byte count
//!   (`header_type="UInt64"`). Float64 keeps every value exact, so a frame read back is the
//!   run's state bit for bit: 73 bytes a particle (points 24, velocity 24, pressure 8,
//!   wall 1, connectivity 8, offsets 8; density 8 more) plus 1.2 kB of XML and headers.
//! - `ascii`: the values as decimal text inside the XML, `%.9e` (ten significant digits),
//!   one value or point per line: easy to diff and to read by eye, about 93 bytes a
//!   particle at 10^4 particles (a number takes 13 to 16 characters, the vertex indices
//!   grow with the count).
//!
//! The pvd collection is text either way.

use super::write_atomic;
use crate::particles::Particles;
use crate::scene::case::VtkFormat;
use std::fmt::Write as _;
use std::path::Path;

/// Writes the particles at one output step in `format`, their density with them where
/// `density` (a scheme whose density varies).
pub fn write_vtp(
    path: &Path,
    p: &Particles,
    time: f64,
    format: VtkFormat,
    density: bool,
) -> std::io::Result<()> {
    match format {
        VtkFormat::Binary => write_atomic(path, &binary(p, time, density)),
        VtkFormat::Ascii => write_atomic(path, ascii(p, time, density).as_bytes()),
    }
}

/// The appended data block: each array is a UInt64 byte count, then its bytes.
struct Appended(Vec<u8>);

impl Appended {
    /// Starts an array of `count` values of `size` bytes; returns its offset, counted from
    /// the byte after the `_` marker, for the array's `offset` attribute.
    fn array(&mut self, count: usize, size: usize) -> usize {
        let offset = self.0.len();
        self.0
            .extend_from_slice(&((count * size) as u64).to_le_bytes());
        offset
    }

    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    fn i64(&mut self, v: i64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

/// The frame with its arrays appended as raw bytes.
fn binary(p: &Particles, time: f64, density: bool) -> Vec<u8> {
    let n = p.len();
    let mut a = Appended(Vec::with_capacity(n * 73 + 64));
    let time_at = a.array(1, 8);
    a.f64(time);
    let points_at = a.array(3 * n, 8);
    for x in &p.position {
        a.f64(x.x);
        a.f64(x.y);
        a.f64(0.0);
    }
    let velocity_at = a.array(3 * n, 8);
    for v in &p.velocity {
        a.f64(v.x);
        a.f64(v.y);
        a.f64(0.0);
    }
    let pressure_at = a.array(n, 8);
    for &v in &p.pressure {
        a.f64(v);
    }
    let density_at = density.then(|| {
        let at = a.array(n, 8);
        for &v in &p.density {
            a.f64(v);
        }
        at
    });
    let wall_at = a.array(n, 1);
    a.0.extend((0..n).map(|i| u8::from(!p.is_fluid(i))));
    let connectivity_at = a.array(n, 8);
    for i in 0..n {
        a.i64(i as i64);
    }
    let offsets_at = a.array(n, 8);
    for i in 1..=n {
        a.i64(i as i64);
    }

    let array = |ty: &str, name: &str, components: usize, offset: usize| {
        let name = if name.is_empty() {
            String::new()
        } else {
            format!(" Name=\"{name}\"")
        };
        format!(
            "<DataArray type=\"{ty}\"{name} NumberOfComponents=\"{components}\" format=\"appended\" offset=\"{offset}\"/>\n"
        )
    };
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
    );
    let _ = writeln!(
        s,
        "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"appended\" offset=\"{time_at}\"/></FieldData>"
    );
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s.push_str("<Points>\n");
    s.push_str(&array("Float64", "", 3, points_at));
    s.push_str("</Points>\n<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    s.push_str(&array("Float64", "velocity", 3, velocity_at));
    s.push_str(&array("Float64", "pressure", 1, pressure_at));
    if let Some(at) = density_at {
        s.push_str(&array("Float64", "density", 1, at));
    }
    s.push_str(&array("UInt8", "wall", 1, wall_at));
    s.push_str("</PointData>\n<Verts>\n");
    s.push_str(&array("Int64", "connectivity", 1, connectivity_at));
    s.push_str(&array("Int64", "offsets", 1, offsets_at));
    s.push_str("</Verts>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_");
    let mut bytes = s.into_bytes();
    bytes.extend_from_slice(&a.0);
    bytes.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    bytes
}

/// The frame as text: every value in the XML, as `%.9e`.
fn ascii(p: &Particles, time: f64, density: bool) -> String {
    let n = p.len();
    let mut s = String::with_capacity(n * 120);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n<PolyData>\n");
    let _ = writeln!(
        s,
        "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time:.9e}</DataArray></FieldData>"
    );
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s.push_str("<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for x in &p.position {
        let _ = writeln!(s, "{:.9e} {:.9e} 0", x.x, x.y);
    }
    s.push_str("</DataArray></Points>\n<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    s.push_str("<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for v in &p.velocity {
        let _ = writeln!(s, "{:.9e} {:.9e} 0", v.x, v.y);
    }
    s.push_str("</DataArray>\n<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n");
    for v in &p.pressure {
        let _ = writeln!(s, "{v:.9e}");
    }
    if density {
        s.push_str(
            "</DataArray>\n<DataArray type=\"Float64\" Name=\"density\" format=\"ascii\">\n",
        );
        for v in &p.density {
            let _ = writeln!(s, "{v:.9e}");
        }
    }
    s.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"wall\" format=\"ascii\">\n");
    for i in 0..n {
        s.push_str(if p.is_fluid(i) { "0\n" } else { "1\n" });
    }
    s.push_str("</DataArray>\n</PointData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = writeln!(s, "{i}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 1..=n {
        let _ = writeln!(s, "{i}");
    }
    s.push_str("</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    s
}

/// Writes the .pvd collection of `(time, file name)` entries (names relative to it).
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> std::io::Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:.9e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    write_atomic(path, s.as_bytes())
}
