//! The integration tests, as one crate of modules (ripgrep's shape): one
//! test binary to compile and link against rapier instead of one per file.
//! Each file of `tests/` is a module here, and `common/` holds what they
//! share. Run one file's tests with a filter on its module path, for
//! example `cargo test --test integration log::`.
//!
//! Cargo does not look for test files by itself (`autotests = false` in
//! Cargo.toml), so a file added to `tests/` must be declared below;
//! [`every_test_file_is_declared`] fails until it is.

mod common;

mod architecture;
mod av21;
mod bad_input;
mod build_sharing;
mod calibrate;
mod cancel;
mod cli;
mod concurrent_writers;
mod docs;
mod estimator;
mod exact_steady_state;
mod extremes;
mod first_order_per;
mod fuzz_inputs;
mod log;
mod long_run;
mod physics_edges;
mod physics_steady_state;
mod physics_symmetry_and_tyres;
mod rank;
mod readme_figures;
mod streaming;
mod sweep;
mod transients;
mod tyre_ground;
mod validation;
mod wheel_spin;

/// Every `tests/*.rs` file (but this one) is declared as a module above:
/// otherwise it would silently never be compiled or run.
#[test]
fn every_test_file_is_declared() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let this = std::fs::read_to_string(dir.join("tests.rs")).unwrap();
    let declared: std::collections::BTreeSet<&str> = this
        .lines()
        .filter_map(|l| l.strip_prefix("mod ")?.strip_suffix(';'))
        .collect();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        let is_rust = path.extension().is_some_and(|e| e == "rs");
        if is_rust && stem != "tests" && !declared.contains(stem) {
            missing.push(stem.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "tests/{{{}}}.rs: not declared in tests/tests.rs (add `mod NAME;`)",
        missing.join(",")
    );
}
