//! The layers of gait-runs and of the binary over it, read from the source tree.
//!
//! `src/` holds one directory a layer, lowest first: `runner` (the levels' loop, run
//! directories, presets' core, data, the fall module), `eval` (the trials harness,
//! replays' frames, the baseline, the paper's numbers, the randomised pose check),
//! `levels` (each level, its preset table and its run), `gaits` (the gaits by name
//! over every level, walkers' cycles, the robustness table) and `report` (the
//! report, its HTML, `reproduce`). A file names what it uses from another file by
//! its `crate::LAYER::FILE::` path; these tests read those paths and refuse an
//! import from a lower layer to a higher one, a circle of more than two files, and
//! a path that stops at a layer's `mod.rs` (whose re-exports are for other crates).
//! `lib.rs` is the facade and may name anything.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first.
const LAYERS: [&str; 5] = ["runner", "eval", "levels", "gaits", "report"];

/// The crates under the facade: the binary names none of them.
const LOWER_CRATES: [&str; 6] = [
    "gait-sim",
    "gait-tasks",
    "gait-robot",
    "gait-learn",
    "gait-env",
    "gait-walk",
];

/// A source file of the crate: its module path (`["levels", "walk"]`) and its text
/// without comments.
struct Source {
    module: Vec<String>,
    text: String,
}

fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`, with its module path relative to `src`.
fn sources(src: &Path) -> Vec<Source> {
    let mut out = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(src).unwrap().with_extension("");
                let mut module: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                if module.last().is_some_and(|m| m == "mod" || m == "lib") {
                    module.pop();
                }
                let text = strip_comments(&std::fs::read_to_string(&path).unwrap());
                out.push(Source { module, text });
            }
        }
    }
    out
}

/// The text without `//` comments (doc comments included: a doc link is not an
/// import) and without string literals' contents.
fn strip_comments(text: &str) -> String {
    text.lines()
        .map(|line| {
            let mut kept = String::new();
            let mut in_string = false;
            let mut chars = line.chars().peekable();
            while let Some(c) = chars.next() {
                match c {
                    '\'' if !in_string && chars.peek() == Some(&'"') => {
                        chars.next(); // the character literal '"'
                    }
                    '"' => {
                        in_string = !in_string;
                        kept.push(c);
                    }
                    '\\' if in_string => {
                        chars.next();
                    }
                    '/' if !in_string && chars.peek() == Some(&'/') => break,
                    _ if in_string => {}
                    _ => kept.push(c),
                }
            }
            kept
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every path the text names from `crate::`, braces expanded
/// (`crate::a::{b, c::D}` gives `a::b` and `a::c::D`).
fn crate_paths(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("crate::") {
        let before = rest[..at].chars().next_back();
        rest = &rest[at + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // `gait_runs::crate_x`, not a path from this crate
        }
        let (paths, _) = parse_tree(rest);
        out.extend(paths);
    }
    out
}

/// Parses a use tree at the start of `s`: its paths and the bytes it took.
fn parse_tree(s: &str) -> (Vec<Vec<String>>, usize) {
    let bytes = s.as_bytes();
    let mut i = 0;
    let mut prefix = Vec::new();
    loop {
        if bytes.get(i) == Some(&b'{') {
            i += 1;
            let mut paths = Vec::new();
            loop {
                while bytes
                    .get(i)
                    .is_some_and(|b| b.is_ascii_whitespace() || *b == b',')
                {
                    i += 1;
                }
                if bytes.get(i).is_none_or(|b| *b == b'}') {
                    i += 1;
                    break;
                }
                let (inner, took) = parse_tree(&s[i..]);
                if took == 0 {
                    i += 1;
                    continue;
                }
                i += took;
                for p in inner {
                    let mut full = prefix.clone();
                    full.extend(p);
                    paths.push(full);
                }
                // skip `as name`
                while bytes
                    .get(i)
                    .is_some_and(|b| *b != b',' && *b != b'}' && *b != b'{')
                {
                    i += 1;
                }
            }
            return (paths, i);
        }
        let start = i;
        while bytes
            .get(i)
            .is_some_and(|b| b.is_ascii_alphanumeric() || *b == b'_')
        {
            i += 1;
        }
        if i == start {
            return (
                if prefix.is_empty() {
                    vec![]
                } else {
                    vec![prefix]
                },
                i,
            );
        }
        prefix.push(s[start..i].to_owned());
        if s[i..].starts_with("::") {
            i += 2;
        } else {
            return (vec![prefix], i);
        }
    }
}

/// The imports of each file, as the files they reach (by module path), and the paths
/// that stop at a layer's `mod.rs`.
type Graph = BTreeMap<String, BTreeSet<String>>;

fn graph(sources: &[Source]) -> (Graph, Vec<String>) {
    let files: BTreeSet<Vec<String>> = sources.iter().map(|s| s.module.clone()).collect();
    let mut edges = Graph::new();
    let mut vague = Vec::new();
    for source in sources.iter().filter(|s| !s.module.is_empty()) {
        let from = source.module.join("::");
        let entry = edges.entry(from.clone()).or_default();
        for path in crate_paths(&source.text) {
            // the longest prefix of the path that is a file of the crate
            let Some(to) = (1..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|p| files.contains(p))
            else {
                continue;
            };
            let file_is_a_layer = to.len() == 1 && LAYERS.contains(&to[0].as_str());
            if file_is_a_layer && source.module.len() > 1 {
                vague.push(format!("{from} names crate::{}", path.join("::")));
            }
            if to != source.module && source.module.len() > 1 {
                entry.insert(to.join("::"));
            }
        }
    }
    (edges, vague)
}

fn layer_of(module: &str) -> Option<usize> {
    let top = module.split("::").next()?;
    LAYERS.iter().position(|l| *l == top)
}

/// Strongly connected components (Tarjan) of more than two files.
fn circles(edges: &Graph) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        edges: &'a Graph,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a str) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            self.on_stack.insert(v);
            for w in self.edges.get(v).into_iter().flatten() {
                let w = w.as_str();
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if self.on_stack.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut component = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on_stack.remove(w);
                    component.push(w.to_owned());
                    if w == v {
                        break;
                    }
                }
                if component.len() > 2 {
                    component.sort();
                    self.found.push(component);
                }
            }
        }
    }
    let mut t = Tarjan {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    t.found
}

fn src_graph() -> (Graph, Vec<String>) {
    graph(&sources(&manifest_dir().join("src")))
}

#[test]
fn every_file_lives_in_a_layer() {
    let strays: Vec<String> = sources(&manifest_dir().join("src"))
        .into_iter()
        .filter(|s| !s.module.is_empty() && layer_of(&s.module.join("::")).is_none())
        .map(|s| s.module.join("::"))
        .collect();
    assert!(
        strays.is_empty(),
        "files outside the layers {LAYERS:?}: {strays:?}"
    );
}

#[test]
fn no_file_imports_from_a_higher_layer() {
    let (edges, _) = src_graph();
    let mut upward = Vec::new();
    for (from, tos) in &edges {
        for to in tos {
            if let (Some(a), Some(b)) = (layer_of(from), layer_of(to))
                && b > a
            {
                upward.push(format!("{from} -> {to}"));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports up the layers {LAYERS:?}:\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_circle_of_more_than_two_files() {
    let (edges, _) = src_graph();
    let found = circles(&edges);
    assert!(found.is_empty(), "import circles: {found:?}");
}

#[test]
fn a_file_names_the_file_it_imports_not_a_layer() {
    let (_, vague) = src_graph();
    assert!(
        vague.is_empty(),
        "paths that stop at a layer:\n{}",
        vague.join("\n")
    );
}

#[test]
fn the_checks_see_an_upward_import_and_a_circle() {
    let file = |module: &str, text: &str| Source {
        module: module.split("::").map(str::to_owned).collect(),
        text: strip_comments(text),
    };
    let sources = [
        file(
            "runner::a",
            "use crate::levels::b::{X, y::Z};\n// crate::report::c\n",
        ),
        file(
            "levels::b",
            "use crate::runner::a; fn f() { crate::levels::c::g() }",
        ),
        file("levels::c", "use crate::levels::d::H;"),
        file(
            "levels::d",
            "use crate::levels::b::X; use crate::eval::Gait;",
        ),
        file("eval", ""),
    ];
    let (edges, vague) = graph(&sources);
    assert_eq!(
        edges["runner::a"],
        BTreeSet::from(["levels::b".to_owned()]),
        "the comment is no import"
    );
    assert_eq!(circles(&edges).len(), 1);
    assert_eq!(vague, ["levels::d names crate::eval::Gait"]);
}

#[test]
fn the_binary_and_the_python_extension_name_only_the_facade() {
    for front in ["gaitlab", "gaitlab-py"] {
        names_only_the_facade(front);
    }
}

/// Refuses a lower crate in `crates/FRONT`'s manifest or a path into one in its
/// sources.
fn names_only_the_facade(front: &str) {
    let dir = manifest_dir().join("..").join(front);
    let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    let manifest: toml::Table = toml::from_str(&manifest).unwrap();
    for table in ["dependencies", "dev-dependencies"] {
        let Some(deps) = manifest.get(table).and_then(|t| t.as_table()) else {
            continue;
        };
        for lower in LOWER_CRATES {
            assert!(
                !deps.contains_key(lower),
                "crates/{front}'s [{table}] names {lower}: it uses gait-runs only"
            );
        }
    }
    let mut stack: Vec<PathBuf> = ["src", "tests"]
        .iter()
        .map(|d| dir.join(d))
        .filter(|d| d.is_dir())
        .collect();
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = strip_comments(&std::fs::read_to_string(&path).unwrap());
                for lower in LOWER_CRATES {
                    let name = format!("{}::", lower.replace('-', "_"));
                    assert!(
                        !text.contains(&name),
                        "{} names {name}: it uses gait-runs only",
                        path.display()
                    );
                }
            }
        }
    }
}
