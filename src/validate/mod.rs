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
/// `finished` accepts it; otherwise the scene is run into `dir`.
pub fn run_or_reuse(
    scene: crate::Scene,
    dir: &std::path::Path,
    reuse: bool,
    finished: impl Fn(&serde_json::Value) -> bool,
    backend: &mut BackendFactory,
    progress: bool,
) -> Result<serde_json::Value, SweepError> {
    let path = dir.join("summary.json");
    if reuse && let Ok(text) = std::fs::read_to_string(&path) {
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| SweepError::Summary {
                path: path.clone(),
                message: format!("not valid JSON: {e}"),
            })?;
        if finished(&v) {
            return Ok(v);
        }
    }
    let name = scene.name.clone();
    let mut b = backend(scene)?;
    let opts = crate::run::RunOptions {
        out_dir: dir.to_path_buf(),
        max_steps: None,
        progress,
        ..Default::default()
    };
    let s = crate::run::run(b.as_mut(), &opts).map_err(|e| {
        SweepError::Run(format!("{name}: {e} (outputs so far in {})", dir.display()))
    })?;
    Ok(serde_json::to_value(&s).expect("a summary serialises"))
}
