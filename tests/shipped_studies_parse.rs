//! Every study in studies/ loads, its base case and overrides included, and
//! docs/studies.md documents every key a study file takes.

mod common;

use tangent::scene::keys;
use tangent::study::Study;
use tangent::study::file::KEYS;

/// The studies that vary `sph.scheme`: they load where the case keys have it, and until
/// then are refused at that key alone.
const SCHEME_STUDIES: [&str; 3] = ["cavity-re100", "cylinder-re20", "taylor-green"];

fn studies() -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(common::repo().join("studies"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

fn name(path: &std::path::Path) -> String {
    path.file_stem().unwrap().to_string_lossy().into_owned()
}

#[test]
fn the_studies_without_a_scheme_axis_load() {
    let files = studies();
    let plain: Vec<_> = files
        .iter()
        .filter(|p| !SCHEME_STUDIES.contains(&name(p).as_str()))
        .collect();
    assert!(plain.iter().any(|p| name(p) == "kernels"), "{files:?}");
    for path in plain {
        let s = Study::load(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name, name(path), "a study's name is its file's");
        assert!(!s.points.is_empty());
        for p in &s.points {
            tangent::Scene::from_source(&s.base.file, &s.base.source, &s.assignments(p))
                .unwrap_or_else(|e| panic!("{}: point {}: {e}", path.display(), p.folder));
        }
    }
}

#[test]
fn the_scheme_studies_load_or_are_refused_at_the_scheme_alone() {
    let files = studies();
    for study in SCHEME_STUDIES {
        let path = files
            .iter()
            .find(|p| name(p) == study)
            .unwrap_or_else(|| panic!("studies/{study}.toml"));
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.contains("sph.scheme"), "{study} varies the scheme");
        match Study::load(path) {
            Ok(s) => {
                assert!(keys::lookup("sph.scheme").is_some());
                assert_eq!(s.name, study);
            }
            Err(e) => {
                assert!(keys::lookup("sph.scheme").is_none(), "{e}");
                assert!(
                    e.to_string().contains("`sph.scheme` is not a case key"),
                    "{e}"
                );
                // The same file with the scheme taken out loads: nothing else is wrong.
                let without = scheme_free(&text);
                let dir = path.parent().unwrap();
                Study::from_source(&path.display().to_string(), &without, dir, study)
                    .unwrap_or_else(|e| panic!("{study} without its scheme: {e}"));
            }
        }
    }
}

/// The study with its `sph.scheme` lines and axis removed, and its listed points made
/// distinct again where the scheme alone told them apart.
fn scheme_free(text: &str) -> String {
    let mut out = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        if line == "[[axis]]" && lines.peek().is_some_and(|l| l.contains("\"sph.scheme\"")) {
            lines.next();
            lines.next();
            continue;
        }
        if line.starts_with("sph.scheme") {
            if line.contains("wcsph") {
                out.push("time.cfl = 0.2");
            }
            continue;
        }
        out.push(line);
    }
    out.join("\n")
}

#[test]
fn docs_list_every_study_key() {
    let doc = std::fs::read_to_string(common::repo().join("docs/studies.md")).unwrap();
    for k in KEYS {
        let row = format!("| `{}` | {} | ", k.name, k.kind);
        assert!(doc.contains(&row), "docs/studies.md has no row {row:?}");
    }
}
