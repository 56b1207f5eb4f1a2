//! What a run measures: probes (DESIGN.md §8.1).
//!
//! The run loop ([`crate::run`]) steps, stops, checkpoints and writes frames; everything a
//! reference or a diagnostic measures is a [`Probe`]. A probe owns its state, which
//! travels in the checkpoint ([`Probe::save`], [`Probe::restore`]), so a resumed run
//! writes what the uninterrupted one would. The loop calls every probe at the same
//! points of a run and never asks which probe it is: a new benchmark is a new probe file
//! (and a case file), not a branch in the loop.
//!
//! The probes of a scene ([`for_scene`]), in the order they are called:
//! - [`diagnostics::Diagnostics`]: the state's health on output steps (diagnostics.csv,
//!   summary.json's `diagnostics`); every scene.
//! - [`history::History`]: kinetic energy, max |v| and PCG iterations over time
//!   (history.csv); every scene.
//! - [`ghia::Ghia`]: the cavity's centre lines against Ghia, Ghia & Shin (1982).
//! - [`cylinder::Cylinder`]: the wake length, which a steady state also waits for, and
//!   the drag's momentum balance and the surface force's mean over each steady-state
//!   window.
//! - [`exact::Exact`]: samples against an exact solution at the case's sample times.
//! - [`dam_break::DamBreak`]: the dam break's front and residual height against Martin &
//!   Moyce (1952), and its snapshots.
//! - [`forces::Forces`]: the fluid's force and torque on every `[[walls]]` body on output
//!   steps (forces.csv, summary.json's `forces`); scenes with such walls.
//! - [`quality::Quality`]: the particle field's quality on output steps and at the end
//!   (pressure noise, density error, the distribution behind each circle wall;
//!   particle_quality.csv, summary.json's `particle_quality`); every scene.

pub mod cylinder;
pub mod dam_break;
pub mod diagnostics;
pub mod exact;
pub mod forces;
pub mod ghia;
pub mod history;
pub mod quality;

use crate::backend::Backend;
use crate::cpu::{StepError, StepReport};
use crate::output::summary::Summary;
use crate::scene::{Reference, Scene};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The run's own counts, which probes read (diagnostics.csv has columns of them) and the
/// loop keeps.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Counters {
    pub iterations_total: u64,
    pub ppe_iterations_max: u32,
    pub ppe_final_residual: f64,
    pub ppe_unconverged_steps: u64,
    /// Steps whose two-level solve fell back to Jacobi alone.
    #[serde(default)]
    pub ppe_coarse_fallback_steps: u64,
    pub wall_crossings: u64,
    /// The most fluid particles outside the domain after any step (free surface).
    #[serde(default)]
    pub lost_particles: u64,
    pub crossings_reported: u64,
    pub next_crossing_report: f64,
}

/// What a probe sees of a run at each call.
pub struct Probing<'a> {
    /// The backend: its time, steps, state (a GPU backend downloads it) and forcing.
    pub backend: &'a mut dyn Backend,
    pub scene: &'a Scene,
    /// The run's output folder.
    pub out: &'a Path,
    pub counters: &'a Counters,
}

/// Why a probe could not measure or write.
#[derive(Debug, thiserror::Error)]
pub enum ProbeError {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error("writing output")]
    Io(#[from] std::io::Error),
}

/// A measurement a run makes. Every hook has a default that does nothing, so a probe
/// names only the points of a run it acts at, and how its state is saved.
pub trait Probe {
    /// Its name: the key of its state in the checkpoint.
    fn name(&self) -> &'static str;
    /// Where the run starts, from the scene's initial state or (`resumed`) from a
    /// checkpoint's.
    fn begin(&mut self, _run: &mut Probing, _resumed: bool) -> Result<(), ProbeError> {
        Ok(())
    }
    /// After every step that succeeded.
    fn after_step(&mut self, _run: &mut Probing, _step: &StepReport) -> Result<(), ProbeError> {
        Ok(())
    }
    /// On output steps, and once at the end (where a probe that already recorded the
    /// end's time skips it).
    fn output(&mut self, _run: &mut Probing) -> Result<(), ProbeError> {
        Ok(())
    }
    /// At a steady-state check (every `time.steady_window`): whether what this probe
    /// measures has settled too. Called at every check, whatever the others say.
    fn steady(&mut self, _run: &mut Probing) -> Result<bool, ProbeError> {
        Ok(true)
    }
    /// At the end: its files and its part of summary.json. `failure` is the step error
    /// that ended the run; the backend then holds the last good state, which is not a
    /// result to compare with a reference.
    fn finish(
        &mut self,
        _run: &mut Probing,
        _failure: Option<&StepError>,
        _summary: &mut Summary,
    ) -> Result<(), ProbeError> {
        Ok(())
    }
    /// Its state, for the checkpoint.
    fn save(&self) -> serde_json::Value;
    /// Takes back a state that [`Probe::save`] wrote.
    fn restore(&mut self, state: serde_json::Value) -> Result<(), serde_json::Error>;
}

/// The probes a scene calls for, in the order the loop calls them.
pub fn for_scene(scene: &Scene) -> Vec<Box<dyn Probe>> {
    let mut probes: Vec<Box<dyn Probe>> = vec![
        Box::new(diagnostics::Diagnostics::default()),
        Box::new(history::History::new(scene)),
    ];
    match scene.reference {
        Some(Reference::Ghia1982 { reynolds }) => probes.push(Box::new(ghia::Ghia { reynolds })),
        Some(Reference::Cylinder { center, diameter }) => {
            probes.push(Box::new(cylinder::Cylinder::new(scene, center, diameter)))
        }
        Some(Reference::Exact(solution)) => probes.push(Box::new(exact::Exact::new(solution))),
        Some(Reference::DamBreak { width, height }) => {
            probes.push(Box::new(dam_break::DamBreak::new(width, height)))
        }
        None => {}
    }
    if let Some(f) = forces::Forces::for_scene(scene) {
        probes.push(Box::new(f));
    }
    probes.push(Box::new(quality::Quality::default()));
    probes
}

/// [`Probe::save`] for a probe whose state is one serialisable value.
pub(crate) fn save<T: Serialize>(state: &T) -> serde_json::Value {
    serde_json::to_value(state).expect("a probe's state serialises")
}
