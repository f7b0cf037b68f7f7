//! The `unreachable` outcome end to end: a survey bug whose own test concludes that the
//! target cannot be reached ends the run, and summary.json says so.

mod common;

use common::*;

#[test]
fn bug1_in_the_ring_writes_unreachable_to_the_summary() {
    let out = tmp("bug1-ring");
    let line = ok(&bugnav(&[
        "run",
        "--map",
        &repo("examples/maps/ring.toml"),
        "--algo",
        "bug1",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(line.contains("unreachable"), "{line}");
    let s = summary(&out);
    assert_eq!(s["outcome"], "unreachable");
    assert_eq!(s["algorithm"], "bug1");
    // Before the time limit: the test fired, the clock did not run out.
    assert!(s["ticks"].as_u64().unwrap() < 3000, "{s}");
}
