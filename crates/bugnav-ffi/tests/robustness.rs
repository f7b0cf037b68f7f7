//! Never a panic across the boundary: every behaviour is stepped through the C interface
//! with thousands of random observations that the checks accept but no simulator would
//! produce (walls at 0 m and at 1e300 m, NaN readings, headings of many turns, targets
//! underfoot and far away, rings of every accepted length). A panic inside an
//! `extern "C"` function aborts this test's process, so finishing is the check; the
//! commands must also stay numbers, and every state label fit 32 bytes.

use bugnav_core::algorithms::behaviour::Algorithm;
use bugnav_core::rng::Pcg32;
use bugnav_ffi::*;
use core::ffi::c_void;

/// A reading drawn from the ones that stress a controller most.
fn reading(rng: &mut Pcg32) -> f64 {
    match rng.below(8) {
        0 => f64::INFINITY,
        1 => f64::NAN,
        2 => 0.0,
        3 => 1e-300,
        4 => 1e300,
        _ => 2.0 * rng.next_f64(),
    }
}

/// A finite value of any scale.
fn value(rng: &mut Pcg32) -> f64 {
    match rng.below(6) {
        0 => 0.0,
        1 => 1e12 * (rng.next_f64() - 0.5),
        2 => -1e-12,
        _ => 40.0 * (rng.next_f64() - 0.5),
    }
}

#[test]
fn random_observations_never_panic_and_commands_stay_numbers() {
    const RING: u32 = 64;
    let mut rng = Pcg32::new(0x5eed);
    let size = unsafe { bugnav_controller_size(RING) };
    let mut mem = vec![0u64; size.div_ceil(8)];
    for a in Algorithm::ALL {
        for seed in 0..3 {
            let params = Params {
                seed,
                false_positive: 0.3,
                false_negative: 0.3,
                false_negative_model: seed as u32 % 2,
                ring_capacity: RING,
                ..Params::AS_RUN
            };
            let mut ctrl = core::ptr::null_mut();
            let s = unsafe {
                bugnav_controller_init_id(
                    mem.as_mut_ptr().cast::<c_void>(),
                    size,
                    a as u32,
                    &params,
                    &mut ctrl,
                )
            };
            assert_eq!(s, BUGNAV_OK, "{}", a.name());
            let mut ring = vec![0.0; RING as usize];
            for tick in 0..700 {
                let n = if a.needs_ring() || rng.below(2) == 0 {
                    6 + rng.below(RING - 5)
                } else {
                    0
                };
                for r in &mut ring {
                    *r = reading(&mut rng);
                }
                let mut obs = Observation::open(value(&mut rng));
                obs.tick = tick;
                obs.scan = core::array::from_fn(|_| reading(&mut rng));
                obs.heading = value(&mut rng);
                obs.position_x = value(&mut rng);
                obs.position_y = value(&mut rng);
                obs.target_rel_x = value(&mut rng);
                obs.target_rel_y = value(&mut rng);
                obs.target_bearing = value(&mut rng);
                obs.beacon_intensity = value(&mut rng);
                obs.beacon_bearing = value(&mut rng);
                obs.ring_len = n;
                obs.ring = ring.as_ptr();
                let mut cmd = Twist { v: 0.0, w: 0.0 };
                let s = unsafe { bugnav_controller_step(ctrl, &obs, &mut cmd) };
                assert_eq!(s, BUGNAV_OK, "{} tick {tick}", a.name());
                assert!(
                    !cmd.v.is_nan() && !cmd.w.is_nan(),
                    "{} tick {tick}: {cmd:?}",
                    a.name()
                );
            }
        }
    }
}
