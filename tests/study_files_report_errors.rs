//! A bad study file is refused as a bad case file is: the file, the line, the dotted key
//! and what was expected there.

use std::path::Path;
use tangent::scene::CaseError;
use tangent::study::Study;

const GOOD: &str = r#"name = "kernels"
case = "cavity-re100"

[set]
output.vtk = false

[[axis]]
key = "sph.kernel"
values = ["quintic-spline", "cubic-spline"]

[[axis]]
key = "resolution"
values = [21, 41]

[metrics]
error = "errors.u_centerline_linf"
"#;

fn load(text: &str) -> Result<Study, CaseError> {
    Study::from_source("bad.toml", text, Path::new("studies"), "bad")
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("{needle:?} in the text"))
        + 1
}

/// The refusal of `text`, which must name `key` at the line holding `at` and say `says`.
fn refused(text: &str, key: &str, at: &str, says: &str) {
    let e = match load(text) {
        Ok(_) => panic!("accepted a bad study:\n{text}"),
        Err(e) => e,
    };
    let shown = e.to_string();
    assert_eq!(e.file, "bad.toml", "{shown}");
    assert_eq!(e.key, key, "{shown}");
    assert_eq!(e.line, Some(line_of(text, at)), "{shown}");
    assert!(shown.contains(says), "{shown:?} lacks {says:?}");
    assert!(
        shown.starts_with(&format!("bad.toml:{}: key `{key}`: ", line_of(text, at))),
        "{shown}"
    );
}

#[test]
fn a_good_study_is_the_product_of_its_axes() {
    let s = load(GOOD).unwrap();
    let folders: Vec<&str> = s.points.iter().map(|p| p.folder.as_str()).collect();
    assert_eq!(
        folders,
        [
            "sph.kernel-quintic-spline_resolution-21",
            "sph.kernel-quintic-spline_resolution-41",
            "sph.kernel-cubic-spline_resolution-21",
            "sph.kernel-cubic-spline_resolution-41",
        ]
    );
    assert_eq!(s.columns, ["sph.kernel", "resolution"]);
    assert_eq!(
        s.assignments(&s.points[2]),
        [
            "output.vtk=false",
            "sph.kernel=\"cubic-spline\"",
            "resolution={ particles = 21 }"
        ]
    );
}

#[test]
fn unknown_keys() {
    let text = GOOD.replace("name = ", "nmae = ");
    refused(
        &text,
        "nmae",
        "nmae",
        "unknown field `nmae`; the keys allowed at the top level are `name`, `description`, `case`, `set`, `axis`, `point`, `metrics`",
    );
    let text = GOOD.replace("error = ", "eror = ");
    refused(
        &text,
        "metrics.eror",
        "eror",
        "unknown field `eror`; the keys allowed in [metrics] are `error`",
    );
    let text = GOOD.replace("values = [21, 41]", "values = [21, 41]\nvalue = 3");
    refused(
        &text,
        "axis[1].value",
        "value = 3",
        "the keys allowed in [axis[]] are `key`, `values`",
    );
}

#[test]
fn wrong_types() {
    let text = GOOD.replace("case = \"cavity-re100\"", "case = 3");
    refused(
        &text,
        "case",
        "case = 3",
        "expected a string, found the integer 3",
    );
    let text = GOOD.replace("values = [21, 41]", "values = 21");
    refused(
        &text,
        "axis[1].values",
        "values = 21",
        "expected an array of values, found the integer 21",
    );
    let text = GOOD.replace("\"cubic-spline\"]", "\"cubic\"]");
    refused(
        &text,
        "axis[0].values",
        "\"cubic\"",
        "expected one of `quintic-spline`, `cubic-spline` or `wendland-c2` (the smoothing kernel), found the string \"cubic\" at axis[0].values[1]",
    );
    let text = GOOD.replace("values = [21, 41]", "values = [21, 1.5]");
    refused(
        &text,
        "axis[1].values",
        "[21, 1.5]",
        "expected a whole number >= 2",
    );
    let text = GOOD.replace("output.vtk = false", "output.vtk = \"no\"");
    refused(
        &text,
        "set.output.vtk",
        "output.vtk",
        "expected true or false (whether to write ParaView files on output steps), found the string \"no\"",
    );
    let text = GOOD.replace(
        "error = \"errors.u_centerline_linf\"",
        "error = \"errors..u\"",
    );
    refused(
        &text,
        "metrics.error",
        "errors..u",
        "expected summary.json keys joined by dots",
    );
}

#[test]
fn axis_keys_must_be_case_keys() {
    let text = GOOD.replace("key = \"sph.kernel\"", "key = \"sph.kernal\"");
    refused(
        &text,
        "axis[0].key",
        "sph.kernal",
        "`sph.kernal` is not a case key",
    );
    let text = GOOD.replace("key = \"sph.kernel\"", "key = \"sph\"");
    refused(
        &text,
        "axis[0].key",
        "key = \"sph\"",
        "[sph] is a table of the case, with keys",
    );
    let text = GOOD.replace("output.vtk = false", "output.vtx = false");
    refused(
        &text,
        "set.output.vtx",
        "output.vtx",
        "`output.vtx` is not a case key",
    );
    let text = GOOD.replace("key = \"resolution\"", "key = \"sph.kernel\" # again");
    refused(
        &text,
        "axis[1].key",
        "# again",
        "`sph.kernel` is the key of an axis before this one",
    );
}

#[test]
fn empty_and_contradictory_axes() {
    let text = GOOD.replace("values = [21, 41]", "values = []");
    refused(
        &text,
        "axis[1].values",
        "values = []",
        "an axis needs one value or more; `resolution` has none",
    );
    let text = GOOD.replace("values = [21, 41]", "values = [21, 21]");
    refused(
        &text,
        "axis[1].values",
        "[21, 21]",
        "axis[1].values[1] repeats the value 21",
    );
    let text = format!("{GOOD}\n[[point]]\nresolution = 21\n");
    refused(
        &text,
        "point",
        "[[point]]",
        "a study has [[axis]] tables or [[point]] tables, not both",
    );
    let bare =
        GOOD.split("[[axis]]").next().unwrap().to_string() + "[metrics]\nerror = \"steps\"\n";
    refused(&bare, "axis", "error = \"steps\"", "missing field `axis`");
    let twice = "case = \"cavity-re100\"\n[[point]]\nresolution = 21\n[[point]]\nresolution = 21\n[metrics]\nerror = \"steps\"\n";
    let e = load(twice).unwrap_err();
    assert_eq!((e.key.as_str(), e.line), ("point[1]", Some(4)), "{e}");
    assert!(e.message.contains("point 2 is point 1 again"), "{e}");
}

#[test]
fn the_base_case_and_its_overrides_must_load() {
    let text = GOOD.replace("case = \"cavity-re100\"", "case = \"cavity-re101\"");
    refused(
        &text,
        "case",
        "cavity-re101",
        "no shipped case `cavity-re101`",
    );
    let text = GOOD.replace(
        "output.vtk = false",
        "output.vtk = false\nsph.h_over_dx = 9.0",
    );
    refused(
        &text,
        "set.sph.h_over_dx",
        "h_over_dx",
        "the base case refuses it",
    );
    let text = GOOD.replace("\n[metrics]\nerror = \"errors.u_centerline_linf\"\n", "");
    refused(
        &text,
        "metrics",
        "values = [21, 41]",
        "missing field `metrics`: expected the table [metrics] with keys `error`, `reference`, `error_label`, `extra`",
    );
}

#[test]
fn syntax_errors_name_the_line() {
    let text = GOOD.replace("values = [21, 41]", "values = [21, 41");
    let e = load(&text).unwrap_err();
    assert!(e.message.starts_with("not valid TOML"), "{e}");
    assert!(
        e.line.is_some_and(|l| l >= line_of(&text, "[21, 41")),
        "{e}"
    );
}

#[test]
fn listed_points_take_dotted_and_nested_keys() {
    let text = "case = \"taylor-green\"\n[[point]]\nresolution = 20\nsph.kernel = \"cubic-spline\"\n[[point]]\n\"sph.h_over_dx\" = 1.5\n[point.time]\ncfl = 0.2\n[metrics]\nerror = \"errors.velocity_linf_rel\"\nreference = 0.5\n";
    let s = load(text).unwrap();
    assert_eq!(s.points[0].folder, "resolution-20_sph.kernel-cubic-spline");
    assert_eq!(s.points[1].folder, "sph.h_over_dx-1.5_time.cfl-0.2");
    assert_eq!(s.metrics.reference, Some(0.5));
    let bad = text.replace("[point.time]\ncfl = 0.2", "time.cfll = 0.2");
    refused(
        &bad,
        "point[1].time.cfll",
        "cfll",
        "`time.cfll` is not a case key",
    );
}
