//! checkpoint.bin: everything a run needs to go on (`tangent run --resume DIR`): the
//! resolved case, the solver's state and the driver's.
//!
//! Layout: the line `tangent checkpoint 2`, the JSON header's length (u64, little endian),
//! the header, then for every particle in the host's order position, velocity (f64 x, y),
//! pressure and density (f64), and last an FNV-1a hash of all bytes before it (`tangent
//! checkpoint 1` files, without the density, are read as at rho0). f64 values are
//! stored as their bits, so a CPU run resumed from a checkpoint reproduces the
//! uninterrupted run bit for bit. The file is written to a temporary name and renamed into
//! place ([`super::write_atomic`]): a killed run leaves the previous checkpoint whole.

use super::write_atomic;
use crate::particles::Particles;
pub use crate::state::SolverState;
use glam::DVec2;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const FILE_NAME: &str = "checkpoint.bin";
const MAGIC: &[u8] = b"tangent checkpoint 2\n";
/// f64 values per particle: position, velocity, pressure, density.
const VALUES: usize = 6;
/// The layout without the density (read, never written): its runs resume at rho0.
const MAGIC_1: &[u8] = b"tangent checkpoint 1\n";
const VALUES_1: usize = 5;

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Header<R> {
    /// The case as resolved (overrides applied), TOML.
    case: String,
    /// Where the case was read from, for messages.
    case_file: String,
    time: f64,
    steps: u64,
    drive_integral: Option<f64>,
    particles: usize,
    n_fluid: usize,
    run: R,
}

/// A checkpoint as read back, with the driver's state `R` (opaque to this module).
#[derive(Clone, Debug)]
pub struct Checkpoint<R> {
    pub case: String,
    pub case_file: String,
    pub time: f64,
    pub steps: u64,
    pub drive_integral: Option<f64>,
    pub n_fluid: usize,
    pub position: Vec<DVec2>,
    pub velocity: Vec<DVec2>,
    pub pressure: Vec<f64>,
    /// Empty in a checkpoint of the layout without it: the state keeps rho0.
    pub density: Vec<f64>,
    pub run: R,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a tangent checkpoint, or a damaged one: {why}")]
    Damaged { path: String, why: String },
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

/// Writes `dir/checkpoint.bin` atomically, with the driver's state `run`.
pub fn write<R: Serialize>(
    dir: &Path,
    case: &crate::scene::case::CaseFile,
    case_file: &str,
    state: &SolverState,
    run: &R,
) -> std::io::Result<()> {
    let p = &state.particles;
    let header = Header {
        case: toml::to_string(case).map_err(std::io::Error::other)?,
        case_file: case_file.to_string(),
        time: state.time,
        steps: state.steps,
        drive_integral: state.drive_integral,
        particles: p.len(),
        n_fluid: p.n_fluid,
        run,
    };
    let json = serde_json::to_vec(&header).map_err(std::io::Error::other)?;
    let mut bytes = Vec::with_capacity(MAGIC.len() + 16 + json.len() + 8 * VALUES * p.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&(json.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&json);
    for i in 0..p.len() {
        for x in [
            p.position[i].x,
            p.position[i].y,
            p.velocity[i].x,
            p.velocity[i].y,
            p.pressure[i],
            p.density[i],
        ] {
            bytes.extend_from_slice(&x.to_bits().to_le_bytes());
        }
    }
    let hash = fnv1a(&bytes);
    bytes.extend_from_slice(&hash.to_le_bytes());
    write_atomic(&dir.join(FILE_NAME), &bytes)
}

/// Reads `dir/checkpoint.bin`.
pub fn read<R: DeserializeOwned>(dir: &Path) -> Result<Checkpoint<R>, CheckpointError> {
    let path = dir.join(FILE_NAME);
    let name = path.display().to_string();
    let bytes = std::fs::read(&path).map_err(|source| CheckpointError::Io {
        path: name.clone(),
        source,
    })?;
    let damaged = |why: &str| CheckpointError::Damaged {
        path: name.clone(),
        why: why.to_string(),
    };
    let values = if bytes.starts_with(MAGIC) {
        VALUES
    } else if bytes.starts_with(MAGIC_1) {
        VALUES_1
    } else {
        return Err(damaged("it does not start with `tangent checkpoint 2`"));
    };
    if bytes.len() < MAGIC.len() + 16 {
        return Err(damaged("it is shorter than its header"));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body).to_le_bytes() != tail {
        return Err(damaged(
            "its hash does not match its contents (a truncated file?)",
        ));
    }
    let u64_at = |k: usize| u64::from_le_bytes(body[k..k + 8].try_into().expect("8 bytes"));
    let json_len = u64_at(MAGIC.len()) as usize;
    let start = MAGIC.len() + 8;
    let json = body
        .get(start..start + json_len)
        .ok_or_else(|| damaged("its header runs past its end"))?;
    let h: Header<R> =
        serde_json::from_slice(json).map_err(|e| damaged(&format!("its header: {e}")))?;
    let data = &body[start + json_len..];
    if data.len() != 8 * values * h.particles {
        return Err(damaged(&format!(
            "it holds {} bytes of particle data, {} particles need {}",
            data.len(),
            h.particles,
            8 * values * h.particles
        )));
    }
    let f = |k: usize| f64::from_bits(u64_at(start + json_len + 8 * k));
    let mut c = Checkpoint {
        case: h.case,
        case_file: h.case_file,
        time: h.time,
        steps: h.steps,
        drive_integral: h.drive_integral,
        n_fluid: h.n_fluid,
        position: Vec::with_capacity(h.particles),
        velocity: Vec::with_capacity(h.particles),
        pressure: Vec::with_capacity(h.particles),
        density: Vec::with_capacity(h.particles),
        run: h.run,
    };
    for i in 0..h.particles {
        let k = values * i;
        c.position.push(DVec2::new(f(k), f(k + 1)));
        c.velocity.push(DVec2::new(f(k + 2), f(k + 3)));
        c.pressure.push(f(k + 4));
        if values == VALUES {
            c.density.push(f(k + 5));
        }
    }
    Ok(c)
}

impl<R> Checkpoint<R> {
    /// The solver state for `scene`, whose particles must be laid out as the checkpoint's
    /// (the same case at the same resolution).
    pub fn solver_state(&self, scene: &crate::Scene) -> Result<SolverState, String> {
        let mut p = Particles::for_scene(scene);
        if p.len() != self.position.len() || p.n_fluid != self.n_fluid {
            return Err(format!(
                "the case lays out {} particles ({} fluid), the checkpoint holds {} ({} fluid): resume with the case it was written for",
                p.len(),
                p.n_fluid,
                self.position.len(),
                self.n_fluid
            ));
        }
        p.position.clone_from(&self.position);
        p.velocity.clone_from(&self.velocity);
        p.pressure.clone_from(&self.pressure);
        if !self.density.is_empty() {
            p.density.clone_from(&self.density);
        }
        Ok(SolverState {
            particles: p,
            time: self.time,
            steps: self.steps,
            drive_integral: self.drive_integral,
        })
    }
}
