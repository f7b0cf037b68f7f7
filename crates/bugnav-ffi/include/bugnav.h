/* bugnav.h: the C interface of bugnav's controllers (crate bugnav-ffi).
 *
 * Generated from crates/bugnav-ffi/src/abi.rs and lib.rs by the test
 * `BUGNAV_BLESS=1 cargo test -p bugnav-ffi --test header`; do not edit by hand
 * (the test fails when this file and the Rust definitions differ).
 * docs/embedded.md describes the interface and how to build and link it.
 */
#ifndef BUGNAV_H
#define BUGNAV_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#define BUGNAV_STATIC_ASSERT static_assert
#define BUGNAV_ALIGNOF alignof
#else
#define BUGNAV_STATIC_ASSERT _Static_assert
#define BUGNAV_ALIGNOF _Alignof
#endif

/** Success. */
#define BUGNAV_OK ((int32_t)0)
/** A pointer that must not be NULL was NULL. */
#define BUGNAV_E_NULL ((int32_t)1)
/** No built-in behaviour has that name or number. */
#define BUGNAV_E_UNKNOWN_ALGORITHM ((int32_t)2)
/** The memory block (or a text buffer) is too small. */
#define BUGNAV_E_TOO_SMALL ((int32_t)3)
/** The memory block is not aligned to bugnav_controller_align(). */
#define BUGNAV_E_MISALIGNED ((int32_t)4)
/** A build parameter is out of its domain (tick rate, probabilities, ring capacity). */
#define BUGNAV_E_BAD_PARAMETER ((int32_t)5)
/** The handle is not a controller that bugnav_controller_init built. */
#define BUGNAV_E_NOT_INITIALISED ((int32_t)6)
/** An observation is out of its domain (see bugnav_controller_step). */
#define BUGNAV_E_BAD_OBSERVATION ((int32_t)7)
/** Event bit: a hit point was recorded and wall following began. */
#define BUGNAV_EVENT_HIT ((uint32_t)1)
/** Event bit: the obstacle was left at a leave point. */
#define BUGNAV_EVENT_LEAVE ((uint32_t)2)
/** Event bit: the local wall-following direction was reversed. */
#define BUGNAV_EVENT_REVERSAL ((uint32_t)4)
/** Event bit: the behaviour concluded that the target cannot be reached. */
#define BUGNAV_EVENT_UNREACHABLE ((uint32_t)8)
/** False negatives drawn once per wall-following segment (the default). */
#define BUGNAV_FN_PER_SEGMENT ((uint32_t)0)
/** False negatives drawn every wall-following tick. */
#define BUGNAV_FN_PER_TICK ((uint32_t)1)
/** Range readings of the paper's layout (bugnav_observation.scan). */
#define BUGNAV_NUM_RAYS ((uint32_t)24)
/** Fewest rays of an omnidirectional ring (a ring of 0 rays is the paper's robot). */
#define BUGNAV_RING_MIN_RAYS ((uint32_t)6)
/** Most rays of an omnidirectional ring. */
#define BUGNAV_RING_MAX_RAYS ((uint32_t)3600)
/** Built-in behaviours: numbers 0 to BUGNAV_ALGORITHM_COUNT - 1 (BUGNAV_ALGO_*). */
#define BUGNAV_ALGORITHM_COUNT ((uint32_t)23)

/** The behaviour registered as "wf". */
#define BUGNAV_ALGO_WF ((uint32_t)0)
/** The behaviour registered as "com". */
#define BUGNAV_ALGO_COM ((uint32_t)1)
/** The behaviour registered as "com1". */
#define BUGNAV_ALGO_COM1 ((uint32_t)2)
/** The behaviour registered as "bug2". */
#define BUGNAV_ALGO_BUG2 ((uint32_t)3)
/** The behaviour registered as "alg1". */
#define BUGNAV_ALGO_ALG1 ((uint32_t)4)
/** The behaviour registered as "alg2". */
#define BUGNAV_ALGO_ALG2 ((uint32_t)5)
/** The behaviour registered as "bug1". */
#define BUGNAV_ALGO_BUG1 ((uint32_t)6)
/** The behaviour registered as "bug2-original". */
#define BUGNAV_ALGO_BUG2_ORIGINAL ((uint32_t)7)
/** The behaviour registered as "distbug". */
#define BUGNAV_ALGO_DISTBUG ((uint32_t)8)
/** The behaviour registered as "rev1". */
#define BUGNAV_ALGO_REV1 ((uint32_t)9)
/** The behaviour registered as "rev2". */
#define BUGNAV_ALGO_REV2 ((uint32_t)10)
/** The behaviour registered as "pledge". */
#define BUGNAV_ALGO_PLEDGE ((uint32_t)11)
/** The behaviour registered as "random-walk". */
#define BUGNAV_ALGO_RANDOM_WALK ((uint32_t)12)
/** The behaviour registered as "ibug". */
#define BUGNAV_ALGO_IBUG ((uint32_t)13)
/** The behaviour registered as "sgba". */
#define BUGNAV_ALGO_SGBA ((uint32_t)14)
/** The behaviour registered as "tangentbug". */
#define BUGNAV_ALGO_TANGENTBUG ((uint32_t)15)
/** The behaviour registered as "tangentbug-look". */
#define BUGNAV_ALGO_TANGENTBUG_LOOK ((uint32_t)16)
/** The behaviour registered as "wedgebug". */
#define BUGNAV_ALGO_WEDGEBUG ((uint32_t)17)
/** The behaviour registered as "insertbug". */
#define BUGNAV_ALGO_INSERTBUG ((uint32_t)18)
/** The behaviour registered as "visbug21". */
#define BUGNAV_ALGO_VISBUG21 ((uint32_t)19)
/** The behaviour registered as "randombug". */
#define BUGNAV_ALGO_RANDOMBUG ((uint32_t)20)
/** The behaviour registered as "cautiousbug". */
#define BUGNAV_ALGO_CAUTIOUSBUG ((uint32_t)21)
/** The behaviour registered as "fuzzybug". */
#define BUGNAV_ALGO_FUZZYBUG ((uint32_t)22)

/**
 * A controller: opaque, it lives in the memory the caller gave
 * bugnav_controller_init (bugnav_controller_size bytes, aligned to
 * bugnav_controller_align).
 */
typedef struct bugnav_controller bugnav_controller;

/**
 * What a controller is built from (bugnav_controller_init): the simulator's
 * controller parameters. Recognition failures are probabilities per control tick,
 * read by the bugs that match stored hit points (alg1, alg2, bug1, bug2-original,
 * distbug, rev1, rev2).
 */
typedef struct bugnav_params {
    /**
     * Seed of the controller's own random streams (RANSAC, recognition failures).
     */
    uint64_t seed;
    /**
     * Control ticks per second (10 as run); the follower's timers are converted.
     */
    double tick_rate;
    /**
     * Probability of a false positive per wall-following tick (and at each hit).
     */
    double false_positive;
    /**
     * Probability that a true hit-point match is missed.
     */
    double false_negative;
    /**
     * How false negatives are drawn: BUGNAV_FN_PER_SEGMENT or BUGNAV_FN_PER_TICK.
     */
    uint32_t false_negative_model;
    /**
     * Most rays of the ring the controller will be given: 0 on the paper's robot,
     * else BUGNAV_RING_MIN_RAYS to BUGNAV_RING_MAX_RAYS. Sizes the block
     * (bugnav_controller_size).
     */
    uint32_t ring_capacity;
} bugnav_params;
BUGNAV_STATIC_ASSERT(sizeof(bugnav_params) == 40, "bugnav_params: size differs from the Rust library's");
BUGNAV_STATIC_ASSERT(BUGNAV_ALIGNOF(bugnav_params) == 8, "bugnav_params: alignment differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_params, seed) == 0, "bugnav_params.seed: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_params, tick_rate) == 8, "bugnav_params.tick_rate: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_params, false_positive) == 16, "bugnav_params.false_positive: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_params, false_negative) == 24, "bugnav_params.false_negative: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_params, false_negative_model) == 32, "bugnav_params.false_negative_model: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_params, ring_capacity) == 36, "bugnav_params.ring_capacity: offset differs from the Rust library's");

/**
 * Everything a controller sees in one control tick: the core's Observation. A
 * range reading is a distance in metres from the robot's surface (0 to 2 on the
 * paper's robot); any value that is not finite (INFINITY, NaN) reads as nothing
 * in range. The integers come first and the ring pointer last, so the layout is
 * the same with 4- and 8-byte pointers.
 */
typedef struct bugnav_observation {
    /**
     * Control tick counter, 0 for the first tick of a run.
     */
    uint32_t tick;
    /**
     * Rays in ring: 0 on the paper's robot, else BUGNAV_RING_MIN_RAYS to the
     * controller's ring capacity.
     */
    uint32_t ring_len;
    /**
     * The 24 readings of the paper's layout (on the ring robot, the ring seen at
     * the layout's angles: bugnav_controller_scan_from_ring).
     */
    double scan[24];
    /**
     * Heading, rad, in (-pi, pi].
     */
    double heading;
    /**
     * Estimated position (dead reckoning), world frame, m.
     */
    double position_x;
    /**
     * Estimated position, world y, m.
     */
    double position_y;
    /**
     * Target minus estimated position, world x, m.
     */
    double target_rel_x;
    /**
     * Target minus estimated position, world y, m.
     */
    double target_rel_y;
    /**
     * Distance to the target as perceived, m.
     */
    double target_range;
    /**
     * Bearing of the target relative to the heading, rad, in (-pi, pi].
     */
    double target_bearing;
    /**
     * The beacon's intensity at the target, 1 / (1 + d^2) (read by ibug only).
     */
    double beacon_intensity;
    /**
     * Bearing of the beacon from the true pose, rad (read by ibug only).
     */
    double beacon_bearing;
    /**
     * The omnidirectional ring's ring_len readings, ray 0 straight ahead,
     * anticlockwise; may be NULL when ring_len is 0.
     */
    const double *ring;
} bugnav_observation;
BUGNAV_STATIC_ASSERT(sizeof(bugnav_observation) == 280, "bugnav_observation: size differs from the Rust library's");
BUGNAV_STATIC_ASSERT(BUGNAV_ALIGNOF(bugnav_observation) == 8, "bugnav_observation: alignment differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, tick) == 0, "bugnav_observation.tick: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, ring_len) == 4, "bugnav_observation.ring_len: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, scan) == 8, "bugnav_observation.scan: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, heading) == 200, "bugnav_observation.heading: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, position_x) == 208, "bugnav_observation.position_x: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, position_y) == 216, "bugnav_observation.position_y: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, target_rel_x) == 224, "bugnav_observation.target_rel_x: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, target_rel_y) == 232, "bugnav_observation.target_rel_y: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, target_range) == 240, "bugnav_observation.target_range: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, target_bearing) == 248, "bugnav_observation.target_bearing: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, beacon_intensity) == 256, "bugnav_observation.beacon_intensity: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, beacon_bearing) == 264, "bugnav_observation.beacon_bearing: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_observation, ring) == 272, "bugnav_observation.ring: offset differs from the Rust library's");

/**
 * A motion command in the authors' twist units (v = 1 full forward speed,
 * w = 2.5 the turn-in-place rate; one unit is 0.34349 m/s or rad/s on the FootBot).
 */
typedef struct bugnav_twist {
    /**
     * Forward speed, twist units.
     */
    double v;
    /**
     * Turn rate, twist units, anticlockwise positive.
     */
    double w;
} bugnav_twist;
BUGNAV_STATIC_ASSERT(sizeof(bugnav_twist) == 16, "bugnav_twist: size differs from the Rust library's");
BUGNAV_STATIC_ASSERT(BUGNAV_ALIGNOF(bugnav_twist) == 8, "bugnav_twist: alignment differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_twist, v) == 0, "bugnav_twist.v: offset differs from the Rust library's");
BUGNAV_STATIC_ASSERT(offsetof(bugnav_twist, w) == 8, "bugnav_twist.w: offset differs from the Rust library's");

/**
 * Bytes of memory a controller needs whose ring holds at most ring_capacity rays
 * (0 on the paper's robot): the same for every behaviour, so one block fits any.
 * Returns 0 if ring_capacity is above BUGNAV_RING_MAX_RAYS.
 *
 * # Safety
 * None needed: it reads no memory.
 */
size_t bugnav_controller_size(uint32_t ring_capacity);

/**
 * The alignment the controller's memory needs, bytes (8: a double's).
 *
 * # Safety
 * None needed: it reads no memory.
 */
size_t bugnav_controller_align(void);

/**
 * Builds the behaviour registered as `algorithm` (a NUL-terminated name such as
 * "alg2"; bugnav_algorithm_name lists them) in the len bytes at mem, from params,
 * and stores the handle (mem itself) in *out if out is not NULL. Returns BUGNAV_OK,
 * or BUGNAV_E_NULL, BUGNAV_E_UNKNOWN_ALGORITHM, BUGNAV_E_BAD_PARAMETER (also: a
 * behaviour that needs the omnidirectional ring with ring_capacity 0),
 * BUGNAV_E_TOO_SMALL (len below bugnav_controller_size(params->ring_capacity)) or
 * BUGNAV_E_MISALIGNED; on an error the memory is left as it was. The memory is the
 * caller's: re-initialise it to restart, reuse or free it when done (no clean-up).
 *
 * # Safety
 * mem is NULL or len writable bytes; algorithm NULL or a NUL-terminated string;
 * params NULL or a bugnav_params; out NULL or writable.
 */
int32_t bugnav_controller_init(void *mem, size_t len, const char *algorithm, const bugnav_params *params, bugnav_controller **out);

/**
 * bugnav_controller_init with the behaviour's number (BUGNAV_ALGO_*) for its name.
 *
 * # Safety
 * As bugnav_controller_init.
 */
int32_t bugnav_controller_init_id(void *mem, size_t len, uint32_t algorithm, const bugnav_params *params, bugnav_controller **out);

/**
 * One control tick: computes the command for this tick's observation into *out.
 * Returns BUGNAV_OK, or BUGNAV_E_NULL, BUGNAV_E_NOT_INITIALISED, or
 * BUGNAV_E_BAD_OBSERVATION (ring_len neither 0 nor within BUGNAV_RING_MIN_RAYS and
 * the controller's ring capacity, ring NULL with ring_len above 0, a ring
 * behaviour given no ring, a heading, position, target or beacon value that is not
 * finite, or a negative range); on an error the controller and *out are unchanged.
 *
 * # Safety
 * ctrl NULL or a handle from bugnav_controller_init whose memory is still the
 * controller's; obs NULL or a bugnav_observation whose ring points to ring_len
 * doubles outside the controller's memory; out NULL or writable.
 */
int32_t bugnav_controller_step(bugnav_controller *ctrl, const bugnav_observation *obs, bugnav_twist *out);

/**
 * What happened in the last step, as BUGNAV_EVENT_* bits, into *events (0 before
 * the first step). Returns BUGNAV_OK, BUGNAV_E_NULL or BUGNAV_E_NOT_INITIALISED.
 *
 * # Safety
 * ctrl as for bugnav_controller_step; events NULL or writable.
 */
int32_t bugnav_controller_events(const bugnav_controller *ctrl, uint32_t *events);

/**
 * Copies the name of the state the last step ended in (as trajectories record it,
 * e.g. "wall_following") into buf as a NUL-terminated string of at most len bytes.
 * Returns BUGNAV_OK, BUGNAV_E_NULL, BUGNAV_E_NOT_INITIALISED, or BUGNAV_E_TOO_SMALL
 * when the name was cut to fit (32 bytes always suffice).
 *
 * # Safety
 * ctrl as for bugnav_controller_step; buf NULL or len writable bytes.
 */
int32_t bugnav_controller_state_label(const bugnav_controller *ctrl, char *buf, size_t len);

/**
 * The number (BUGNAV_ALGO_*) of the behaviour ctrl runs, or -1 if ctrl is not an
 * initialised controller.
 *
 * # Safety
 * ctrl as for bugnav_controller_step.
 */
int32_t bugnav_controller_algorithm(const bugnav_controller *ctrl);

/**
 * The NUL-terminated registered name of behaviour number id ("wf", "alg2", ...),
 * or NULL if there is none. The string is static.
 *
 * # Safety
 * None needed: it reads no memory.
 */
const char *bugnav_algorithm_name(uint32_t id);

/**
 * The number of the behaviour registered as name (NUL-terminated), or -1.
 *
 * # Safety
 * name NULL or a NUL-terminated string.
 */
int32_t bugnav_algorithm_id(const char *name);

/**
 * The 24 readings of the paper's layout as the omnidirectional ring of ring_len
 * rays sees them (what the simulator gives the ring robot as its scan), into the
 * 24 doubles at out, out of range as INFINITY. It uses ctrl's ring storage as
 * scratch (no stack of ring size), so ring_len is bounded by its ring capacity. Returns
 * BUGNAV_OK, BUGNAV_E_NULL, BUGNAV_E_NOT_INITIALISED, or BUGNAV_E_BAD_OBSERVATION
 * if ring_len is neither 0 nor within BUGNAV_RING_MIN_RAYS and the capacity.
 *
 * # Safety
 * ctrl as for bugnav_controller_step; ring NULL or ring_len readable doubles
 * outside the controller's memory; out NULL or 24 writable doubles.
 */
int32_t bugnav_controller_scan_from_ring(bugnav_controller *ctrl, const double *ring, uint32_t ring_len, double *out);

/**
 * A one-line English description of a BUGNAV_* status (static, NUL-terminated).
 *
 * # Safety
 * None needed: it reads no memory.
 */
const char *bugnav_status_message(int32_t status);

#ifdef __cplusplus
}
#endif

#endif /* BUGNAV_H */
