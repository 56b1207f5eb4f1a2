//! ParaView output: one XML PolyData file (.vtp) per output step, points as vertices, and
//! a .pvd collection that lists them with their times. ASCII, so that the files are easy
//! to diff and to read back in tests.

use super::write_atomic;
use crate::particles::Particles;
use std::fmt::Write as _;
use std::path::Path;

/// Writes the particles at one output step.
pub fn write_vtp(path: &Path, p: &Particles, time: f64) -> std::io::Result<()> {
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
    write_atomic(path, s.as_bytes())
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
