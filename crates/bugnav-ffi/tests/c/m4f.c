/* The C interface from C on a Cortex-M4F: a freestanding program (no C library) linked
 * with the bare-metal static library (thumbv7em-none-eabihf), run under QEMU's
 * mps2-an386 by .ci/firmware-test.sh. It replays the recorded episodes embedded at
 * EPISODES through bugnav_controller_init/step/events/state_label and checks every
 * command, event and label against the recording, bit for bit; it prints one line per
 * episode over semihosting and exits QEMU with status 0 only if all were reproduced.
 * Compiling it also checks the header's _Static_asserts with 4-byte pointers.
 */
#include "bugnav.h"

#include <stddef.h>
#include <stdint.h>

/* The episodes, embedded by the assembler. */
__asm__(".section .rodata.episodes,\"a\"\n"
        ".balign 8\n"
        ".global episodes_start\n"
        "episodes_start:\n"
        ".incbin \"" EPISODES "\"\n"
        ".global episodes_end\n"
        "episodes_end:\n"
        ".text\n");
extern const unsigned char episodes_start[], episodes_end[];

/* ---- semihosting: the host's console and exit, through the debugger trap ---- */
static int semihost(int op, const void *arg) {
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}
static void print(const char *s) { semihost(0x04, s); /* SYS_WRITE0 */ }
static void print_u32(uint32_t x) {
    char buf[11];
    int i = 10;
    buf[i] = 0;
    do {
        buf[--i] = (char)('0' + x % 10);
        x /= 10;
    } while (x);
    print(buf + i);
}
static void __attribute__((noreturn)) finish(int ok) {
    /* SYS_EXIT: ADP_Stopped_ApplicationExit is a success, anything else a failure. */
    semihost(0x18, (const void *)(uintptr_t)(ok ? 0x20026 : 0x20023));
    for (;;) {
    }
}

/* ---- the recording's little-endian fields ---- */
typedef struct {
    const unsigned char *p, *end;
} reader;
static int short_of(reader *r, size_t n) { return (size_t)(r->end - r->p) < n; }
static uint64_t rd(reader *r, int n) {
    uint64_t x = 0;
    if (short_of(r, (size_t)n)) {
        print("error: the embedded episodes are cut short\n");
        finish(0);
    }
    for (int i = 0; i < n; i++) x |= (uint64_t)r->p[i] << (8 * i);
    r->p += n;
    return x;
}
static double rd_f64(reader *r) {
    union {
        uint64_t u;
        double d;
    } v = {rd(r, 8)};
    return v.d;
}
static uint64_t bits(double d) {
    union {
        double d;
        uint64_t u;
    } v = {d};
    return v.u;
}

static _Alignas(8) unsigned char block[16384];
static double ring[512];

int main(void) {
    reader r = {episodes_start, episodes_end};
    rd(&r, 8); /* the magic, checked by the Rust side's tests */
    if (rd(&r, 4) != 1) {
        print("error: not version 1\n");
        finish(0);
    }
    uint32_t count = (uint32_t)rd(&r, 4), reproduced = 0;
    for (uint32_t e = 0; e < count; e++) {
        uint32_t name_len = (uint32_t)rd(&r, 4);
        char name[32];
        if (name_len >= sizeof name || short_of(&r, name_len)) finish(0);
        for (uint32_t i = 0; i < name_len; i++) name[i] = (char)r.p[i];
        name[name_len] = 0;
        r.p += name_len;
        bugnav_params params;
        params.seed = rd(&r, 8);
        params.tick_rate = rd_f64(&r);
        params.false_positive = rd_f64(&r);
        params.false_negative = rd_f64(&r);
        params.false_negative_model = (uint32_t)rd(&r, 4);
        params.ring_capacity = (uint32_t)rd(&r, 4);
        uint32_t ticks = (uint32_t)rd(&r, 4);
        bugnav_controller *ctrl = 0;
        if (params.ring_capacity > sizeof ring / sizeof ring[0] ||
            bugnav_controller_init(block, sizeof block, name, &params, &ctrl) != BUGNAV_OK) {
            print("error: cannot build ");
            print(name);
            print("\n");
            finish(0);
        }
        uint32_t differ = 0;
        for (uint32_t t = 0; t < ticks; t++) {
            bugnav_observation obs;
            obs.tick = (uint32_t)rd(&r, 4);
            obs.heading = rd_f64(&r);
            obs.position_x = rd_f64(&r);
            obs.position_y = rd_f64(&r);
            obs.target_rel_x = rd_f64(&r);
            obs.target_rel_y = rd_f64(&r);
            obs.target_range = rd_f64(&r);
            obs.target_bearing = rd_f64(&r);
            obs.beacon_intensity = rd_f64(&r);
            obs.beacon_bearing = rd_f64(&r);
            for (uint32_t i = 0; i < BUGNAV_NUM_RAYS; i++) obs.scan[i] = rd_f64(&r);
            for (uint32_t i = 0; i < params.ring_capacity; i++) ring[i] = rd_f64(&r);
            obs.ring_len = params.ring_capacity;
            obs.ring = ring;
            uint64_t v = bits(rd_f64(&r)), w = bits(rd_f64(&r));
            uint32_t events = (uint32_t)rd(&r, 4), label_len = (uint32_t)rd(&r, 4);
            if (short_of(&r, label_len)) finish(0);
            const unsigned char *label = r.p;
            r.p += label_len;

            bugnav_twist cmd;
            uint32_t got_events;
            char got[32];
            int same = bugnav_controller_step(ctrl, &obs, &cmd) == BUGNAV_OK &&
                       bugnav_controller_events(ctrl, &got_events) == BUGNAV_OK &&
                       bugnav_controller_state_label(ctrl, got, sizeof got) == BUGNAV_OK &&
                       bits(cmd.v) == v && bits(cmd.w) == w && got_events == events;
            for (uint32_t i = 0; same && i <= label_len; i++) same = i == label_len ? got[i] == 0 : got[i] == (char)label[i];
            differ += !same;
        }
        print("c episode ");
        print_u32(e);
        print(" (");
        print(name);
        print("): ");
        print_u32(ticks);
        if (differ == 0) {
            print(" ticks, every command, event and label equal to the simulator's bit for bit\n");
            reproduced++;
        } else {
            print(" ticks, ");
            print_u32(differ);
            print(" differ\n");
        }
    }
    print("c done: ");
    print_u32(reproduced);
    print(" of ");
    print_u32(count);
    print(" recordings reproduced\n");
    finish(reproduced == count && r.p == r.end);
}

/* ---- start-up: the vector table, .data and .bss, the FPU ---- */
extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _stack_top[];

void reset(void) {
    uint32_t *src = _sidata, *dst = _sdata;
    while (dst < _edata) *dst++ = *src++;
    for (dst = _sbss; dst < _ebss;) *dst++ = 0;
    /* CP10 and CP11 full access: the hard-float ABI passes doubles in the FPU's registers. */
    *(volatile uint32_t *)0xE000ED88 |= 0xFu << 20;
    __asm__ volatile("dsb\n isb" ::: "memory");
    main();
    finish(0);
}

static void fault(void) {
    print("error: a fault\n");
    finish(0);
}

/* The stack's top, then the reset handler and the faults' (the first 7 exceptions). */
__attribute__((section(".vectors"), used)) static const struct {
    uint32_t *stack_top;
    void (*handlers[15])(void);
} vectors = {_stack_top, {reset, fault, fault, fault, fault, fault}};
