//! The cases built into tangent are exactly the files under cases/, with the same text,
//! and every one of them loads; an argument is read from disk where the file exists and
//! names a shipped case otherwise, and a name that is neither is refused with close names.

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use tangent::Scene;
use tangent::scene::shipped::{self, SHIPPED};

/// Every file under `dir`, by its path relative to `root` with `/` separators.
fn files(root: &Path, dir: &Path, into: &mut BTreeMap<String, String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files(root, &path, into);
        } else {
            let rel: Vec<String> = path
                .strip_prefix(root)
                .unwrap()
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            into.insert(rel.join("/"), std::fs::read_to_string(&path).unwrap());
        }
    }
}

#[test]
fn every_case_file_is_shipped_with_its_text() {
    let root = common::repo().join("cases");
    let mut on_disk = BTreeMap::new();
    files(&root, &root, &mut on_disk);
    let shipped: BTreeMap<String, String> = SHIPPED
        .iter()
        .map(|c| (format!("{}.toml", c.name), c.source.to_string()))
        .collect();
    let names = |m: &BTreeMap<String, String>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(&shipped),
        names(&on_disk),
        "src/scene/shipped.rs must list every file under cases/"
    );
    for (name, text) in &on_disk {
        assert_eq!(&shipped[name], text, "{name}: the shipped text differs");
    }
    let sorted: Vec<&str> = SHIPPED.iter().map(|c| c.name).collect();
    assert!(sorted.is_sorted(), "SHIPPED is sorted by name: {sorted:?}");
}

#[test]
fn every_shipped_case_loads_with_its_description() {
    for c in SHIPPED {
        let scene = Scene::from_source(&c.file(), c.source, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert!(!c.description().is_empty(), "{}: no description", c.name);
        assert_eq!(scene.description, c.description(), "{}", c.name);
        let by_name = Scene::open(Path::new(c.name), &[]).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(by_name.name, scene.name);
    }
}

#[test]
fn an_existing_file_is_read_from_disk() {
    let dir = common::scratch("shipped-disk");
    let file = dir.join("cavity-re100");
    let cavity = shipped::find("cavity-re100").unwrap();
    let edited = cavity.source.replace("particles = 121", "particles = 17");
    assert_ne!(edited, cavity.source);
    std::fs::write(&file, &edited).unwrap();
    let text = shipped::resolve(&file).unwrap();
    assert_eq!(text.file, file.display().to_string());
    assert_eq!(text.source, edited);
}

#[test]
fn errors_in_a_shipped_case_name_it_as_shipped() {
    let e = Scene::open(Path::new("cavity-re100"), &["fluid.density=-1".into()]).unwrap_err();
    assert_eq!(e.file, "cavity-re100 (shipped case)");
    assert_eq!(e.key, "fluid.density");
    // The value came from the command line, not from a line of the file.
    assert_eq!(e.line, None, "{e}");
    assert!(e.message.contains("--set fluid.density=-1"), "{e}");
}

#[test]
fn a_missing_case_lists_the_close_names() {
    let missing = common::scratch("shipped-missing").join("cavity-re10.toml");
    for (arg, close) in [
        (
            missing.to_str().unwrap(),
            "close names: cavity-re100, cavity-re1000)",
        ),
        ("poiseuile", "close names: poiseuille)"),
        (
            "cases/cylinder-wide/cylinder-re30.toml",
            "close names: cylinder-wide/cylinder-re20, cylinder-wide/cylinder-re40, cylinder-re30)",
        ),
        (
            "../cases/nothing-like-it.toml",
            "(`tangent cases` lists them)",
        ),
    ] {
        let e = shipped::resolve(Path::new(arg)).unwrap_err();
        assert_eq!(e.file, arg);
        assert!(
            e.message
                .starts_with("no such file, and no shipped case of that name"),
            "{e}"
        );
        assert!(e.message.ends_with(close), "{arg}: {e}");
    }
}
