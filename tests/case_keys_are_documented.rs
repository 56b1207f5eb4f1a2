//! Every key the case parser accepts is in the key registry with its kind, default and
//! words, every registry key is accepted, and docs/cases.md is the registry's rendering.

mod common;

use serde_reflection::{ContainerFormat, Format, Registry, Tracer, TracerConfig};
use std::collections::BTreeMap;
use tangent::Scene;
use tangent::scene::case::{
    CaseFile, Preconditioner, ReferenceData, RegionShape, Scheme, ShapeKind, SideCondition,
    VtkFormat, WallTreatment,
};
use tangent::scene::keys::{self, Key, Kind, WhenAbsent};
use tangent::sph::boundary::WallCondition;
use tangent::sph::kernel::KernelKind;

/// What the parser reads at a key: the kind, with an enum's words, or an array of rows of
/// so many numbers (points and tables alike: the registry names their columns).
#[derive(Debug, PartialEq)]
enum Read {
    Kind(Kind),
    Words(Vec<String>),
    Rows(usize),
}

/// The formats serde deserializes a CaseFile from, traced through its Deserialize impls.
fn traced() -> Registry {
    let mut tracer = Tracer::new(TracerConfig::default());
    tracer.trace_simple_type::<CaseFile>().unwrap();
    // Each enum is traced on its own so that all its words are seen; an enum missing here
    // makes `registry()` fail with its name.
    tracer.trace_simple_type::<KernelKind>().unwrap();
    tracer.trace_simple_type::<WallCondition>().unwrap();
    tracer.trace_simple_type::<SideCondition>().unwrap();
    tracer.trace_simple_type::<ShapeKind>().unwrap();
    tracer.trace_simple_type::<RegionShape>().unwrap();
    tracer.trace_simple_type::<WallTreatment>().unwrap();
    tracer.trace_simple_type::<Preconditioner>().unwrap();
    tracer.trace_simple_type::<Scheme>().unwrap();
    tracer.trace_simple_type::<VtkFormat>().unwrap();
    tracer.trace_simple_type::<ReferenceData>().unwrap();
    tracer
        .registry()
        .unwrap_or_else(|e| panic!("trace every enum of CaseFile in this test: {e}"))
}

/// Every key the parser accepts, by dotted registry name.
fn accepted(registry: &Registry) -> BTreeMap<String, Read> {
    fn walk(registry: &Registry, name: &str, format: &Format, out: &mut BTreeMap<String, Read>) {
        let leaf = |kind| Read::Kind(kind);
        let pair = |f: &Format| matches!(f, Format::TupleArray { content, size: 2 } if **content == Format::F64);
        let read = match format {
            Format::Option(inner) => return walk(registry, name, inner, out),
            Format::TypeName(t) => match &registry[t] {
                ContainerFormat::Struct(fields) => {
                    for f in fields {
                        let child = if name.is_empty() {
                            f.name.clone()
                        } else {
                            format!("{name}.{}", f.name)
                        };
                        walk(registry, &child, &f.value, out);
                    }
                    return;
                }
                ContainerFormat::Enum(variants) => {
                    Read::Words(variants.values().map(|v| v.name.clone()).collect())
                }
                other => panic!("{name}: a container serde-reflection reports as {other:?}"),
            },
            Format::Seq(inner) if matches!(**inner, Format::TypeName(_)) => {
                return walk(registry, &format!("{name}[]"), inner, out);
            }
            Format::Seq(inner) if pair(inner) => Read::Rows(2),
            Format::Seq(inner) if matches!(&**inner, Format::TupleArray { content, size: 3 } if **content == Format::F64) => {
                Read::Rows(3)
            }
            Format::Seq(inner) if **inner == Format::F64 => leaf(Kind::Numbers),
            f if pair(f) => leaf(Kind::Pair),
            Format::F64 => leaf(Kind::Number),
            Format::U32 | Format::U64 => leaf(Kind::Integer),
            Format::Bool => leaf(Kind::Bool),
            Format::Str => leaf(Kind::Text),
            other => panic!("{name}: a format the registry has no kind for: {other:?}"),
        };
        out.insert(name.to_string(), read);
    }
    let mut out = BTreeMap::new();
    walk(registry, "", &Format::TypeName("CaseFile".into()), &mut out);
    out
}

fn registered(k: &Key) -> Read {
    match k.kind {
        Kind::Words(w) => Read::Words(w.iter().map(|s| s.to_string()).collect()),
        kind => kind.width().map_or(Read::Kind(kind), Read::Rows),
    }
}

#[test]
fn the_registry_holds_exactly_the_keys_the_parser_accepts() {
    let parser = accepted(&traced());
    let registry: BTreeMap<String, Read> = keys::all()
        .map(|k| (k.name.to_string(), registered(k)))
        .collect();
    assert_eq!(
        registry.len(),
        keys::all().count(),
        "a key is registered twice"
    );
    let unregistered: Vec<&String> = parser
        .keys()
        .filter(|k| !registry.contains_key(*k))
        .collect();
    let unknown: Vec<&String> = registry
        .keys()
        .filter(|k| !parser.contains_key(*k))
        .collect();
    assert!(
        unregistered.is_empty(),
        "keys the parser accepts that src/scene/keys.rs does not describe: {unregistered:?}"
    );
    assert!(
        unknown.is_empty(),
        "keys in src/scene/keys.rs that the parser does not accept: {unknown:?}"
    );
    for (name, read) in &parser {
        assert_eq!(
            &registry[name], read,
            "{name}: the registry's kind or words differ from the parser's"
        );
    }
}

#[test]
fn every_key_sits_under_its_sections_header() {
    for s in keys::SECTIONS {
        let table = s.header.trim_matches(['[', ']']);
        let table = if s.header.starts_with("[[") {
            format!("{table}[]")
        } else {
            table.to_string()
        };
        for k in s.keys {
            let inside = if table.is_empty() {
                !k.name.contains('.')
            } else {
                k.name.starts_with(&format!("{table}."))
            };
            assert!(inside, "{} is listed under `{}`", k.name, s.header);
        }
    }
}

/// A value of the key's kind that the parser reads (not necessarily a valid scene).
fn example(kind: Kind) -> toml::Value {
    let v: toml::Table = toml::from_str(&match kind {
        Kind::Number => "v = 1.0".to_string(),
        Kind::Integer => "v = 2".to_string(),
        Kind::Bool => "v = true".to_string(),
        Kind::Text => "v = \"x\"".to_string(),
        Kind::Words(w) => format!("v = \"{}\"", w[0]),
        Kind::Pair => "v = [0.0, 1.0]".to_string(),
        Kind::Points => "v = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]".to_string(),
        Kind::Numbers => "v = [1.0]".to_string(),
        Kind::Rows(columns) => format!("v = [[{}]]", vec!["0.0"; columns.len()].join(", ")),
    })
    .unwrap();
    v["v"].clone()
}

/// The dotted path of a registry name in a document with one `[[walls]]` entry.
fn path(name: &str) -> Vec<(String, bool)> {
    name.split('.')
        .map(|p| match p.strip_suffix("[]") {
            Some(array) => (array.to_string(), true),
            None => (p.to_string(), false),
        })
        .collect()
}

fn table_at<'a>(doc: &'a mut toml::Table, parts: &[(String, bool)]) -> &'a mut toml::Table {
    let mut t = doc;
    for (part, array) in parts {
        let entry = t.entry(part.clone()).or_insert_with(|| {
            if *array {
                toml::Value::Array(vec![toml::Value::Table(Default::default())])
            } else {
                toml::Value::Table(Default::default())
            }
        });
        t = match entry {
            toml::Value::Array(a) => a[0].as_table_mut().unwrap(),
            v => v.as_table_mut().unwrap(),
        };
    }
    t
}

fn get<'a>(doc: &'a toml::Table, name: &str) -> Option<&'a toml::Value> {
    let mut t = doc;
    let parts = path(name);
    let (last, tables) = parts.split_last().unwrap();
    for (part, array) in tables {
        let v = t.get(part)?;
        t = if *array {
            v.as_array()?.first()?.as_table()?
        } else {
            v.as_table()?
        };
    }
    t.get(&last.0)
}

/// Every table present, with its required keys only.
fn minimal() -> toml::Table {
    let mut doc = toml::Table::new();
    for k in keys::all() {
        let parts = path(k.name);
        let (last, tables) = parts.split_last().unwrap();
        let t = table_at(&mut doc, tables);
        if k.default == WhenAbsent::Required {
            t.insert(last.0.clone(), example(k.kind));
        }
    }
    doc
}

#[test]
fn defaults_are_the_parsers_and_required_keys_are_required() {
    let doc = minimal();
    let case: CaseFile = toml::from_str(&toml::to_string(&doc).unwrap())
        .unwrap_or_else(|e| panic!("the registry's required keys alone do not parse: {e}"));
    let parsed = toml::Table::try_from(&case).unwrap();
    for k in keys::all() {
        let got = get(&parsed, k.name);
        match k.default {
            WhenAbsent::Required => {
                let mut without = doc.clone();
                let parts = path(k.name);
                let (last, tables) = parts.split_last().unwrap();
                table_at(&mut without, tables).remove(&last.0);
                let text = toml::to_string(&without).unwrap();
                let e = Scene::from_source("min.toml", &text, &[])
                    .err()
                    .unwrap_or_else(|| panic!("{}: registered as required, but optional", k.name));
                assert_eq!(
                    e.key,
                    k.name.replace("[]", "[0]"),
                    "{}: registered as required: {e}",
                    k.name
                );
                assert!(e.message.starts_with("missing field"), "{e}");
            }
            WhenAbsent::Value(literal) => {
                let want: toml::Table = toml::from_str(&format!("v = {literal}")).unwrap();
                assert_eq!(
                    got,
                    Some(&want["v"]),
                    "{}: the registry's default {literal} is not the parser's",
                    k.name
                );
            }
            WhenAbsent::Unset(_) => assert_eq!(
                got, None,
                "{}: registered as unset, but the parser gives it a value",
                k.name
            ),
        }
    }
}

#[test]
fn docs_cases_md_is_the_registrys_rendering() {
    let path = common::repo().join("docs/cases.md");
    let rendered = keys::render_markdown();
    if std::env::var_os("TANGENT_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &rendered).unwrap();
    }
    let written = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        written == rendered,
        "docs/cases.md differs from tangent::scene::keys::render_markdown(); rewrite it with `{}`",
        keys::BLESS
    );
}
