/* Replays recorded episodes through bugnav's C interface and checks that every
 * command, event and state label equals the simulator's, bit for bit; then checks
 * that the interface refuses bad calls with the right status instead of crashing.
 *
 * Usage: replay EPISODES.bin   (the layout of crates/bugnav-ffi/src/episodes.rs)
 * Prints one line per episode and "C API checks: N passed, N failed"; exits 1 on any
 * failure. Built and run by crates/bugnav-ffi/tests/c_api.rs.
 */
#include "bugnav.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned passed, failed;

static void check(int ok, const char *what) {
    if (ok) {
        passed++;
    } else {
        failed++;
        fprintf(stderr, "FAILED: %s\n", what);
    }
}

/* A little-endian reader over the file. */
typedef struct {
    const unsigned char *p, *end;
} reader;

static int need(reader *r, size_t n) {
    if ((size_t)(r->end - r->p) < n) {
        fprintf(stderr, "episodes file cut short\n");
        exit(2);
    }
    return 1;
}
static uint64_t rd_le(reader *r, int n) {
    uint64_t x = 0;
    need(r, (size_t)n);
    for (int i = 0; i < n; i++) x |= (uint64_t)r->p[i] << (8 * i);
    r->p += n;
    return x;
}
static uint32_t rd_u32(reader *r) { return (uint32_t)rd_le(r, 4); }
static uint64_t rd_u64(reader *r) { return rd_le(r, 8); }
static double rd_f64(reader *r) {
    uint64_t bits = rd_le(r, 8);
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}
static uint64_t bits_of(double d) {
    uint64_t b;
    memcpy(&b, &d, sizeof b);
    return b;
}

/* The memory for one controller: caller-provided, aligned, no heap inside the library. */
static _Alignas(16) unsigned char block[1 << 17];

static void replay_episodes(reader *r) {
    uint32_t count = rd_u32(r);
    for (uint32_t e = 0; e < count; e++) {
        uint32_t name_len = rd_u32(r);
        char name[64] = {0};
        need(r, name_len);
        if (name_len >= sizeof name) exit(2);
        memcpy(name, r->p, name_len);
        r->p += name_len;
        bugnav_params params;
        params.seed = rd_u64(r);
        params.tick_rate = rd_f64(r);
        params.false_positive = rd_f64(r);
        params.false_negative = rd_f64(r);
        params.false_negative_model = rd_u32(r);
        params.ring_capacity = rd_u32(r);
        uint32_t ticks = rd_u32(r);

        size_t size = bugnav_controller_size(params.ring_capacity);
        check(size > 0 && size <= sizeof block, "the controller fits the block");
        bugnav_controller *ctrl = NULL;
        int32_t s = bugnav_controller_init(block, size, name, &params, &ctrl);
        check(s == BUGNAV_OK && ctrl != NULL, "init of a recorded behaviour");
        if (s != BUGNAV_OK) {
            fprintf(stderr, "init %s: %s\n", name, bugnav_status_message(s));
            exit(1);
        }
        check(bugnav_controller_algorithm(ctrl) == bugnav_algorithm_id(name),
              "the controller runs the behaviour asked for");

        double *ring = calloc(params.ring_capacity + 1, sizeof(double));
        uint32_t mismatches = 0, first = 0;
        for (uint32_t t = 0; t < ticks; t++) {
            bugnav_observation obs;
            obs.tick = rd_u32(r);
            obs.heading = rd_f64(r);
            obs.position_x = rd_f64(r);
            obs.position_y = rd_f64(r);
            obs.target_rel_x = rd_f64(r);
            obs.target_rel_y = rd_f64(r);
            obs.target_range = rd_f64(r);
            obs.target_bearing = rd_f64(r);
            obs.beacon_intensity = rd_f64(r);
            obs.beacon_bearing = rd_f64(r);
            for (uint32_t i = 0; i < BUGNAV_NUM_RAYS; i++) obs.scan[i] = rd_f64(r);
            for (uint32_t i = 0; i < params.ring_capacity; i++) ring[i] = rd_f64(r);
            obs.ring_len = params.ring_capacity;
            obs.ring = ring;
            double v = rd_f64(r), w = rd_f64(r);
            uint32_t events = rd_u32(r);
            uint32_t label_len = rd_u32(r);
            need(r, label_len);
            const unsigned char *label = r->p;
            r->p += label_len;

            if (params.ring_capacity > 0 && t == 0) {
                /* The ring robot's scan is the ring seen at the layout's angles: the
                 * library computes it as the simulator did. */
                double scan[BUGNAV_NUM_RAYS];
                check(bugnav_controller_scan_from_ring(ctrl, ring, obs.ring_len, scan) == BUGNAV_OK,
                      "scan_from_ring succeeds");
                int same = 1;
                for (uint32_t i = 0; i < BUGNAV_NUM_RAYS; i++) same &= bits_of(scan[i]) == bits_of(obs.scan[i]);
                check(same, "scan_from_ring gives the simulator's scan bit for bit");
            }

            bugnav_twist cmd = {NAN, NAN};
            uint32_t got_events = 0;
            char got_label[32];
            int ok = bugnav_controller_step(ctrl, &obs, &cmd) == BUGNAV_OK &&
                     bugnav_controller_events(ctrl, &got_events) == BUGNAV_OK &&
                     bugnav_controller_state_label(ctrl, got_label, sizeof got_label) == BUGNAV_OK;
            ok = ok && bits_of(cmd.v) == bits_of(v) && bits_of(cmd.w) == bits_of(w) &&
                 got_events == events && strlen(got_label) == label_len &&
                 memcmp(got_label, label, label_len) == 0;
            if (!ok && mismatches++ == 0) {
                first = t;
                fprintf(stderr, "%s tick %u: got v=%a w=%a events=%u '%s', recorded v=%a w=%a events=%u '%.*s'\n",
                        name, t, cmd.v, cmd.w, got_events, got_label, v, w, events, (int)label_len,
                        (const char *)label);
            }
        }
        free(ring);
        check(mismatches == 0, "every tick's answer equals the recording");
        if (mismatches == 0) {
            printf("episode %u (%s, %u ring rays): %u ticks, commands, events and labels equal bit for bit\n",
                   e, name, params.ring_capacity, ticks);
        } else {
            printf("episode %u (%s): %u of %u ticks differ, the first at tick %u\n", e, name, mismatches,
                   ticks, first);
        }
    }
    check(r->p == r->end, "the file ends after its last episode");
}

/* The interface refuses bad calls with a status, never a crash. */
static void bad_calls(void) {
    bugnav_params p = {0};
    p.tick_rate = 10.0;
    size_t size = bugnav_controller_size(0);
    bugnav_controller *ctrl = NULL;
    check(bugnav_controller_align() == 8, "align is a double's");
    check(bugnav_controller_size(BUGNAV_RING_MAX_RAYS + 1) == 0, "an impossible ring has no size");
    check(bugnav_controller_size(120) > size, "a ring needs room");
    check(bugnav_controller_init(block, size, "bug9", &p, &ctrl) == BUGNAV_E_UNKNOWN_ALGORITHM, "unknown name");
    check(bugnav_controller_init_id(block, size, BUGNAV_ALGORITHM_COUNT, &p, &ctrl) == BUGNAV_E_UNKNOWN_ALGORITHM,
          "unknown number");
    check(bugnav_controller_init(block, size - 1, "alg2", &p, &ctrl) == BUGNAV_E_TOO_SMALL, "too small");
    check(bugnav_controller_init(block + 4, size, "alg2", &p, &ctrl) == BUGNAV_E_MISALIGNED, "misaligned");
    check(bugnav_controller_init(NULL, size, "alg2", &p, &ctrl) == BUGNAV_E_NULL, "no memory");
    check(bugnav_controller_init(block, size, NULL, &p, &ctrl) == BUGNAV_E_NULL, "no name");
    check(bugnav_controller_init(block, size, "tangentbug", &p, &ctrl) == BUGNAV_E_BAD_PARAMETER,
          "a ring behaviour without a ring");
    bugnav_params bad = p;
    bad.tick_rate = 0.0;
    check(bugnav_controller_init(block, size, "alg2", &bad, &ctrl) == BUGNAV_E_BAD_PARAMETER, "tick rate 0");
    bad = p;
    bad.false_positive = NAN;
    check(bugnav_controller_init(block, size, "alg2", &bad, &ctrl) == BUGNAV_E_BAD_PARAMETER, "NaN probability");
    bad = p;
    bad.false_negative_model = 7;
    check(bugnav_controller_init(block, size, "alg2", &bad, &ctrl) == BUGNAV_E_BAD_PARAMETER, "unknown FN model");
    bad = p;
    bad.ring_capacity = 3;
    check(bugnav_controller_init(block, bugnav_controller_size(3), "alg2", &bad, &ctrl) == BUGNAV_E_BAD_PARAMETER,
          "a ring of 3 rays");

    memset(block, 0, sizeof block);
    bugnav_observation obs = {0};
    obs.target_rel_x = obs.target_range = 10.0;
    for (uint32_t i = 0; i < BUGNAV_NUM_RAYS; i++) obs.scan[i] = INFINITY;
    bugnav_twist cmd = {0, 0};
    check(bugnav_controller_step((bugnav_controller *)block, &obs, &cmd) == BUGNAV_E_NOT_INITIALISED,
          "step before init");
    check(bugnav_controller_step(NULL, &obs, &cmd) == BUGNAV_E_NULL, "step of NULL");

    check(bugnav_controller_init(block, size, "alg2", &p, &ctrl) == BUGNAV_OK, "init alg2");
    check(bugnav_controller_step(ctrl, NULL, &cmd) == BUGNAV_E_NULL, "no observation");
    bugnav_observation o = obs;
    o.heading = NAN;
    check(bugnav_controller_step(ctrl, &o, &cmd) == BUGNAV_E_BAD_OBSERVATION, "NaN heading");
    o = obs;
    o.scan[5] = -1.0;
    check(bugnav_controller_step(ctrl, &o, &cmd) == BUGNAV_E_BAD_OBSERVATION, "negative range");
    o = obs;
    double ring[12] = {0};
    o.ring = ring;
    o.ring_len = 12;
    check(bugnav_controller_step(ctrl, &o, &cmd) == BUGNAV_E_BAD_OBSERVATION, "a ring beyond the capacity");
    check(bugnav_controller_step(ctrl, &obs, &cmd) == BUGNAV_OK && cmd.v > 0.0, "a good step drives on");
    char tiny[4];
    check(bugnav_controller_state_label(ctrl, tiny, sizeof tiny) == BUGNAV_E_TOO_SMALL && strlen(tiny) == 3,
          "a label cut to fit");
    check(bugnav_controller_state_label(ctrl, tiny, 0) == BUGNAV_E_TOO_SMALL, "no room for a label");

    for (uint32_t id = 0; id < BUGNAV_ALGORITHM_COUNT; id++) {
        const char *name = bugnav_algorithm_name(id);
        check(name != NULL && bugnav_algorithm_id(name) == (int32_t)id, "names and numbers round-trip");
    }
    check(bugnav_algorithm_name(BUGNAV_ALGORITHM_COUNT) == NULL, "no name past the last");
    check(bugnav_algorithm_id("alg2") == (int32_t)BUGNAV_ALGO_ALG2 &&
              bugnav_algorithm_id("bug2-original") == (int32_t)BUGNAV_ALGO_BUG2_ORIGINAL,
          "the header's numbers");
    check(strcmp(bugnav_status_message(BUGNAV_E_MISALIGNED), "success") != 0, "status messages");
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s EPISODES.bin\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *bytes = malloc((size_t)n);
    if (!bytes || fread(bytes, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    fclose(f);
    reader r = {bytes, bytes + n};
    need(&r, 16);
    check(memcmp(r.p, "BUGNAVEP", 8) == 0, "the file's magic");
    r.p += 8;
    check(rd_u32(&r) == 1, "the file's version");
    replay_episodes(&r);
    bad_calls();
    free(bytes);
    printf("C API checks: %u passed, %u failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
