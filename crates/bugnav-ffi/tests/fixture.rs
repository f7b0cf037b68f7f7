//! The firmware's checked-in fixture (tests/data/episodes.bin) is still what the core
//! answers: each episode's recorded behaviour reproduces its recording through the C
//! interface, and every behaviour answers through the C interface exactly what it
//! answers called directly in Rust (so the interface converts losslessly for all 23).

use bugnav_core::algorithms::behaviour::{Behaviour, BuildParams};
use bugnav_core::algorithms::common::{FalseNegativeModel, RecognitionFailures};
use bugnav_core::real::{IS_F32, from_f64, to_f64};
use bugnav_core::{BeaconReading, Controller, Observation, Range, Scan, TargetReading, Vec2};
use bugnav_ffi::BUGNAV_FN_PER_TICK;
use bugnav_ffi::episodes::{Episode, Episodes};
use bugnav_ffi::replay::{Fnv1a, algorithms_for, run};

const FIXTURE: &[u8] = include_bytes!("data/episodes.bin");

fn range(d: f64) -> Range {
    // Finite as the controllers' `Real`, as the interface reads a range.
    let d = from_f64(d);
    if d.is_finite() {
        Range::Hit(d)
    } else {
        Range::OutOfRange
    }
}

/// The hash bugnav_ffi::replay computes, computed on the core directly.
fn direct_hash(e: &Episode, a: bugnav_core::algorithms::behaviour::Algorithm) -> u64 {
    let p = e.params;
    let mut b = Behaviour::build(
        a,
        &BuildParams {
            seed: p.seed,
            recognition: RecognitionFailures {
                false_positive: from_f64(p.false_positive),
                false_negative: from_f64(p.false_negative),
                model: if p.false_negative_model == BUGNAV_FN_PER_TICK {
                    FalseNegativeModel::PerTick
                } else {
                    FalseNegativeModel::PerSegment
                },
            },
            tick_rate: from_f64(p.tick_rate),
        },
    );
    let mut h = Fnv1a::default();
    let mut buf = vec![0.0; e.ring_len as usize];
    for t in e.ticks() {
        let o = t.observation;
        let ring: Vec<Range> = t
            .ring_into(&mut buf)
            .unwrap()
            .iter()
            .map(|&d| range(d))
            .collect();
        let cmd = b.step(&Observation {
            tick: o.tick,
            scan: Scan {
                rays: o.scan.map(range),
            },
            ring: &ring,
            heading: from_f64(o.heading),
            position: Vec2::new(from_f64(o.position_x), from_f64(o.position_y)),
            target: TargetReading {
                rel: Vec2::new(from_f64(o.target_rel_x), from_f64(o.target_rel_y)),
                range: from_f64(o.target_range),
                bearing: from_f64(o.target_bearing),
            },
            beacon: BeaconReading {
                intensity: from_f64(o.beacon_intensity),
                bearing: from_f64(o.beacon_bearing),
            },
        });
        let bits = bugnav_ffi::event_bits(b.events(), b.unreachable());
        // The twist as the interface gives it, in doubles.
        h.write(&to_f64(cmd.v).to_bits().to_le_bytes());
        h.write(&to_f64(cmd.w).to_bits().to_le_bytes());
        h.write(&bits.to_le_bytes());
        h.write(b.state_label().as_bytes());
        h.write(&[0]);
    }
    h.0
}

#[test]
fn the_fixture_s_recordings_are_reproduced_and_the_interface_is_lossless() {
    let episodes = Episodes::parse(FIXTURE).expect("the fixture parses");
    assert!(!episodes.is_empty());
    let mut mem = vec![0u64; 1 << 14];
    for e in episodes.iter() {
        let mut ring = vec![0.0; e.ring_len as usize];
        for a in algorithms_for(&e) {
            let out = run(&e, a, &mut mem, &mut ring).expect("replay");
            assert_eq!(out.ticks, e.tick_count);
            if a.name() == e.algorithm && !IS_F32 {
                assert_eq!(
                    out.first_mismatch, None,
                    "{} no longer reproduces its recording: if the change is meant, re-record \
                     with `cargo run -p bugnav-ffi --example record -- crates/bugnav-ffi/tests/data/episodes.bin`",
                    e.algorithm
                );
            }
            assert_eq!(
                out.hash,
                direct_hash(&e, a),
                "{} on episode {}",
                a.name(),
                e.algorithm
            );
        }
    }
}

#[test]
fn a_damaged_fixture_is_refused() {
    use bugnav_ffi::episodes::FormatError;
    assert_eq!(
        Episodes::parse(&FIXTURE[..FIXTURE.len() - 1]).unwrap_err(),
        FormatError::Truncated
    );
    let mut more = FIXTURE.to_vec();
    more.push(0);
    assert_eq!(
        Episodes::parse(&more).unwrap_err(),
        FormatError::TrailingBytes
    );
    let mut v2 = FIXTURE.to_vec();
    v2[8] = 2;
    assert_eq!(
        Episodes::parse(&v2).unwrap_err(),
        FormatError::BadVersion(2)
    );
    assert_eq!(
        Episodes::parse(b"BUGNAVXX").unwrap_err(),
        FormatError::BadMagic
    );
}
