//! The library's modules import each other without circles: the top-level modules form a
//! layered graph (numerics at the bottom, the run loop and sweeps at the top), and `sph/`
//! (the numerics) imports nothing from `scene/`, `cpu/`, `gpu/` or `output/`.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every `crate::NAME` a source file names outside its tests and comments.
fn imports(source: &str) -> BTreeSet<String> {
    let code = source.split("#[cfg(test)]").next().unwrap_or("");
    let mut found = BTreeSet::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(k) = rest.find("crate::") {
            rest = &rest[k + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect();
            if !name.is_empty() {
                found.insert(name);
            }
        }
    }
    found
}

/// Top-level module -> the top-level modules its files import.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let rel = path.strip_prefix(src).unwrap();
            let top = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy()
                .trim_end_matches(".rs")
                .to_string();
            // The binary's modules are not the library's.
            if top == "main" || top == "cli" || top == "lib" {
                continue;
            }
            let source = std::fs::read_to_string(&path).unwrap();
            let edges = graph.entry(top.clone()).or_default();
            edges.extend(imports(&source).into_iter().filter(|m| *m != top));
        }
    }
    graph
}

/// A circle through `start`, if there is one.
fn circle(graph: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    let mut stack = vec![vec![start.to_string()]];
    let mut seen = BTreeSet::new();
    while let Some(path) = stack.pop() {
        let last = path.last().unwrap();
        for next in graph.get(last).into_iter().flatten() {
            if next == start {
                let mut c = path.clone();
                c.push(next.clone());
                return Some(c);
            }
            if seen.insert(next.clone()) {
                let mut p = path.clone();
                p.push(next.clone());
                stack.push(p);
            }
        }
    }
    None
}

#[test]
fn the_top_level_modules_form_no_circle() {
    let g = graph(&common::repo().join("src"));
    assert!(g.len() > 10, "the walk found the modules: {g:?}");
    for module in g.keys() {
        if let Some(c) = circle(&g, module) {
            panic!("an import circle: {}", c.join(" -> "));
        }
    }
}

#[test]
fn the_numerics_import_no_scene_backend_or_output() {
    let g = graph(&common::repo().join("src"));
    let sph = &g["sph"];
    for layer in ["scene", "cpu", "gpu", "output", "run", "probe", "particles"] {
        assert!(!sph.contains(layer), "sph/ imports {layer}: {sph:?}");
    }
}

#[test]
fn a_circle_is_found_where_there_is_one() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(circle(&g, "a").unwrap(), ["a", "b", "c", "a"]);
    g.get_mut("c").unwrap().clear();
    assert!(circle(&g, "a").is_none());
    assert_eq!(
        imports("use crate::scene::Scene; // crate::gpu\n#[cfg(test)]\nuse crate::cpu;"),
        BTreeSet::from(["scene".to_string()])
    );
}
