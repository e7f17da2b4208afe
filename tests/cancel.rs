//! Stopping a streamed run from its watcher (an interrupt, a GUI's cancel
//! button): the run ends with `Error::Cancelled` and leaves neither a result
//! folder nor its staging folder behind, and an earlier result stays whole.

use std::path::Path;

#[test]
fn a_cancelled_run_leaves_the_earlier_result() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_turn_ackermann.ron");
    let s = cosim::scenario::load(&path).unwrap();
    let out = tempfile::tempdir().unwrap();
    let (dir, _) = cosim::pipeline::run_to_folder(out.path(), &s).unwrap();
    let before = std::fs::read(dir.join("trace.csv")).unwrap();
    let mut seen = 0.0;
    let err = cosim::pipeline::run_to_folder_watched(out.path(), &s, &mut |t_s| {
        seen = t_s;
        t_s < 5.0
    })
    .expect_err("stopped at 5 s");
    assert!(matches!(err, cosim::Error::Cancelled), "{err}");
    // Samples every 10 ms: the watcher saw the first sample at or past 5 s.
    assert!((5.0..5.02).contains(&seen), "stopped at {seen} s");
    assert_eq!(std::fs::read(dir.join("trace.csv")).unwrap(), before);
    let left: Vec<_> = std::fs::read_dir(out.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 1, "only the earlier result: {left:?}");
}
