/* test_stack.c - the stack a call uses, against the bounds README.md ("Concurrency") and
 * include/texgen.h state.
 *
 * Every entry point that runs vertices (tg_run_soa with normal and streaming stores, tg_run_aos
 * with a separate output and, for the SDK mappings, into the D3D 32-byte vertex,
 * tg_run_soa_profile, the general plan's runs, tg_eval_soa, tg_eval_aos) and plan creation,
 * for every mode of the shared mode table (tests/isa_cases.h), every tier, every ISA the CPU
 * has and counts from one vertex to two blocks and a tail, runs on a thread of our own: an
 * mmap'd stack with a PROT_NONE guard below it (GUARD bytes, more than any one frame), sized to the
 * stated bound plus what the thread itself needs, so that a call far past the bound faults (the
 * SIGSEGV handler, on an alternate stack, names the case). Before each call the unused stack below
 * the caller is painted with a pattern; after it, the lowest word no longer holding the pattern is
 * the call's high-water mark, measured from the caller's frame. The maximum per path is printed and
 * checked against the stated bounds:
 *  - STATED_ALL: every call of the float tiers (the block path's scratch block is the largest
 *    frame), and the precise tier's register-path and plan calls;
 *  - STATED_PRECISE: the precise tier's block-path and one-shot calls (the block and the
 *    double kernel's frames);
 *  - STATED_REGISTER: runs on the fused kernels and SIMD programs without intermediates (the
 *    engine's whole-range passes), the precise tier's SoA runs included; SIMD programs with
 *    intermediates (the engine's 14 KiB scratch) count as the block path.
 * Which path a run takes is read from the plan the way src/api.c dispatches.
 *
 * The bounds are the library's own: the dynamic linker's lazy binding, which the first call of
 * a libc function in a process resolves on the caller's stack (README), is kept out by one
 * unmeasured pass over every case on the main thread first.
 *
 * Under AddressSanitizer or ThreadSanitizer frames are larger (redzones, a fake stack) and
 * without optimization too, so the numbers are not those of the library as built for use: the
 * test then runs every case on a larger stack and prints what it measured without checking the
 * bounds. Under valgrind the painted words are marked defined (memcheck client requests) before
 * they are read. */
#ifndef _DEFAULT_SOURCE
#define _DEFAULT_SOURCE /* MAP_ANONYMOUS, sigaltstack */
#endif
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "internal.h"
#include "isa_cases.h"

#if defined(__has_include)
#if __has_include(<valgrind/memcheck.h>)
#include <valgrind/memcheck.h>
#define HAVE_MEMCHECK 1
#endif
#endif
#ifndef HAVE_MEMCHECK
#define VALGRIND_MAKE_MEM_UNDEFINED(a, n) ((void)0)
#define VALGRIND_MAKE_MEM_DEFINED(a, n) ((void)0)
#endif

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif
#ifndef UNDER_ASAN
#define UNDER_ASAN 0
#define NO_ASAN
#else
#define NO_ASAN __attribute__((no_sanitize_address))
#endif
#if defined(__SANITIZE_THREAD__)
#define UNDER_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define UNDER_TSAN 1
#endif
#endif
#ifndef UNDER_TSAN
#define UNDER_TSAN 0
#endif
#ifdef __OPTIMIZE__
#define OPTIMIZED 1
#else
#define OPTIMIZED 0
#endif
/* frames as the library is built for use: the bounds apply */
#define CHECKED (OPTIMIZED && !UNDER_ASAN && !UNDER_TSAN)

#if !defined(MAP_ANONYMOUS) && defined(MAP_ANON)
#define MAP_ANONYMOUS MAP_ANON
#endif

/* The bounds README.md and include/texgen.h state, in bytes (measured with the multi-stage cases
 * and the block's blend indices: 16.8 KiB, 8.3 KiB and 20.6 KiB precise with gcc 12; before
 * them: 16.3 KiB and 8.1 KiB with
 * gcc 12, 16.4 KiB and 3.4 KiB with clang 14, x86-64 release builds). */
#define STATED_ALL (18 * 1024)
#define STATED_REGISTER (9 * 1024)
/* The precise tier's block-path calls (interleaved runs, the legacy loop, profiling, one-shot
 * calls; its SoA runs are register-path calls): the scratch block and the double kernel's
 * frames, whose AVX-512 vectors spill 64 bytes each (measured 19.8 KiB with gcc 12). */
#define STATED_PRECISE (22 * 1024)

#define NMAX (2 * TG_BLOCK + 37)
static const size_t counts[] = {1, 5, 19, 37, NMAX};
#define N_COUNTS (sizeof counts / sizeof counts[0])

#define PAINT UINT64_C(0x9E3779B97F4A7C15)
/* the part of the stack just below the caller's frame that is not painted (the painting and
 * scanning functions' own frames live there); a call using less reads as this much */
#define UNPAINTED 512

enum path { P_BLOCK, P_REGISTER, P_PLAN, P_EVAL, P_PRECISE, P_COUNT };
static const char *const path_names[P_COUNT] = {
    "block path (runs)",
    "fused kernels and programs without intermediates (runs)",
    "tg_plan_create / tg_plan_create_general",
    "tg_eval_soa / tg_eval_aos (plan creation and run)",
    "precise tier, block path and one-shot calls",
};

enum entry {
    E_CREATE,
    E_CREATE_GENERAL,
    E_SOA,
    E_SOA_STREAM,
    E_AOS,
    E_AOS_REC32,
    E_PROFILE,
    E_GENERAL_SOA,
    E_GENERAL_AOS,
    E_EVAL_SOA,
    E_EVAL_AOS,
    E_COUNT
};
static const char *const entry_names[E_COUNT] = {
    "tg_plan_create",     "tg_plan_create_general",
    "tg_run_soa",         "tg_run_soa STREAM",
    "tg_run_aos",         "tg_run_aos 32-byte vertex",
    "tg_run_soa_profile", "general tg_run_soa",
    "general tg_run_aos", "tg_eval_soa",
    "tg_eval_aos",
};

typedef struct call {
    enum entry e;
    const tg_state *st;
    const tg_plan *p;
    const tg_soa_in *si;
    const tg_soa_out *so;
    const tg_aos_in *ai;
    const tg_aos_out *ao;
    size_t n;
    double *ns;
} call;

/* ---- the measuring thread's stack -------------------------------------------------------------
 */

/* PROT_NONE below the stack: a frame larger than one page could step over a single guard page
 * and touch whatever lies below it */
#define GUARD (64 * 1024)

static unsigned char *g_map; /* guard + stack */
static size_t g_map_bytes;
static uintptr_t g_stack_lo; /* lowest byte of the stack (just above the guard) */
static char g_case[256];     /* the case running, for the overflow message */
static unsigned char *g_altstack;

static void on_segv(int sig, siginfo_t *si, void *ctx)
{
    (void)ctx;
    uintptr_t a = (uintptr_t)si->si_addr;
    int guard = g_map && a >= (uintptr_t)g_map && a < g_stack_lo;
    static const char msg[] = "test_stack: stack overflow into the guard in: ";
    static const char other[] = "test_stack: SIGSEGV in: ";
    ssize_t w = guard ? write(2, msg, sizeof msg - 1) : write(2, other, sizeof other - 1);
    w = write(2, g_case, strlen(g_case));
    w = write(2, "\n", 1);
    (void)w;
    if (guard)
        _exit(1);
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Paint [g_stack_lo, hi) and find its lowest changed word; neither calls anything. */
NO_ASAN __attribute__((noinline)) static void paint(uintptr_t hi)
{
    VALGRIND_MAKE_MEM_UNDEFINED((void *)g_stack_lo, hi - g_stack_lo);
    for (volatile uint64_t *w = (volatile uint64_t *)g_stack_lo; (uintptr_t)w < hi; w++)
        *w = PAINT;
}

NO_ASAN __attribute__((noinline)) static uintptr_t lowest_changed(uintptr_t hi)
{
    VALGRIND_MAKE_MEM_DEFINED((void *)g_stack_lo, hi - g_stack_lo);
    const volatile uint64_t *w = (const volatile uint64_t *)g_stack_lo;
    while ((uintptr_t)w < hi && *w == PAINT)
        w++;
    return (uintptr_t)w;
}

static tg_status do_call(const call *c)
{
    tg_plan *p = NULL;
    tg_status s;
    switch (c->e) {
    case E_CREATE:
    case E_CREATE_GENERAL:
        s = c->e == E_CREATE ? tg_plan_create(c->st, &p) : tg_plan_create_general(c->st, &p);
        tg_plan_destroy(p);
        return s;
    case E_SOA:
    case E_SOA_STREAM:
    case E_GENERAL_SOA:
        return tg_run_soa(c->p, c->si, c->so, c->n);
    case E_AOS:
    case E_AOS_REC32:
    case E_GENERAL_AOS:
        return tg_run_aos(c->p, c->ai, c->ao, c->n);
    case E_PROFILE:
        return tg_run_soa_profile(c->p, c->si, c->so, c->n, c->ns);
    case E_EVAL_SOA:
        return tg_eval_soa(c->st, c->si, c->so, c->n);
    case E_EVAL_AOS:
        return tg_eval_aos(c->st, c->ai, c->ao, c->n);
    default:
        return TG_ERR_ENUM;
    }
}

static tg_status (*volatile g_do_call)(const call *) = do_call;

/* The stack `c` uses below this function's frame. */
__attribute__((noinline)) static size_t measure(const call *c, tg_status *status)
{
    uintptr_t top = (uintptr_t)__builtin_frame_address(0);
    uintptr_t hi = (top - UNPAINTED) & ~(uintptr_t)7;
    paint(hi);
    *status = g_do_call(c);
    return top - lowest_changed(hi);
}

/* ---- the cases ------------------------------------------------------------------------------ */

/* Which path src/api.c takes for a run of plan p (tg_run_soa, tg_run_aos). */
static enum path soa_path(const tg_plan *p, const tg_soa_in *in, const tg_soa_out *out)
{
    const tg_kernels *k = tg_kernels_for(p);
    if (k->engine && p->prog[0]) { /* the engine: a scratch of its own when chunked */
        uint32_t ks = tg_in_tex_size(p, in);
        const tg_prog *g = p->prog[ks <= 4 ? ks : 0];
        (void)out;
        return g->scratch ? P_BLOCK : P_REGISTER;
    }
    if (k->engine && p->front)
        return P_BLOCK;
    tg_fused fu = p->fused;
    if (p->sphere_fused_gl_tex && out->count > 2 && in->texcoord_size[0] > 2)
        fu = TG_FUSED_NONE;
    return fu != TG_FUSED_NONE && k->fused[fu] ? P_REGISTER : P_BLOCK;
}

static enum path aos_path(const tg_plan *p)
{
    const tg_kernels *k = tg_kernels_for(p);
    return p->fused != TG_FUSED_NONE && k->fused_aos[p->fused] ? P_REGISTER : P_BLOCK;
}

typedef struct worst {
    size_t bytes;
    char what[256];
} worst;

typedef struct job {
    ic_table modes;
    ic_data d;
    unsigned char *vb;   /* 64-byte vertices: position @0, normal @12, weights @24, tex @36 */
    unsigned char *vb32; /* 32-byte vertices: position @0, normal @12, (tu, tv) @24 */
    unsigned char *ob;   /* interleaved output, 16-byte stride (64 for several stages) */
    float *out[4];
    worst w[P_COUNT];
    size_t runs;
    int warm; /* the unmeasured pass (lazy binding done on the main thread) */
    int failed;
} job;

static void record(job *j, enum path path, size_t bytes, tg_status s, const char *what)
{
    if (s != TG_OK) {
        fprintf(stderr, "%s: returned %d (%s)\n", what, (int)s, tg_status_str(s));
        j->failed = 1;
    }
    j->runs += !j->warm;
    if (bytes > j->w[path].bytes) {
        j->w[path].bytes = bytes;
        snprintf(j->w[path].what, sizeof j->w[path].what, "%s", what);
    }
}

static void run_case(job *j, const ic_mode *m, tg_tier tier, tg_isa isa)
{
    tg_state st = m->st;
    st.tier = tier;
    tg_plan *p = NULL, *g = NULL;
    if (tg_plan_create(&st, &p) != TG_OK || tg_plan_set_isa(p, isa) != TG_OK ||
        tg_plan_create_general(&st, &g) != TG_OK || tg_plan_set_isa(g, isa) != TG_OK) {
        fprintf(stderr, "%s: plan creation failed\n", m->name);
        j->failed = 1;
        tg_plan_destroy(p);
        tg_plan_destroy(g);
        return;
    }
    tg_soa_in si;
    ic_soa_in(m, &j->d, 0, &si);
    tg_soa_out so = {{j->out[0], j->out[1], j->out[2], j->out[3]}, m->ncomp, 0};
    tg_aos_in ai = {{j->vb, 0, 64},
                    {j->vb, 12, 64},
                    {j->vb, 24, 64}, 3,
                    {{j->vb, 36, 64}},
                    {m->tex_count},
                    {NULL, 0, 0},
                    0};
    tg_aos_out ao = {j->ob, 0, 16, m->ncomp, 0};
    int sdk = st.api == TG_API_D3D && (st.stage[0].texcoord_index == TG_TCI_SDK_SPHEREMAP ||
                                       st.stage[0].texcoord_index == TG_TCI_LEGACY_SDK_SPHEREMAP);
    tg_aos_in ai32 = {
        {NULL, 0, 0}, {j->vb32, 12, 32}, {NULL, 0, 0}, 0, {{NULL, 0, 0}}, {0}, {NULL, 0, 0}, 0};
    tg_aos_out ao32 = {j->vb32, 24, 32, 2, 0};
    double ns[TG_MAX_PLAN_STAGES + 2];
    memset(ns, 0, sizeof ns);
    tg_isa cap = tg_isa_cap();
    for (size_t ci = 0; ci < N_COUNTS; ci++) {
        for (int e = 0; e < E_COUNT; e++) {
            if (e == E_AOS_REC32 && !sdk)
                continue;
            if ((e == E_CREATE || e == E_CREATE_GENERAL) && ci > 0)
                continue;
            tg_soa_out sos = so;
            if (e == E_SOA_STREAM)
                sos.flags = TG_OUT_STREAM;
            call c = {(enum entry)e,
                      &st,
                      e == E_GENERAL_SOA || e == E_GENERAL_AOS ? g : p,
                      &si,
                      &sos,
                      e == E_AOS_REC32 ? &ai32 : &ai,
                      e == E_AOS_REC32 ? &ao32 : &ao,
                      counts[ci],
                      ns};
            enum path path;
            switch (e) {
            case E_CREATE:
            case E_CREATE_GENERAL:
                path = P_PLAN;
                break;
            case E_SOA:
            case E_SOA_STREAM:
            case E_GENERAL_SOA:
                path = soa_path(c.p, &si, &sos);
                break;
            case E_AOS:
            case E_AOS_REC32:
            case E_GENERAL_AOS:
                path = aos_path(c.p);
                break;
            case E_PROFILE:
                path = P_BLOCK;
                break;
            default:
                path = P_EVAL;
                break;
            }
            if (tier == TG_TIER_PRECISE && path != P_REGISTER && path != P_PLAN)
                path = P_PRECISE;
            snprintf(g_case, sizeof g_case, "%s, mode \"%s\", tier %d, isa %s, n = %zu",
                     entry_names[e], m->name, (int)tier, tg_isa_name(isa), counts[ci]);
            if (e == E_EVAL_SOA || e == E_EVAL_AOS)
                tg_isa_set_cap(isa); /* the one-shot calls run on the active ISA */
            tg_status s = TG_OK;
            size_t bytes = 0;
            if (j->warm)
                s = g_do_call(&c);
            else
                bytes = measure(&c, &s);
            if (e == E_EVAL_SOA || e == E_EVAL_AOS)
                tg_isa_set_cap(cap);
            record(j, path, bytes, s, g_case);
        }
    }
    tg_plan_destroy(p);
    tg_plan_destroy(g);
}

/* Several stages (the multi-stage block path: the block, per-stage streams; SoA, interleaved
 * and one-shot): an 8-stage D3D state with every source and indexed blending off and on (two
 * weights, a palette of 4), and a 4-unit GL state. The outputs: stage i's into out[i % 4]
 * with count 1 (disjoint single arrays), interleaved into ob at offset 4 i. */
static void run_multi_case(job *j, tg_tier tier, tg_isa isa)
{
    static const float palette[4][16] = {
        {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1},
        {0.5f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1},
        {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1},
        {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 1, 1}};
    static const uint32_t srcs[8] = {TG_TCI_PASSTHRU,
                                     TG_TCI_CAMERASPACENORMAL,
                                     TG_TCI_CAMERASPACEPOSITION,
                                     TG_TCI_CAMERASPACEREFLECTIONVECTOR,
                                     TG_TCI_SPHEREMAP,
                                     TG_TCI_PASSTHRU,
                                     TG_TCI_SDK_SPHEREMAP,
                                     TG_TCI_CAMERASPACEREFLECTIONVECTOR};
    static uint8_t idx[NMAX][4];
    for (size_t i = 0; i < NMAX; i++)
        for (int k = 0; k < 4; k++)
            idx[i][k] = (uint8_t)((i + (size_t)k) % 4);
    for (int variant = 0; variant < 3; variant++) {
        tg_state st;
        if (variant < 2) {
            tg_state_init_d3d(&st);
            st.stage_count = 8;
            for (int k = 0; k < 8; k++) {
                /* (the SDK mapping takes no blending: indexed variants replace it) */
                uint32_t src = variant == 1 && k == 6 ? TG_TCI_CAMERASPACENORMAL : srcs[k];
                st.stage[k].texcoord_index = src | (uint32_t)(k % 2);
                st.stage[k].ttff = src == TG_TCI_SDK_SPHEREMAP ? 0u : (uint32_t)(k % 4 + 1);
            }
            if (variant == 1) {
                st.indexed_vertex_blend = 1;
                st.vertex_blend = TG_VBLEND_2WEIGHTS;
                st.palette = palette;
                st.palette_size = 4;
            }
        } else {
            tg_state_init_gl(&st);
            st.stage_count = 4;
            st.stage[1].gl_texgen[0] = st.stage[1].gl_texgen[1] = TG_GL_SPHERE_MAP;
            for (int c = 0; c < 3; c++) {
                st.stage[2].gl_texgen[c] = TG_GL_REFLECTION_MAP;
                st.stage[3].gl_texgen[c] = TG_GL_NORMAL_MAP;
            }
            st.stage[3].gl_texgen[3] = TG_GL_EYE_LINEAR;
        }
        st.tier = tier;
        tg_plan *p = NULL;
        if (tg_plan_create(&st, &p) != TG_OK || tg_plan_set_isa(p, isa) != TG_OK) {
            fprintf(stderr, "multi-stage variant %d: plan creation failed\n", variant);
            j->failed = 1;
            tg_plan_destroy(p);
            return;
        }
        tg_soa_in si;
        ic_soa_in(&j->modes.m[0], &j->d, 0, &si);
        si.texcoord_size[0] = 2;
        for (int k = 0; k < 3; k++)
            si.texcoord[1][k] = si.texcoord[0][k + 1];
        si.texcoord_size[1] = 3;
        si.blend_indices = &idx[0][0];
        si.blend_indices_type = TG_VF_INDICES_UBYTE4;
        tg_soa_out so[8];
        tg_aos_out ao[8];
        static float o8[8][NMAX];
        for (uint32_t i = 0; i < st.stage_count; i++) {
            so[i] = (tg_soa_out){{o8[i]}, 1, 0};
            /* (the SDK mapping writes 2 components) */
            so[i].count = variant == 0 && i == 6 ? 0 : 1;
            ao[i] = (tg_aos_out){j->ob, 8 * (size_t)i, 64, 1, 0};
        }
        if (variant == 0) { /* stage 6 (SDK) needs 2: stage 6 and 7 share o8[6], o8[7] apart */
            so[6] = (tg_soa_out){{o8[6], o8[7]}, 2, 0};
            so[7] = (tg_soa_out){{j->out[0]}, 1, 0};
            ao[6].count = 2;
        }
        tg_aos_in ai = {{j->vb, 0, 64},
                        {j->vb, 12, 64},
                        {j->vb, 24, 64}, 3,
                        {{j->vb, 36, 64}, {j->vb, 40, 64}},
                        {2, 3},
                        {j->vb, 60, 64},
                        TG_VF_INDICES_UBYTE4};
        for (size_t i = 0; i < NMAX; i++)
            memcpy(j->vb + 64 * i + 60, idx[i], 4);
        static const enum entry es[] = {E_SOA, E_AOS, E_EVAL_SOA, E_EVAL_AOS};
        tg_isa cap = tg_isa_cap();
        for (size_t ci = 0; ci < N_COUNTS; ci++)
            for (size_t e = 0; e < sizeof es / sizeof es[0]; e++) {
                call c = {es[e], &st, p, &si, so, &ai, ao, counts[ci], NULL};
                enum path path = es[e] == E_SOA || es[e] == E_AOS ? P_BLOCK : P_EVAL;
                if (tier == TG_TIER_PRECISE)
                    path = P_PRECISE;
                snprintf(g_case, sizeof g_case,
                         "%s, %s stages, tier %d, isa %s, n = %zu", entry_names[es[e]],
                         variant == 0   ? "8 D3D"
                         : variant == 1 ? "8 D3D indexed"
                                        : "4 GL",
                         (int)tier, tg_isa_name(isa), counts[ci]);
                if (es[e] == E_EVAL_SOA || es[e] == E_EVAL_AOS)
                    tg_isa_set_cap(isa);
                tg_status s = TG_OK;
                size_t bytes = 0;
                if (j->warm)
                    s = g_do_call(&c);
                else
                    bytes = measure(&c, &s);
                if (es[e] == E_EVAL_SOA || es[e] == E_EVAL_AOS)
                    tg_isa_set_cap(cap);
                record(j, path, bytes, s, g_case);
            }
        tg_plan_destroy(p);
    }
}

static void all_cases(job *j)
{
    for (size_t m = 0; m < j->modes.count; m++)
        for (int tier = TG_TIER_EXACT; tier <= TG_TIER_PRECISE; tier++)
            for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++)
                if (tg_isa_supported((tg_isa)isa))
                    run_case(j, &j->modes.m[m], (tg_tier)tier, (tg_isa)isa);
    for (int tier = TG_TIER_EXACT; tier <= TG_TIER_PRECISE; tier++)
        for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++)
            if (tg_isa_supported((tg_isa)isa))
                run_multi_case(j, (tg_tier)tier, (tg_isa)isa);
}

static void *stack_main(void *arg)
{
    job *j = arg;
    /* the SIGSEGV handler's stack; the thread's own (AddressSanitizer sets one) comes back
     * before the thread ends */
    stack_t ss = {.ss_sp = g_altstack, .ss_size = 64 * 1024, .ss_flags = 0}, old;
    if (sigaltstack(&ss, &old) != 0) {
        j->failed = 1;
        return NULL;
    }
    all_cases(j);
    sigaltstack(&old, NULL);
    return NULL;
}

/* What a thread on a stack of ours needs above the frame that makes the calls (the thread's
 * TLS and control block, which glibc places at the top of a caller-given stack, and the start
 * routine's frames). */
static void *overhead_main(void *arg)
{
    *(uintptr_t *)arg = (uintptr_t)__builtin_frame_address(0);
    return NULL;
}

static int run_on_stack(void *(*fn)(void *), void *arg, size_t stack_bytes)
{
    size_t pg = (size_t)sysconf(_SC_PAGESIZE);
    stack_bytes = (stack_bytes + pg - 1) / pg * pg;
    g_map_bytes = GUARD + stack_bytes;
    g_map = mmap(NULL, g_map_bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(g_map != MAP_FAILED);
    assert_int_equal(mprotect(g_map, GUARD, PROT_NONE), 0);
    g_stack_lo = (uintptr_t)g_map + GUARD;
    pthread_attr_t a;
    assert_int_equal(pthread_attr_init(&a), 0);
    assert_int_equal(pthread_attr_setstack(&a, (void *)g_stack_lo, stack_bytes), 0);
    pthread_t t;
    int rc = pthread_create(&t, &a, fn, arg);
    if (rc == 0)
        rc = pthread_join(t, NULL);
    pthread_attr_destroy(&a);
    munmap(g_map, g_map_bytes);
    g_map = NULL;
    return rc;
}

static void test_stack_bound(void **state)
{
    (void)state;
    static job j;
    memset(&j, 0, sizeof j);
    ic_build(&j.modes, tu_seed());
    ic_data_alloc(&j.d, NMAX);
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x57AC4u);
    ic_mode any;
    memset(&any, 0, sizeof any);
    any.st.vertex_blend = 3;
    for (size_t i = 0; i < NMAX; i++) {
        ic_ordinary_vertex(&any, &r, &j.d, i);
        if (i % 4 == 3) /* the robust paths of normalization and the sphere maps too */
            ic_hard_vertex(&r, &j.d, i);
    }
    j.vb = calloc(NMAX, 64);
    j.vb32 = calloc(NMAX, 32);
    j.ob = calloc(NMAX, 64); /* (the multi-stage cases: 64-byte output records) */
    assert_non_null(j.vb);
    assert_non_null(j.vb32);
    assert_non_null(j.ob);
    for (int k = 0; k < 4; k++) {
        j.out[k] = calloc(NMAX, sizeof(float));
        assert_non_null(j.out[k]);
    }
    for (size_t i = 0; i < NMAX; i++) {
        for (int k = 0; k < 13; k++)
            memcpy(j.vb + 64 * i + 4 * (size_t)k, &j.d.f[k][i], 4);
        for (int k = 0; k < 6; k++)
            memcpy(j.vb32 + 32 * i + 4 * (size_t)k, &j.d.f[k][i], 4);
    }

    g_altstack = malloc(64 * 1024);
    assert_non_null(g_altstack);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_segv;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigemptyset(&sa.sa_mask);
    assert_int_equal(sigaction(SIGSEGV, &sa, NULL), 0);

    /* the thread's own needs above its calls, then a stack of those + the bound + the
     * unpainted part + a page for the measuring frames */
    const size_t big = 1024 * 1024;
    uintptr_t frame = 0;
    assert_int_equal(run_on_stack(overhead_main, &frame, big), 0);
    size_t overhead = (size_t)(g_stack_lo + big - frame);
    size_t stack = overhead + STATED_PRECISE + UNPAINTED + 4096;
    if (!CHECKED)
        stack = big;
    j.warm = 1;
    all_cases(&j);
    j.warm = 0;
    assert_int_equal(run_on_stack(stack_main, &j, stack), 0);

    fprintf(stderr, "stack of %zu calls on a %zu-byte thread stack (%zu for the thread itself)%s\n",
            j.runs, stack, overhead,
            CHECKED ? "" : "; a sanitizer or unoptimized build: the bounds are not checked");
    for (int k = 0; k < P_COUNT; k++)
        fprintf(stderr, "  %-52s max %6zu bytes (%.1f KiB): %s\n", path_names[k], j.w[k].bytes,
                (double)j.w[k].bytes / 1024.0, j.w[k].what);
    assert_false(j.failed);
    if (CHECKED) {
        for (int k = 0; k < P_COUNT; k++) {
            size_t bound = k == P_PRECISE ? STATED_PRECISE : STATED_ALL;
            if (j.w[k].bytes > bound) {
                print_error("%s: %zu bytes of stack, above the stated %zu\n", path_names[k],
                            j.w[k].bytes, bound);
                j.failed = 1;
            }
        }
        if (j.w[P_REGISTER].bytes > STATED_REGISTER) {
            print_error("%s: %zu bytes of stack, above the stated %d\n", path_names[P_REGISTER],
                        j.w[P_REGISTER].bytes, STATED_REGISTER);
            j.failed = 1;
        }
        assert_false(j.failed);
    }
    free(g_altstack);
    for (int k = 0; k < 4; k++)
        free(j.out[k]);
    free(j.vb);
    free(j.vb32);
    free(j.ob);
    ic_data_free(&j.d);
    ic_table_free(&j.modes);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stack_bound),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
