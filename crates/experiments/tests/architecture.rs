//! The codebase's shape, checked on every crate's sources: no module imports, directly or
//! through others, a module that imports it back; no source file over 600 lines; no function
//! over 120 lines outside tests.
//!
//! A module is a source file. Its imports are every path it names through `crate::`, `super::`
//! or `self::` (in `use` trees, re-exports included, and inline), resolved to the deepest module
//! file the path reaches. Declaring a child (`mod x;`) is not an import.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_FILE_LINES: usize = 600;
const MAX_FUNCTION_LINES: usize = 120;

fn crates() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// A library file's module path inside its crate (`runfile/validate.rs` is `runfile::validate`,
/// `runfile/mod.rs` is `runfile`, `lib.rs` the root).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The text before the first `#[cfg(test)]` line: the file without its inline tests.
fn without_tests(text: &str) -> &str {
    text.find("\n#[cfg(test)]").map_or(text, |i| &text[..i])
}

/// Drops `//` comments (doc comments included) line by line.
fn code_only(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) if !l[..i].contains('"') => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Expands a `use` tree (`crate::{a::{b, c}, d as e}`) into its paths.
fn expand(tree: &str) -> Vec<String> {
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    fn go(prefix: &str, t: &str, out: &mut Vec<String>) {
        match t.find('{') {
            None => {
                // Whitespace is gone, so `W as V` reads `WasV`: the alias does not change the
                // module the path reaches, which is all that counts here.
                out.push(format!("{prefix}{t}"));
            }
            Some(open) => {
                let head = &t[..open];
                let inner = &t[open + 1..t.len() - 1];
                let mut depth = 0;
                let mut start = 0;
                for (i, c) in inner.char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => depth -= 1,
                        ',' if depth == 0 => {
                            go(&format!("{prefix}{head}"), &inner[start..i], out);
                            start = i + 1;
                        }
                        _ => {}
                    }
                }
                if start < inner.len() {
                    go(&format!("{prefix}{head}"), &inner[start..], out);
                }
            }
        }
    }
    let mut out = Vec::new();
    go("", &tree, &mut out);
    out
}

/// Every module path the code names: `use` trees (re-exports included) and inline paths from
/// `crate::` or `super::`.
fn named_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    // `use` trees, possibly over several lines.
    for (i, _) in code.match_indices("use ") {
        if code[..i]
            .chars()
            .last()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
        {
            continue;
        }
        let rest = &code[i + 4..];
        if let Some(end) = rest.find(';') {
            out.extend(expand(&rest[..end]));
        }
    }
    // Inline paths.
    for prefix in ["crate::", "super::"] {
        for (i, _) in code.match_indices(prefix) {
            let before = code[..i].chars().last();
            let tail = &code[i..];
            let len = tail
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(tail.len());
            let path = tail[..len].trim_end_matches(':');
            if !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') && path.contains("::") {
                out.push(path.to_string());
            }
        }
    }
    out
}

/// The deepest existing module a path named in module `here` reaches; `None` for a path
/// outside the crate (another crate, `std`). A path may start at the crate (`crate::`), the
/// parent (`super::`), the module itself (`self::`) or one of its children.
fn resolve(here: &[String], path: &str, modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let mut parts = path.split("::").filter(|p| !p.is_empty()).peekable();
    let mut at: Vec<String> = match *parts.peek()? {
        "crate" => Vec::new(),
        "self" => here.to_vec(),
        "super" => here.to_vec(),
        child => {
            let mut m = here.to_vec();
            m.push(child.to_string());
            if !modules.contains(&m) {
                return None;
            }
            here.to_vec()
        }
    };
    if matches!(parts.peek(), Some(&("crate" | "self"))) {
        parts.next();
    }
    for p in parts {
        if p == "super" {
            at.pop()?;
            continue;
        }
        let mut next = at.clone();
        next.push(p.to_string());
        if modules.contains(&next) {
            at = next;
        } else {
            break;
        }
    }
    Some(at)
}

/// Every cycle through each module of a graph: the module, the modules it imports in turn, and
/// the module again.
fn find_cycles(edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    let mut found = Vec::new();
    for start in edges.keys() {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((m, trail)) = stack.pop() {
            for next in edges.get(&m).into_iter().flatten() {
                if next == start {
                    let mut cycle = trail.clone();
                    cycle.push(next.clone());
                    found.push(cycle);
                } else if seen.insert(next.clone()) {
                    let mut t = trail.clone();
                    t.push(next.clone());
                    stack.push((next.clone(), t));
                }
            }
        }
    }
    found
}

/// The import graph of one crate's library files.
fn import_graph(krate: &str) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let src = crates().join(krate).join("src");
    let files: Vec<PathBuf> = sources(&src).into_iter().filter(|f| !f.ends_with("main.rs")).collect();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for f in &files {
        let here = module_of(&src, f);
        let text = std::fs::read_to_string(f).unwrap();
        let code = code_only(without_tests(&text));
        for p in named_paths(&code) {
            if let Some(to) = resolve(&here, &p, &modules) {
                if to != here {
                    edges.entry(here.clone()).or_default().insert(to);
                }
            }
        }
    }
    edges
}

fn name(m: &[String]) -> String {
    if m.is_empty() {
        "(root)".into()
    } else {
        m.join("::")
    }
}

#[test]
fn no_module_imports_a_module_that_imports_it_back() {
    let mut shown = Vec::new();
    for krate in ["model", "optim", "experiments"] {
        let graph = import_graph(krate);
        assert!(graph.len() > 5, "{krate}: the graph has edges to check");
        for cycle in find_cycles(&graph) {
            shown.push(format!(
                "{krate}: {}",
                cycle.iter().map(|m| name(m)).collect::<Vec<_>>().join(" -> ")
            ));
        }
    }
    assert!(shown.is_empty(), "import cycles:\n{}", shown.join("\n"));
}

#[test]
fn the_cycle_check_resolves_paths_and_sees_a_cycle() {
    let m = |s: &str| -> Vec<String> { s.split("::").filter(|p| !p.is_empty()).map(String::from).collect() };
    let modules: BTreeSet<Vec<String>> = ["", "a", "b", "b::c"].iter().map(|s| m(s)).collect();
    let targets = |here: &str, code: &str| -> BTreeSet<Vec<String>> {
        named_paths(&code_only(code))
            .iter()
            .filter_map(|p| resolve(&m(here), p, &modules))
            .collect()
    };
    // Use trees, aliases, inline paths, children, parents; comments and other crates ignored.
    assert_eq!(
        targets("a", "use crate::{b::X, b::c::{Z, W as V}};\nfn f() { crate::b::g(); }"),
        [m("b"), m("b::c")].into_iter().collect()
    );
    assert_eq!(
        targets("b", "pub use c::Z;\nuse super::a::Y;"),
        [m("b::c"), m("a")].into_iter().collect()
    );
    assert_eq!(
        targets("b::c", "use super::super::a::Y;"),
        [m("a")].into_iter().collect()
    );
    assert!(targets("a", "// use crate::b::X;\nuse std::fmt;\nuse nalgebra::DVector;").is_empty());
    // A cycle b -> b::c -> b is found, and only that one.
    let mut edges = BTreeMap::new();
    edges.insert(m("a"), [m("b")].into_iter().collect::<BTreeSet<_>>());
    edges.insert(m("b"), [m("b::c")].into_iter().collect());
    edges.insert(m("b::c"), [m("b")].into_iter().collect());
    let cycles = find_cycles(&edges);
    assert_eq!(
        cycles,
        vec![vec![m("b"), m("b::c"), m("b")], vec![m("b::c"), m("b"), m("b::c")]]
    );
}

/// Every library and binary source file of the workspace's crates (integration tests aside).
fn library_files() -> Vec<PathBuf> {
    ["model", "optim", "experiments"]
        .iter()
        .flat_map(|k| sources(&crates().join(k).join("src")))
        .collect()
}

#[test]
fn no_source_file_is_over_600_lines() {
    let long: Vec<String> = library_files()
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (n > MAX_FILE_LINES).then(|| format!("{} has {n} lines", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "{}", long.join("\n"));
}

/// `(name, first line, lines)` of every function in `code` (brace-matched from its signature).
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let t = lines[i].trim_start();
        let sig = [
            "fn ",
            "pub fn ",
            "pub(crate) fn ",
            "pub(super) fn ",
            "const fn ",
            "pub const fn ",
        ]
        .iter()
        .find_map(|p| t.strip_prefix(p));
        let Some(rest) = sig else {
            i += 1;
            continue;
        };
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let (mut depth, mut opened, mut j) = (0i64, false, i);
        while j < lines.len() {
            for c in lines[j].chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if (opened && depth <= 0) || (!opened && lines[j].trim_end().ends_with(';')) {
                break;
            }
            j += 1;
        }
        if opened {
            out.push((name, i + 1, j - i + 1));
        }
        i = j + 1;
    }
    out
}

#[test]
fn no_function_is_over_120_lines_outside_tests() {
    let mut long = Vec::new();
    for f in library_files().iter().filter(|f| !f.ends_with("tests.rs")) {
        let text = std::fs::read_to_string(f).unwrap();
        for (name, line, n) in functions(without_tests(&text)) {
            if n > MAX_FUNCTION_LINES {
                long.push(format!("{}:{line} fn {name} has {n} lines", f.display()));
            }
        }
    }
    assert!(long.is_empty(), "{}", long.join("\n"));
    // The counter itself, on a known function.
    let sample = "fn f() {\n    let s = 1;\n    if s > 0 {\n        g();\n    }\n}\nfn g() {}\n";
    assert_eq!(
        functions(sample),
        vec![("f".to_string(), 1, 6), ("g".to_string(), 7, 1)]
    );
}

/// The folder of the timing closures: each closure's module and the registry that maps the run
/// file's `timing` to it.
const CLOSURES: &str = "optim/src/gait/closure";

/// The lines of `code` that name a timing closure's variant (`Timing::Periodic(..)`, a pattern
/// or a constructor) or compare a `timing` with `==`/`!=`: asking a closure by its name instead
/// of its behaviour.
fn closure_matches(code: &str) -> Vec<String> {
    code.lines()
        .filter(|l| {
            let variant = l.match_indices("Timing::").any(|(i, _)| {
                l[i + "Timing::".len()..]
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_uppercase())
            });
            variant || l.contains("timing ==") || l.contains("timing !=")
        })
        .map(|l| l.trim().to_string())
        .collect()
}

#[test]
fn closures_are_matched_on_only_in_their_own_modules_and_the_registry() {
    let mut found = Vec::new();
    for f in library_files().iter().filter(|f| !f.ends_with("tests.rs")) {
        let rel = f.strip_prefix(crates()).unwrap().to_string_lossy().replace('\\', "/");
        let in_closures = rel.starts_with(CLOSURES);
        if in_closures && rel.ends_with("registry.rs") {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for line in closure_matches(&code_only(without_tests(&text))) {
            found.push(format!("{rel}: {line}"));
        }
    }
    assert!(
        found.is_empty(),
        "closures named outside {CLOSURES}/registry.rs (ask the closure instead):\n{}",
        found.join("\n")
    );
    // The check itself, on the forms it must catch and the ones it must let pass.
    let caught = closure_matches(
        "if r.timing == x {}\nmatch t { Timing::Periodic(_) => 1 }\nlet t = Timing::HipTravel(HipTravel);\nlet c = t.closure();\nuse gait::Timing::{self};",
    );
    assert_eq!(caught.len(), 3, "{caught:?}");
    // The registry does map each closure.
    let registry = std::fs::read_to_string(crates().join(CLOSURES).join("registry.rs")).unwrap();
    assert!(closure_matches(&registry).len() >= 4);
}

#[test]
fn the_gait_problem_holds_no_interior_mutability() {
    let problem = std::fs::read_to_string(crates().join("optim/src/gait/problem.rs")).unwrap();
    let code = code_only(without_tests(&problem));
    let cells: Vec<&str> = code
        .lines()
        .filter(|l| l.contains("Cell<") || l.contains("RefCell") || l.contains("Mutex<"))
        .collect();
    assert!(
        cells.is_empty(),
        "interior mutability in gait/problem.rs:\n{}",
        cells.join("\n")
    );
}
