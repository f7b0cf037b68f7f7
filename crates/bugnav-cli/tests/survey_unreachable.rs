//! The `unreachable` outcome end to end: a survey bug whose own test concludes that the
//! target cannot be reached ends the run, and summary.json says so.

mod common;

use common::*;

#[test]
fn bug1_bug2_original_and_distbug_in_the_ring_write_unreachable_to_the_summary() {
    for algo in ["bug1", "bug2-original", "distbug"] {
        let out = tmp(&format!("{algo}-ring"));
        let line = ok(&bugnav(&[
            "run",
            "--map",
            &repo("examples/maps/ring.toml"),
            "--algo",
            algo,
            "--out",
            out.to_str().unwrap(),
        ]));
        assert!(line.contains("unreachable"), "{algo}: {line}");
        let s = summary(&out);
        assert_eq!(s["outcome"], "unreachable", "{algo}");
        assert_eq!(s["algorithm"], algo);
        // Before the time limit: the test fired, the clock did not run out.
        assert!(s["ticks"].as_u64().unwrap() < 3000, "{algo}: {s}");
    }
}
