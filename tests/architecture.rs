//! The house rules of ARCHITECTURE.md, checked on the source: each layer imports only the layers
//! below it (sim, data, nn, task, algo, eval, experiment, report, wasm, bin, in that order), no two files import each
//! other in a circle, and no source file is longer than 450 lines before its unit tests.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first; a layer may import only layers of a lower rank (and itself).
const RANK: [(&str, usize); 11] = [
    ("sim", 0),
    ("rts", 0),
    ("data", 1),
    ("nn", 2),
    ("task", 3),
    ("algo", 4),
    ("eval", 5),
    ("experiment", 6),
    ("report", 7),
    ("wasm", 8),
    ("bin", 9),
];
const MAX_LINES: usize = 450;

fn rank(layer: &str) -> Option<usize> {
    RANK.iter().find(|(n, _)| *n == layer).map(|(_, r)| *r)
}

/// A source file as a module path (`["sim", "env"]`), with its text before anything test-only
/// (`body`, whose imports the layering reads) and its length before its unit-test module.
struct Source {
    module: Vec<String>,
    path: PathBuf,
    body: String,
    lines: usize,
}

/// Where a file's unit-test module starts: the first `#[cfg(test)]` followed by a `mod` item
/// (a `#[cfg(test)]` on a helper method does not end the file's code).
fn test_module_start(text: &str) -> Option<usize> {
    text.match_indices("#[cfg(test)]")
        .map(|(i, _)| i)
        .find(|&i| {
            let rest = text[i + "#[cfg(test)]".len()..].trim_start();
            let rest = rest
                .strip_prefix("pub(crate) ")
                .or_else(|| rest.strip_prefix("pub "))
                .unwrap_or(rest);
            rest.starts_with("mod ")
        })
}

fn sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel = p.strip_prefix(&root).unwrap();
            let mut module: Vec<String> = rel
                .iter()
                .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
                .collect();
            if module.first().is_some_and(|m| m == "bin") {
                module = vec!["bin".into(), module[1..].join("/")];
            } else if module.last().is_some_and(|m| m == "mod" || m == "lib") {
                module.pop();
            }
            let text = std::fs::read_to_string(&p).unwrap();
            let lines = text[..test_module_start(&text).unwrap_or(text.len())]
                .lines()
                .count();
            let body = match text.find("#[cfg(test)]") {
                Some(i) => text[..i].to_string(),
                None => text,
            };
            out.push(Source {
                module,
                path: p,
                body,
                lines,
            });
        }
    }
    out.sort_by(|a, b| a.module.cmp(&b.module));
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Every path that starts with `crate::`, `triple_gail::` or `super::` in `text`, with brace groups
/// expanded: `use super::{a, b::c}` gives `super::a` and `super::b::c`.
fn paths(text: &str) -> Vec<Vec<String>> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts = ["crate::", "triple_gail::", "super::"]
            .iter()
            .find(|s| chars[i..].iter().take(s.len()).copied().eq(s.chars()));
        let boundary = i == 0 || !is_ident(chars[i - 1]) && chars[i - 1] != ':';
        match starts {
            Some(_) if boundary => {
                let (mut ps, end) = parse_path(&chars, i);
                out.append(&mut ps);
                i = end.max(i + 1);
            }
            _ => i += 1,
        }
    }
    out
}

/// Parse `a::b::{c, d::e}` from `i`; the expanded paths and where parsing stopped.
fn parse_path(c: &[char], mut i: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    loop {
        let s = i;
        while i < c.len() && is_ident(c[i]) {
            i += 1;
        }
        if i == s {
            break;
        }
        prefix.push(c[s..i].iter().collect::<String>());
        if c[i..].starts_with(&[':', ':']) {
            i += 2;
            if c.get(i) == Some(&'{') {
                i += 1;
                let mut out = Vec::new();
                loop {
                    while i < c.len() && (c[i].is_whitespace() || c[i] == ',') {
                        i += 1;
                    }
                    if i >= c.len() || c[i] == '}' {
                        break;
                    }
                    let (tails, end) = parse_path(c, i);
                    for t in tails {
                        out.push(prefix.iter().cloned().chain(t).collect());
                    }
                    i = end.max(i + 1);
                    // skip an `as name`
                    while i < c.len() && c[i] != ',' && c[i] != '}' {
                        i += 1;
                    }
                }
                return (out, i + 1);
            }
        } else {
            break;
        }
    }
    (vec![prefix], i)
}

/// The module tree and the re-exports of each module (`pub use child::Item`).
struct Tree {
    modules: BTreeSet<Vec<String>>,
    reexports: BTreeMap<(Vec<String>, String), Vec<String>>,
}

impl Tree {
    fn new(src: &[Source]) -> Tree {
        let modules: BTreeSet<Vec<String>> = src.iter().map(|s| s.module.clone()).collect();
        let mut reexports = BTreeMap::new();
        for s in src {
            for line in s
                .body
                .lines()
                .filter(|l| l.trim_start().starts_with("pub use "))
            {
                let rest = line.trim_start().trim_start_matches("pub use ");
                let rest = rest.trim_start_matches("self::");
                let (mut ps, _) = parse_path(&rest.chars().collect::<Vec<_>>(), 0);
                for p in ps.drain(..) {
                    let (item, child) = (p.last().cloned().unwrap_or_default(), &p[..1]);
                    let mut target = s.module.clone();
                    target.extend(child.iter().cloned());
                    if modules.contains(&target) {
                        reexports.insert((s.module.clone(), item), target);
                    }
                }
            }
        }
        Tree { modules, reexports }
    }

    /// The file a path points into, from the file of `from`.
    fn resolve(&self, from: &[String], path: &[String]) -> Option<Vec<String>> {
        let mut cur: Vec<String> = match path.first()?.as_str() {
            "crate" | "triple_gail" => Vec::new(),
            "super" => {
                let mut m = from.to_vec();
                m.pop();
                m
            }
            _ => return None,
        };
        let mut rest = &path[1..];
        while rest.first().is_some_and(|s| s == "super") {
            cur.pop();
            rest = &rest[1..];
        }
        for seg in rest {
            let mut next = cur.clone();
            next.push(seg.clone());
            if self.modules.contains(&next) {
                cur = next;
            } else if let Some(t) = self.reexports.get(&(cur.clone(), seg.clone())) {
                return Some(t.clone());
            } else {
                break;
            }
        }
        Some(cur)
    }
}

/// `from -> to` file imports (a file's own module and its parents' re-export hubs excluded).
fn imports(src: &[Source]) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let tree = Tree::new(src);
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for s in src {
        let mut from = s.module.clone();
        if from.first().is_some_and(|m| m == "bin") {
            from = vec!["bin".into(), "main".into()];
        }
        let set = edges.entry(s.module.clone()).or_default();
        for p in paths(&s.body) {
            if let Some(to) = tree.resolve(&from, &p) {
                if to != s.module && !to.is_empty() {
                    set.insert(to);
                }
            }
        }
    }
    edges
}

#[test]
fn lower_layers_never_import_higher_ones() {
    let src = sources();
    let mut bad = Vec::new();
    for (from, tos) in imports(&src) {
        let Some(rf) = from.first().and_then(|l| rank(l)) else {
            continue;
        };
        for to in tos {
            let Some(rt) = to.first().and_then(|l| rank(l)) else {
                continue;
            };
            if to[0] != from[0] && rt >= rf {
                bad.push(format!("{} imports {}", from.join("::"), to.join("::")));
            }
        }
    }
    assert!(bad.is_empty(), "layering violations:\n{}", bad.join("\n"));
    // the check sees real imports: the trainer uses the task trait, the CLI the trainer
    let e = imports(&src);
    assert!(e[&vec!["algo".to_string(), "trainer".into()]].contains(&vec!["task".to_string()]));
    assert!(e[&vec!["sim".to_string(), "env".into()]]
        .contains(&vec!["sim".to_string(), "config".into()]));
}

#[test]
fn no_files_import_each_other_in_a_circle() {
    let src = sources();
    // re-export hubs (mod.rs) import their children by definition; leave them out
    let hubs: BTreeSet<Vec<String>> = src
        .iter()
        .filter(|s| s.path.ends_with("mod.rs") || s.path.ends_with("lib.rs"))
        .map(|s| s.module.clone())
        .collect();
    let edges: BTreeMap<_, BTreeSet<_>> = imports(&src)
        .into_iter()
        .filter(|(f, _)| !hubs.contains(f))
        .map(|(f, t)| (f, t.into_iter().filter(|m| !hubs.contains(m)).collect()))
        .collect();
    // depth-first search for a back edge
    fn visit(
        m: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<String>> {
        state.insert(m.clone(), 1);
        stack.push(m.clone());
        for n in edges.get(m).into_iter().flatten() {
            match state.get(n) {
                Some(1) => {
                    let at = stack.iter().position(|x| x == n).unwrap();
                    let mut c: Vec<String> = stack[at..].iter().map(|x| x.join("::")).collect();
                    c.push(n.join("::"));
                    return Some(c);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(n, edges, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(m.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in edges.keys() {
        if !state.contains_key(m) {
            let cycle = visit(m, &edges, &mut state, &mut Vec::new());
            assert!(
                cycle.is_none(),
                "import circle: {}",
                cycle.unwrap().join(" -> ")
            );
        }
    }
    // and circles are found where they exist
    let mut toy = BTreeMap::new();
    let (a, b) = (vec!["a".to_string()], vec!["b".to_string()]);
    toy.insert(a.clone(), BTreeSet::from([b.clone()]));
    toy.insert(b, BTreeSet::from([a.clone()]));
    assert!(visit(&a, &toy, &mut BTreeMap::new(), &mut Vec::new()).is_some());
}

#[test]
fn source_files_stay_readable_in_one_sitting() {
    let long: Vec<String> = sources()
        .iter()
        .filter(|s| !s.path.ends_with("tests.rs"))
        .filter_map(|s| {
            let n = s.lines;
            (n > MAX_LINES).then(|| format!("{} has {n} lines", s.path.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "split these by concept:\n{}",
        long.join("\n")
    );
}

/// `Device::default()` prefers any compiled-in GPU backend and obeys `BURN_DEVICE`; every device
/// comes from `nn::Compute`, so the CPU stays the default in a build with the `gpu` feature.
#[test]
fn devices_come_from_compute_never_from_burns_default() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let offenders: Vec<String> = sources()
        .iter()
        .filter(|s| s.path != root.join("nn/compute.rs"))
        .filter_map(|s| {
            let text = std::fs::read_to_string(&s.path).unwrap();
            text.contains("Device::default()")
                .then(|| s.path.display().to_string())
        })
        .collect();
    assert!(
        offenders.is_empty(),
        "use nn::Compute::device (or Device::flex() in tests):\n{}",
        offenders.join("\n")
    );
}

#[test]
fn the_path_parser_expands_groups() {
    let p = paths(
        "use super::{bc, gail::{a, b as c}};\nlet x = crate::sim::DT; // triple_gail::eval::x",
    );
    let s: Vec<String> = p.iter().map(|v| v.join("::")).collect();
    assert_eq!(
        s,
        [
            "super::bc",
            "super::gail::a",
            "super::gail::b",
            "crate::sim::DT",
            "triple_gail::eval::x"
        ]
    );
}

#[test]
fn the_size_guard_counts_up_to_the_test_module_not_a_test_only_method() {
    let text =
        "fn a() {}\n#[cfg(test)]\npub(crate) fn nets() {}\nfn b() {}\n#[cfg(test)]\nmod tests {}\n";
    let i = test_module_start(text).unwrap();
    assert_eq!(text[..i].lines().count(), 4);
    assert_eq!(test_module_start("#[cfg(test)]\nfn only() {}\n"), None);
}
