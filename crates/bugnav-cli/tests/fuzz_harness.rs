//! The fuzz harness itself can fail: a campaign whose check panics, aborts, runs out of
//! memory, hangs and breaks a property on chosen inputs reports exactly those.

mod fuzzing;

use std::path::Path;
use std::time::Duration;

use fuzzing::{Campaign, Rng, Verdict, campaign};

fn input(_: &mut Rng, index: u64) -> Vec<(String, Vec<u8>)> {
    vec![("input".into(), index.to_string().into_bytes())]
}

fn check(dir: &Path, index: u64) -> Verdict {
    assert_eq!(
        std::fs::read_to_string(dir.join("input")).unwrap(),
        index.to_string()
    );
    match index {
        3 => panic!("a panic on purpose"),
        5 => std::process::abort(),
        7 => loop {
            std::thread::sleep(Duration::from_millis(50));
        },
        // 8 GiB: beyond the 512 MiB address space, so the allocation fails (an abort).
        // (Kept opaque: an optimised build would otherwise drop the unused allocation.)
        9 => Verdict::Violation(format!(
            "{}",
            std::hint::black_box(vec![1u8; 8 << 30]).len()
        )),
        11 => Verdict::Violation("the robot is in a wall".into()),
        k if k % 2 == 0 => Verdict::Accepted,
        _ => Verdict::Rejected,
    }
}

const CAMPAIGN: Campaign = Campaign {
    name: "harness-self-test",
    test_name: "the_harness_reports_every_kind_of_failure",
    inputs: 16,
    memory_mib: 512,
    input_timeout: Duration::from_secs(2),
    input,
    check,
};

#[test]
fn the_harness_reports_every_kind_of_failure() {
    let Some((r, _)) = campaign(&CAMPAIGN, CAMPAIGN.inputs) else {
        return; // a child
    };
    assert_eq!(r.tried, 16, "{r:?}");
    assert_eq!(
        r.panics.iter().map(|p| p.0).collect::<Vec<_>>(),
        [3],
        "{r:?}"
    );
    assert!(r.panics[0].1.contains("a panic on purpose"), "{r:?}");
    let mut aborts: Vec<u64> = r.aborts.iter().map(|a| a.0).collect();
    aborts.sort();
    assert_eq!(aborts, [5, 9], "{r:?}");
    assert_eq!(r.hangs, [7], "{r:?}");
    assert_eq!(
        r.violations.iter().map(|v| v.0).collect::<Vec<_>>(),
        [11],
        "{r:?}"
    );
    // The rest: 0, 2, 4, 6, 8, 10, 12, 14 accepted; 1, 13, 15 rejected.
    assert_eq!((r.accepted, r.rejected), (8, 3), "{r:?}");
}
