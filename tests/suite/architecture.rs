//! The module layers of `ARCHITECTURE.md` against the source tree: every row
//! names a module that exists, every source file belongs to a row, and every
//! import runs to a lower layer or stays in its own module.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// One row of the table: its layer and module path (`crate::a::b` → ["a", "b"]).
#[derive(Debug, Clone)]
struct Row {
    layer: u32,
    module: Vec<String>,
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The table's rows: lines `| N | `crate::...` | ... |`.
fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let rows: Vec<Row> = text
        .lines()
        .filter_map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let layer = cells.get(1)?.parse().ok()?;
            let module = cells.get(2)?.trim_matches('`').strip_prefix("crate")?;
            let module = module
                .split("::")
                .filter(|s| !s.is_empty())
                .map(String::from);
            Some(Row {
                layer,
                module: module.collect(),
            })
        })
        .collect();
    assert!(
        rows.len() > 10,
        "ARCHITECTURE.md: expected its module table"
    );
    rows
}

/// Every library source file (the binary aside), with its module path.
fn sources() -> Vec<(PathBuf, Vec<String>)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if !path.ends_with("bin") {
                    walk(&path, out);
                }
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let src = root().join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|f| {
            let rel = f.strip_prefix(&src).unwrap().with_extension("");
            let mut module: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into()).collect();
            if module.last().is_some_and(|m| m == "mod" || m == "lib") {
                module.pop();
            }
            (f, module)
        })
        .collect()
}

/// The source without its comments (doc links are not imports).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths of a use tree starting at `s` (after `crate::`, `super::` or
/// `self::`), each prefixed by `base`: `a::{b, c::D}` → a::b, a::c::D.
fn use_tree(s: &[u8], mut i: usize, base: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    let mut path = base;
    loop {
        while i < s.len() && s[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < s.len() && s[i] == b'{' {
            i += 1;
            loop {
                i = use_tree(s, i, path.clone(), out);
                while i < s.len() && (s[i].is_ascii_whitespace() || s[i] == b',') {
                    i += 1;
                }
                if i >= s.len() || s[i] == b'}' {
                    return i + 1;
                }
            }
        }
        let start = i;
        while i < s.len() && (s[i].is_ascii_alphanumeric() || s[i] == b'_') {
            i += 1;
        }
        if i > start {
            path.push(String::from_utf8_lossy(&s[start..i]).into());
        }
        if s[i..].starts_with(b"::") {
            i += 2;
        } else {
            out.push(path);
            return i;
        }
    }
}

/// Every module path a file of module `me` names through `crate::`,
/// `super::` or `self::`.
fn named_paths(text: &str, me: &[String]) -> Vec<Vec<String>> {
    let code = code(text);
    let s = code.as_bytes();
    // A file's module path is its own (a mod.rs file's too); `super` is its parent.
    let own = me.to_vec();
    let parent = |m: &[String]| m[..m.len().saturating_sub(1)].to_vec();
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let boundary =
            i == 0 || !(s[i - 1].is_ascii_alphanumeric() || s[i - 1] == b'_' || s[i - 1] == b':');
        let rest = &s[i..];
        let (skip, mut base) = if boundary && rest.starts_with(b"crate::") {
            (7, Vec::new())
        } else if boundary && rest.starts_with(b"super::") {
            (7, parent(&own))
        } else if boundary && rest.starts_with(b"self::") {
            (6, own.clone())
        } else {
            i += 1;
            continue;
        };
        let mut j = i + skip;
        while s[j..].starts_with(b"super::") {
            base = parent(&base);
            j += 7;
        }
        i = use_tree(s, j, base, &mut out);
    }
    out
}

/// The row a module path belongs to: the longest row module it lies in.
fn row_of<'a>(rows: &'a [Row], module: &[String]) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| module.starts_with(&r.module))
        .max_by_key(|r| r.module.len())
}

/// Every import of `files` (a name, its module path and its text) that does
/// not run down the layers of `rows`, one line each.
fn upward_imports(rows: &[Row], files: &[(String, Vec<String>, String)]) -> Vec<String> {
    let modules: BTreeSet<&Vec<String>> = files.iter().map(|(_, m, _)| m).collect();
    let mut upward = Vec::new();
    for (name, me, text) in files {
        let from =
            row_of(rows, me).unwrap_or_else(|| panic!("{name}: in no row of ARCHITECTURE.md"));
        for path in named_paths(text, me) {
            // The longest prefix that is a module: what the path imports from.
            let target = (0..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|p| modules.contains(p))
                .unwrap_or_default();
            if target.is_empty() {
                continue; // the crate root's re-exports
            }
            let to = row_of(rows, &target).expect("every module has a row");
            if to.module != from.module && to.layer >= from.layer {
                upward.push(format!(
                    "{name} (crate::{}, layer {}) imports crate::{} (layer {})",
                    from.module.join("::"),
                    from.layer,
                    path.join("::"),
                    to.layer
                ));
            }
        }
    }
    upward.sort();
    upward.dedup();
    upward
}

#[test]
fn every_import_runs_down_the_layers_of_architecture_md() {
    let rows = rows();
    let files: Vec<(String, Vec<String>, String)> = sources()
        .into_iter()
        .map(|(file, module)| {
            let text = std::fs::read_to_string(&file).unwrap();
            (
                file.strip_prefix(root()).unwrap().display().to_string(),
                module,
                text,
            )
        })
        .collect();
    for row in &rows {
        assert!(
            files.iter().any(|(_, m, _)| m.starts_with(&row.module)),
            "ARCHITECTURE.md names crate::{}, which no source file is",
            row.module.join("::")
        );
    }
    let upward = upward_imports(&rows, &files);
    assert!(
        upward.is_empty(),
        "imports that do not run down:\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_layer_check_sees_an_import_that_runs_up() {
    // A use tree and a path are read whole; a doc comment's link is not an import.
    let text = "/// [`crate::recording`]\nuse crate::{state::State, recording::{write, inspect}};\nfn f() { crate::validate::run(); }";
    let paths = named_paths(text, &["control".to_string()]);
    let names: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        names,
        [
            "state::State",
            "recording::write",
            "recording::inspect",
            "validate::run"
        ]
    );
    // super:: in a submodule is its parent module.
    let paths = named_paths("use super::ode::Stats;", &["reduced".into(), "run".into()]);
    assert_eq!(
        paths,
        [vec!["reduced".to_string(), "ode".into(), "Stats".into()]]
    );
    // The check on that text: control (layer 0) naming recording's write and
    // inspect, validate, and state (another row of layer 0) is caught four
    // times; recording naming state runs down and is not.
    let rows = rows();
    let module = |m: &str| m.split("::").map(String::from).collect::<Vec<_>>();
    let files = [
        (
            "control.rs".to_string(),
            module("control"),
            text.to_string(),
        ),
        ("state.rs".into(), module("state"), String::new()),
        (
            "recording/mod.rs".into(),
            module("recording"),
            "use crate::state::State;".into(),
        ),
        ("validate/mod.rs".into(), module("validate"), String::new()),
    ];
    let upward = upward_imports(&rows, &files);
    assert_eq!(upward.len(), 4, "{upward:#?}");
    assert!(
        upward.iter().all(|u| u.starts_with("control.rs")),
        "{upward:#?}"
    );
}
