//! The module graph of the crate has no cycle, and each layer imports only
//! the layers below it: the paper's models know nothing of physics, the
//! physics nothing of the PER, the report nothing of the simulation.
//!
//! The graph is read from the source: every `crate::<module>` path in a
//! module's files is an edge (doc comments and `//` comments excluded).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level modules and the modules each may use. Anything else is a
/// layering error; the order of this list is a topological order.
const ALLOWED: &[(&str, &[&str])] = &[
    ("format", &[]),
    ("kinematics", &[]),
    ("trace", &[]),
    ("estimate", &["kinematics", "trace"]),
    ("physics", &["kinematics", "trace"]),
    ("analysis", &["estimate", "kinematics", "trace"]),
    ("scenario", &["estimate", "kinematics", "physics"]),
    ("log", &["kinematics", "scenario", "trace"]),
    (
        "error",
        &["analysis", "kinematics", "log", "physics", "scenario"],
    ),
    (
        "report",
        &[
            "analysis",
            "error",
            "estimate",
            "format",
            "kinematics",
            "scenario",
            "trace",
        ],
    ),
    (
        "pipeline",
        &[
            "analysis",
            "error",
            "estimate",
            "format",
            "kinematics",
            "physics",
            "report",
            "scenario",
            "trace",
        ],
    ),
    (
        "measured",
        &[
            "analysis",
            "error",
            "format",
            "kinematics",
            "log",
            "physics",
            "pipeline",
            "report",
            "scenario",
            "trace",
        ],
    ),
    (
        "sweep",
        &[
            "error", "format", "physics", "pipeline", "report", "scenario", "trace",
        ],
    ),
    (
        "rank",
        &[
            "analysis",
            "error",
            "format",
            "kinematics",
            "physics",
            "pipeline",
            "report",
            "scenario",
        ],
    ),
    (
        "validate",
        &[
            "analysis",
            "error",
            "estimate",
            "format",
            "kinematics",
            "log",
            "measured",
            "physics",
            "pipeline",
            "report",
            "scenario",
        ],
    ),
    (
        "cli",
        &[
            "error",
            "estimate",
            "format",
            "kinematics",
            "log",
            "measured",
            "pipeline",
            "report",
            "physics",
            "rank",
            "scenario",
            "sweep",
            "validate",
        ],
    ),
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules that the code of `module` names.
fn uses(src: &Path, module: &str) -> BTreeSet<String> {
    let mut files = Vec::new();
    let dir = src.join(module);
    if dir.is_dir() {
        rust_files(&dir, &mut files);
    }
    let file = src.join(format!("{module}.rs"));
    if file.is_file() {
        files.push(file);
    }
    assert!(!files.is_empty(), "module {module} has no source");
    let mut out = BTreeSet::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            let mut rest = code;
            while let Some(i) = rest.find("crate::") {
                rest = &rest[i + "crate::".len()..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                // `crate::Result` and `crate::Error` are the error module's re-exports.
                let name = match name.as_str() {
                    "Result" | "Error" => "error".to_string(),
                    _ => name,
                };
                if name != module && !name.is_empty() {
                    out.insert(name);
                }
            }
        }
    }
    out
}

#[test]
fn each_layer_uses_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    let mut problems = Vec::new();
    for (module, ok) in ALLOWED {
        for used in uses(&src, module) {
            if !ok.contains(&used.as_str()) {
                problems.push(format!("{module} uses {used}"));
            }
        }
    }
    assert!(problems.is_empty(), "layering broken: {problems:?}");
    // The allowed edges point only backwards in ALLOWED's order, so the
    // graph of the actual edges (a subset) is acyclic.
    let rank: BTreeMap<&str, usize> = ALLOWED.iter().enumerate().map(|(i, m)| (m.0, i)).collect();
    for (module, ok) in &allowed {
        for dep in *ok {
            assert!(
                rank[dep] < rank[module],
                "{module} may use {dep}, which is not below it"
            );
        }
    }
}

#[test]
fn every_top_level_module_is_in_the_layer_list() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let declared: BTreeSet<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';'))
        .collect();
    let listed: BTreeSet<&str> = ALLOWED.iter().map(|m| m.0).collect();
    assert_eq!(declared, listed);
}
