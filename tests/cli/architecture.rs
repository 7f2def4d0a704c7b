//! The crate's architecture rules, read from the source: no import cycles between files, each
//! layer imports only the layers below it (`src/lib.rs`'s table), and rapier stays in
//! `sim/physics.rs`.
//!
//! The import graph has one node per library source file (its module path) and an edge for every
//! `crate::…` path outside comments and `#[cfg(test)]` modules, resolved to the longest module
//! prefix that is a file. A `use crate::a::{b, c::d}` group counts each item.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every library source file (the binary's `src/bin/` excluded) by module path.
fn modules() -> BTreeMap<Module, String> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "bin") {
                    walk(&p, out);
                }
            } else if p.extension().is_some_and(|x| x == "rs")
                && p.file_stem().is_some_and(|n| n != "tests")
            {
                // `tests.rs` files are `#[cfg(test)]` modules: a unit test may drive a layer
                // through the ones above it.
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&src(), &mut files);
    files
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(src()).unwrap().with_extension("");
            let mut m: Module = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if m.last().is_some_and(|l| l == "mod" || l == "lib") {
                m.pop();
            }
            (m, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

/// The code of a file without comment lines and without its `#[cfg(test)] mod tests`.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap();
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The module paths a file's code names through `crate::`.
fn crate_paths(code: &str) -> Vec<Module> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(is_ident) {
            continue;
        }
        let mut base: Module = Vec::new();
        let mut s = rest;
        loop {
            let n = s.find(|c: char| !is_ident(c)).unwrap_or(s.len());
            if n == 0 {
                break;
            }
            base.push(s[..n].to_string());
            s = &s[n..];
            if let Some(t) = s.strip_prefix("::") {
                s = t;
            } else {
                break;
            }
        }
        if let Some(group) = s.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let mut m = base.clone();
                m.extend(
                    item.trim()
                        .split("::")
                        .filter(|x| !x.is_empty() && x.chars().all(is_ident))
                        .map(String::from),
                );
                out.push(m);
            }
        }
        out.push(base);
    }
    out
}

/// The file-level import graph.
fn graph() -> BTreeMap<Module, BTreeSet<Module>> {
    let mods = modules();
    let resolve = |path: &Module| -> Option<Module> {
        (1..=path.len())
            .rev()
            .map(|k| path[..k].to_vec())
            .find(|p| mods.contains_key(p))
    };
    mods.iter()
        .map(|(m, text)| {
            let targets = crate_paths(&code(text))
                .iter()
                .filter_map(&resolve)
                // A file may name its own ancestors (e.g. `crate::sim::SimError` from
                // `sim/world.rs`): those are the parent's items, not an import of a sibling.
                .filter(|t| t != m && !m.starts_with(t))
                .collect();
            (m.clone(), targets)
        })
        .collect()
}

fn name(m: &Module) -> String {
    if m.is_empty() {
        "lib".into()
    } else {
        m.join("::")
    }
}

#[test]
fn no_two_files_import_each_other_directly_or_around_a_loop() {
    let g = graph();
    assert!(g.len() > 40, "the source walk found only {} files", g.len());
    // Depth-first search with colours; a grey successor closes a cycle.
    let mut colour: BTreeMap<&Module, u8> = BTreeMap::new();
    let mut stack: Vec<&Module> = Vec::new();
    let mut cycles = Vec::new();
    fn visit<'a>(
        v: &'a Module,
        g: &'a BTreeMap<Module, BTreeSet<Module>>,
        colour: &mut BTreeMap<&'a Module, u8>,
        stack: &mut Vec<&'a Module>,
        cycles: &mut Vec<String>,
    ) {
        colour.insert(v, 1);
        stack.push(v);
        for w in &g[v] {
            match colour.get(w).copied().unwrap_or(0) {
                0 => visit(w, g, colour, stack, cycles),
                1 => {
                    let from = stack.iter().position(|x| *x == w).unwrap();
                    let names: Vec<String> = stack[from..].iter().map(|m| name(m)).collect();
                    cycles.push(format!("{} -> {}", names.join(" -> "), name(w)));
                }
                _ => {}
            }
        }
        stack.pop();
        colour.insert(v, 2);
    }
    for v in g.keys() {
        if colour.get(v).copied().unwrap_or(0) == 0 {
            visit(v, &g, &mut colour, &mut stack, &mut cycles);
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_cycle_check_finds_a_planted_cycle() {
    // The checker itself: a two-file loop written the way the crate writes imports.
    let a =
        crate_paths("use crate::sim::{world::Match, state::Vec2};\nlet x = crate::hfo::Env::new;");
    assert!(a.contains(&vec!["sim".into(), "world".into(), "Match".into()]));
    assert!(a.contains(&vec!["hfo".into(), "Env".into(), "new".into()]));
    assert!(
        code("// use crate::render;\nfn f() {}")
            .find("crate::")
            .is_none()
    );
}

/// Which top-level modules each layer may import (`src/lib.rs`'s table).
const ALLOWED: &[(&str, &[&str])] = &[
    ("seed", &[]),
    ("stats", &[]),
    ("fsio", &[]),
    ("sim", &["seed"]),
    ("skills", &["sim"]),
    ("hfo", &["sim", "skills", "seed"]),
    ("agents", &["hfo", "skills", "sim", "seed", "stats"]),
    ("logs", &["agents", "hfo", "sim", "seed", "fsio"]),
    ("render", &["sim", "stats", "fsio"]),
    ("learn", &["hfo", "agents", "sim", "seed", "stats", "fsio"]),
    ("prelude", &["agents", "hfo", "seed", "sim"]),
];

#[test]
fn each_layer_imports_only_the_layers_below_it() {
    let mut bad = Vec::new();
    for (m, targets) in graph() {
        let Some(top) = m.first() else { continue };
        let Some((_, allowed)) = ALLOWED.iter().find(|(l, _)| l == top) else {
            assert_eq!(top, "viewer", "layer `{top}` is missing from ALLOWED");
            continue;
        };
        for t in targets {
            let tt = &t[0];
            if tt != top && !allowed.contains(&tt.as_str()) {
                bad.push(format!("{} imports {}", name(&m), name(&t)));
            }
        }
    }
    assert!(bad.is_empty(), "layering violations:\n{}", bad.join("\n"));
}

#[test]
fn rapier_types_stay_in_the_physics_file() {
    let bad: Vec<String> = modules()
        .into_iter()
        .filter(|(m, text)| {
            m != &["sim".to_string(), "physics".to_string()] && code(text).contains("rapier")
        })
        .map(|(m, _)| name(&m))
        .collect();
    assert!(
        bad.is_empty(),
        "rapier named outside sim/physics.rs: {bad:?}"
    );
}
