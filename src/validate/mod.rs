//! Reference data and error metrics.

pub mod cavity;
pub mod convergence;
pub mod cylinder;
pub mod exact;
pub mod ghia;
pub mod sample;
pub mod stability;

/// L-infinity and L2 (root mean square) of the differences.
pub fn linf_l2(diff: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut linf, mut sum, mut n) = (0.0f64, 0.0, 0usize);
    for d in diff {
        linf = linf.max(d.abs());
        sum += d * d;
        n += 1;
    }
    (linf, if n > 0 { (sum / n as f64).sqrt() } else { 0.0 })
}

/// What a validation sweep fails with.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Case(#[from] crate::scene::CaseError),
    #[error("{0}")]
    Run(String),
    #[error("{path}: {message}")]
    Summary {
        path: std::path::PathBuf,
        message: String,
    },
    #[error("writing the table")]
    Io(#[from] std::io::Error),
}

/// Makes the backend for each run of a sweep.
pub type BackendFactory<'a> =
    dyn FnMut(crate::Scene) -> Result<Box<dyn crate::run::Backend>, SweepError> + 'a;

/// One run of a sweep as its summary.json: with `reuse`, the one already in `dir` where
/// `finished` accepts it; otherwise the scene is run into `dir` to its end, and a failed
/// run is an error.
pub fn run_or_reuse(
    scene: crate::Scene,
    dir: &std::path::Path,
    reuse: bool,
    finished: impl Fn(&serde_json::Value) -> bool,
    backend: &mut BackendFactory,
    progress: bool,
) -> Result<serde_json::Value, SweepError> {
    let how = SweepRun {
        progress,
        max_steps: None,
        failure_is_a_result: false,
    };
    run_or_reuse_as(scene, dir, reuse, finished, backend, how)
}

/// How [`run_or_reuse_as`] runs a scene.
#[derive(Clone, Copy, Debug)]
pub struct SweepRun {
    pub progress: bool,
    pub max_steps: Option<u64>,
    /// A run that fails gives its summary.json (status `failed`) instead of an error:
    /// the stability sweep tabulates how far each run got.
    pub failure_is_a_result: bool,
}

/// As [`run_or_reuse`], run as `how` says.
pub fn run_or_reuse_as(
    scene: crate::Scene,
    dir: &std::path::Path,
    reuse: bool,
    finished: impl Fn(&serde_json::Value) -> bool,
    backend: &mut BackendFactory,
    how: SweepRun,
) -> Result<serde_json::Value, SweepError> {
    let path = dir.join("summary.json");
    let read = || -> Result<serde_json::Value, SweepError> {
        let text = std::fs::read_to_string(&path).map_err(|e| SweepError::Summary {
            path: path.clone(),
            message: format!("cannot read it: {e}"),
        })?;
        serde_json::from_str(&text).map_err(|e| SweepError::Summary {
            path: path.clone(),
            message: format!("not valid JSON: {e}"),
        })
    };
    if reuse && path.exists() {
        let v = read()?;
        if finished(&v) {
            return Ok(v);
        }
    }
    let name = scene.name.clone();
    let mut b = backend(scene)?;
    let opts = crate::run::RunOptions {
        out_dir: dir.to_path_buf(),
        max_steps: how.max_steps,
        progress: how.progress,
        resume: None,
    };
    match crate::run::run(b.as_mut(), &opts) {
        Ok(s) => Ok(serde_json::to_value(&s).expect("a summary serialises")),
        Err(e) if how.failure_is_a_result => {
            if how.progress {
                eprintln!("{name}: {e}");
            }
            read()
        }
        Err(e) => Err(SweepError::Run(format!(
            "{name}: {e} (outputs so far in {})",
            dir.display()
        ))),
    }
}
