//! The shape of `src/`, read from its text: no import cycle between the files of
//! `src/run/` or between the top-level modules, each room of `run/` importing only the
//! rooms before it, no function over 100 lines, and no `Result<_, String>` outside the
//! command line (errors are typed until they become messages there).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The rooms of `run/` in the order a case passes through them.
const ROOMS: [&str; 6] = ["plan", "judge", "exec", "runner", "output", "pipeline"];

/// A module path, `["run", "plan", "limits"]` for `src/run/plan/limits.rs`.
type Module = Vec<String>;

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The module a file under `src/` is.
fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut m: Module = rel
        .iter()
        .map(|s| s.to_string_lossy().into_owned())
        .collect();
    if m.last().is_some_and(|s| s == "mod") {
        m.pop();
    }
    m
}

/// The text of a file without its test module and its comments.
fn code(file: &Path) -> String {
    let text = std::fs::read_to_string(file).unwrap();
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap();
    text.lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The module a path names from inside `from` (`crate::run::plan::Plan`,
/// `super::tally::Tally`), as the longest prefix that is one of `files`.
fn resolve(from: &Module, path: &[&str], files: &BTreeSet<Module>) -> Option<Module> {
    let mut p: Module = match *path.first()? {
        "crate" => Vec::new(),
        "super" => from[..from.len().saturating_sub(1)].to_vec(),
        "self" => from.clone(),
        _ => return None,
    };
    let mut rest = &path[1..];
    while rest.first() == Some(&"super") {
        p.pop();
        rest = &rest[1..];
    }
    p.extend(rest.iter().map(|s| s.to_string()));
    (1..=p.len())
        .rev()
        .map(|k| p[..k].to_vec())
        .find(|m| files.contains(m))
}

/// The paths a file's code names: each `use` (a brace group expanded one level) and each
/// `crate::...` path in expressions.
fn named_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for stmt in code.split(';') {
        let Some(at) = stmt.find("use ") else {
            continue;
        };
        if at > 0 && !stmt[..at].ends_with(|c: char| c.is_whitespace() || c == '}') {
            continue;
        }
        let u: String = stmt[at + 4..].split_whitespace().collect();
        let (base, group) = match u.split_once('{') {
            Some((b, g)) => (b.trim_end_matches("::"), Some(g)),
            None => (u.as_str(), None),
        };
        let base: Vec<String> = base.split("::").map(str::to_string).collect();
        match group {
            Some(g) => {
                for item in g.split(',') {
                    let head = item
                        .trim_matches(|c| c == '{' || c == '}')
                        .split("::")
                        .next();
                    if let Some(h) = head.filter(|h| !h.is_empty()) {
                        let mut p = base.clone();
                        p.push(h.to_string());
                        out.push(p);
                    }
                }
            }
            None => out.push(base),
        }
    }
    let mut rest = code;
    while let Some(at) = rest.find("crate::") {
        let tail = &rest[at..];
        let end = tail
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(tail.len());
        out.push(tail[..end].split("::").map(str::to_string).collect());
        rest = &tail[end..];
    }
    out
}

/// Which module imports which, file by file.
fn import_graph() -> BTreeMap<Module, BTreeSet<Module>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files: Vec<PathBuf> = sources(&src);
    let modules: BTreeSet<Module> = files.iter().map(|f| module_of(&src, f)).collect();
    let mut graph = BTreeMap::new();
    for f in &files {
        let m = module_of(&src, f);
        let mut to = BTreeSet::new();
        for p in named_paths(&code(f)) {
            let p: Vec<&str> = p.iter().map(String::as_str).collect();
            if let Some(t) = resolve(&m, &p, &modules) {
                // a module that declares and re-exports its children does not use them
                if t != m && !(t.len() > m.len() && t[..m.len()] == m[..]) {
                    to.insert(t);
                }
            }
        }
        graph.insert(m, to);
    }
    graph
}

/// The strongly connected components of more than one node.
fn cycles(graph: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    // a node is on a cycle with those it reaches and that reach it
    let reach = |from: &Module| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.clone()];
        while let Some(m) = todo.pop() {
            for t in graph.get(&m).into_iter().flatten() {
                if seen.insert(t.clone()) {
                    todo.push(t.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&Module, BTreeSet<Module>> =
        graph.keys().map(|m| (m, reach(m))).collect();
    let mut out: Vec<Vec<Module>> = Vec::new();
    for m in graph.keys() {
        let comp: Vec<Module> = graph
            .keys()
            .filter(|t| *t == m || (reached[m].contains(*t) && reached[*t].contains(m)))
            .cloned()
            .collect();
        if comp.len() > 1 && !out.contains(&comp) {
            out.push(comp);
        }
    }
    out
}

fn names(comps: &[Vec<Module>]) -> Vec<Vec<String>> {
    comps
        .iter()
        .map(|c| c.iter().map(|m| m.join("/")).collect())
        .collect()
}

#[test]
fn no_file_of_run_and_no_top_level_module_is_on_an_import_cycle() {
    let graph = import_graph();
    let run: BTreeMap<Module, BTreeSet<Module>> = graph
        .iter()
        .filter(|(m, _)| m.first().is_some_and(|s| s == "run"))
        .map(|(m, to)| (m.clone(), to.clone()))
        .collect();
    assert!(run.len() > 30, "{} files in run/", run.len());
    assert_eq!(names(&cycles(&run)), Vec::<Vec<String>>::new());
    let mut top: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (m, to) in &graph {
        let Some(head) = m.first() else { continue };
        let entry = top.entry(vec![head.clone()]).or_default();
        entry.extend(
            to.iter()
                .filter_map(|t| t.first())
                .filter(|t| *t != head)
                .map(|t| vec![t.clone()]),
        );
    }
    assert_eq!(names(&cycles(&top)), Vec::<Vec<String>>::new());
}

#[test]
fn each_room_of_run_imports_only_the_rooms_before_it() {
    let room = |m: &Module| {
        (m.len() >= 2 && m[0] == "run")
            .then(|| ROOMS.iter().position(|r| *r == m[1]))
            .flatten()
    };
    let mut later = Vec::new();
    for (m, to) in import_graph() {
        let Some(here) = room(&m) else { continue };
        for t in &to {
            if room(t).is_some_and(|there| there > here) {
                later.push(format!("{} imports {}", m.join("/"), t.join("/")));
            }
        }
    }
    assert!(later.is_empty(), "{later:#?}");
    // every import names its room: none goes through `run`'s re-exports
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/run");
    let mut through = Vec::new();
    for f in sources(&src) {
        for p in named_paths(&code(&f)) {
            let via_reexport =
                p.len() > 2 && p[0] == "crate" && p[1] == "run" && !ROOMS.contains(&p[2].as_str());
            if via_reexport {
                through.push(format!("{}: {}", f.display(), p.join("::")));
            }
        }
    }
    assert!(through.is_empty(), "{through:#?}");
}

/// The functions of a file longer than `max` lines: `(name, line, length)`.
fn long_functions(file: &Path, max: usize) -> Vec<(String, usize, usize)> {
    let text = std::fs::read_to_string(file).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let signature = [
            "fn ",
            "pub fn ",
            "pub(crate) fn ",
            "pub(super) fn ",
            "const fn ",
        ]
        .iter()
        .find_map(|p| trimmed.strip_prefix(p));
        let Some(rest) = signature else {
            i += 1;
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // the body opens at the first line ending in `{` (none: a declaration)
        let Some(open) = (i..lines.len()).find(|&j| {
            let l = lines[j].trim_end();
            l.ends_with('{') || l.ends_with(';')
        }) else {
            break;
        };
        if lines[open].trim_end().ends_with(';') {
            i = open + 1;
            continue;
        }
        let close = (open + 1..lines.len())
            .find(|&j| lines[j] == format!("{indent}}}"))
            .unwrap_or(lines.len() - 1);
        if close - i + 1 > max {
            out.push((name, i + 1, close - i + 1));
        }
        i = close + 1;
    }
    out
}

/// The `Result<T, String>` types a file's code names.
fn stringly_results(code: &str) -> Vec<String> {
    let squashed: String = code.split_whitespace().collect();
    let mut out = Vec::new();
    let mut rest = squashed.as_str();
    while let Some(at) = rest.find("Result<") {
        let tail = &rest[at + 7..];
        // the error type: after the top-level comma, up to the matching `>`
        let mut depth = 0;
        let mut comma = None;
        let mut end = tail.len();
        for (k, c) in tail.char_indices() {
            match c {
                '<' | '(' | '[' => depth += 1,
                '>' | ')' | ']' if depth == 0 => {
                    end = k;
                    break;
                }
                '>' | ')' | ']' => depth -= 1,
                ',' if depth == 0 => comma = Some(k),
                _ => {}
            }
        }
        if comma.is_some_and(|c| &tail[c + 1..end] == "String") {
            out.push(format!("Result<{}>", &tail[..end]));
        }
        rest = tail;
    }
    out
}

#[test]
fn no_function_in_src_is_over_100_lines_and_no_error_is_a_bare_string_outside_cli() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut long = Vec::new();
    let mut stringly = Vec::new();
    for f in sources(&src) {
        let rel = f.strip_prefix(&src).unwrap().display().to_string();
        for (name, line, n) in long_functions(&f, 100) {
            long.push(format!("{rel}:{line} {name}: {n} lines"));
        }
        if rel.starts_with("cli/") {
            continue;
        }
        stringly.extend(
            stringly_results(&code(&f))
                .into_iter()
                .map(|r| format!("{rel}: {r}")),
        );
    }
    assert!(long.is_empty(), "{long:#?}");
    assert!(stringly.is_empty(), "{stringly:#?}");
}

#[test]
fn the_checks_see_what_they_look_for() {
    // the checks read the code as written: a cycle, a long function and a stringly error
    // made up here are found
    let mut graph = BTreeMap::new();
    let m = |s: &str| -> Module { s.split('/').map(str::to_string).collect() };
    graph.insert(m("run/a"), BTreeSet::from([m("run/b")]));
    graph.insert(m("run/b"), BTreeSet::from([m("run/c")]));
    graph.insert(m("run/c"), BTreeSet::from([m("run/a")]));
    graph.insert(m("run/d"), BTreeSet::from([m("run/a")]));
    assert_eq!(
        names(&cycles(&graph)),
        vec![vec!["run/a", "run/b", "run/c"]]
    );
    let dir = std::env::temp_dir().join(format!("testbench-arch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("long.rs");
    let body: String = (0..120).map(|i| format!("    let x{i} = {i};\n")).collect();
    std::fs::write(
        &file,
        format!("pub fn long() {{\n{body}}}\n\nfn short() {{}}\n"),
    )
    .unwrap();
    assert_eq!(long_functions(&file, 100), vec![("long".into(), 1, 122)]);
    let paths =
        named_paths("use super::{tally::Tally, verdict};\nlet x = crate::run::plan::Plan::new;");
    assert!(
        paths.contains(&vec!["super".into(), "tally".into()]),
        "{paths:?}"
    );
    assert!(
        paths.contains(&vec!["super".into(), "verdict".into()]),
        "{paths:?}"
    );
    assert!(paths.contains(&m("crate/run/plan/Plan/new")), "{paths:?}");
    assert_eq!(
        stringly_results(
            "fn f() -> Result<(), String> {}\nfn g() -> Result<Vec<(u8, String)>, E> {}"
        ),
        vec!["Result<(),String>"]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
