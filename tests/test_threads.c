/* test_threads.c - concurrency: what include/texgen.h and the README say may run at once.
 *
 *  1. Racing FIRST calls into dispatch. The first call of a process detects the CPU, reads
 *     TEXGEN_ISA and publishes the active ISA (src/cpu.c, atomics, no lock). A process can make
 *     its first call only once, so each round forks a child that has never called texgen (the
 *     parent makes no texgen call before the last fork); the child starts 8 threads behind a
 *     barrier that all call into texgen first thing (tg_isa_active, tg_plan_create + tg_run_soa,
 *     tg_isa_set_cap with the cap already in force, tg_cpu_flags / tg_isa_best / tg_isa_cap).
 *     Every thread must see the same ISA, and the runs must give the scalar reference's bits.
 *     The exit status reports; 50 rounds.
 *  2. One plan shared by 8 threads running tg_run_soa and tg_run_aos on disjoint slices of big
 *     arrays (slice boundaries at odd vertex counts), for the SDK mapping, the D3D sphere map
 *     with a local viewer, the GL sphere map, a texture-matrix mode and vertex blending, on
 *     every ISA the CPU has (tg_plan_set_isa before sharing): the result equals a
 *     single-threaded run bit for bit.
 *  3. Plans created, described, explained, run and destroyed in many threads at once, and one
 *     shared plan's tg_plan_describe / tg_plan_explain read concurrently.
 *  4. tg_isa_set_cap with different values racing with runs of unforced plans: every run gives
 *     the exact-tier bits (the same on every ISA), and afterwards tg_isa_active() agrees with
 *     tg_isa_cap().
 * Built into the normal suite and run under ThreadSanitizer by scripts/sanitize.sh. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "texgen_tools.h"
#include "testutil.h"

/* src/cpu.c: the published active ISA, -1 until the first call (checked in the child to prove
 * that its calls really are the process's first). */
extern _Atomic int tg_active_isa_published;

#define NTHREADS 8

static void check_ok(tg_status s, const char *what)
{
    if (s != TG_OK) {
        print_error("%s: %d (%s)\n", what, (int)s, tg_status_str(s));
        fail();
    }
}

/* ---- modes ----------------------------------------------------------------------------------- */

static void camera(tg_state *st, tu_rng *r)
{
    for (int i = 0; i < 4; i++)
        tu_random_affine(r, st->world[i], 0.5, 2.0, 1.0, 1);
    tu_random_affine(r, st->view, 1.0, 1.0, 0.0, 0);
    st->view[14] = 25.0f;
}

typedef struct tmode {
    const char *name;
    void (*setup)(tg_state *st, tu_rng *r);
    uint32_t count; /* output components */
} tmode;

static void m_sdk(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    camera(st, r);
    st->stage[0].texcoord_index = TG_TCI_SDK_SPHEREMAP;
}

static void m_sphere_local(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    camera(st, r);
    st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
    st->normalize_normals = 1;
}

static void m_gl_sphere(tg_state *st, tu_rng *r)
{
    tg_state_init_gl(st);
    tu_random_affine(r, st->modelview, 0.5, 2.0, 0.0, 1);
    st->modelview[14] = -25.0f;
    st->stage[0].gl_texgen[0] = st->stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    st->gl_normalize = 1;
}

static void m_texmat(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    camera(st, r);
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st->stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
    st->stage[0].texture[11] = 0.25f; /* a projective third column, q not constant */
}

static void m_blend(tg_state *st, tu_rng *r)
{
    tg_state_init_d3d(st);
    camera(st, r);
    st->vertex_blend = TG_VBLEND_3WEIGHTS;
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
    st->stage[0].ttff = TG_TTFF_COUNT4;
    tu_random_affine(r, st->stage[0].texture, 0.5, 2.0, 1.0, 1);
}

static const tmode modes[] = {
    {"SDK sphere map", m_sdk, 2},
    {"D3D sphere map, local viewer", m_sphere_local, 4},
    {"GL sphere map", m_gl_sphere, 4},
    {"D3D reflection, texture matrix COUNT3|PROJECTED", m_texmat, 3},
    {"D3D blend 3 weights, position, COUNT4", m_blend, 4},
};
#define N_MODES (sizeof modes / sizeof modes[0])

/* ---- vertex data ----------------------------------------------------------------------------- */

/* SoA streams x y z nx ny nz w0 w1 w2 and an interleaved copy: 48-byte vertices, position @0,
 * normal @12, weights @24. */
typedef struct verts {
    size_t n;
    float *s[9];
    unsigned char *aos;
} verts;

#define AOS_STRIDE 48

static void verts_make(verts *v, size_t n, uint64_t seed)
{
    tu_rng r;
    tu_rng_init(&r, seed);
    v->n = n;
    for (int k = 0; k < 9; k++) {
        v->s[k] = malloc((n + 1) * sizeof(float));
        assert_non_null(v->s[k]);
    }
    v->aos = malloc(n * AOS_STRIDE + 1);
    assert_non_null(v->aos);
    for (size_t i = 0; i < n; i++) {
        double d[3];
        tu_unit_vector(&r, d);
        for (int k = 0; k < 3; k++) {
            v->s[k][i] = (float)tu_uniform(&r, -4.0, 4.0);
            v->s[3 + k][i] = (float)(d[k] * tu_uniform(&r, 0.5, 2.0));
            v->s[6 + k][i] = (float)tu_uniform(&r, 0.0, 0.33);
        }
        for (int k = 0; k < 9; k++)
            memcpy(v->aos + i * AOS_STRIDE + 4 * (size_t)k, &v->s[k][i], sizeof(float));
    }
}

static void verts_free(verts *v)
{
    for (int k = 0; k < 9; k++)
        free(v->s[k]);
    free(v->aos);
}

static tg_soa_in soa_in_at(const verts *v, size_t first)
{
    tg_soa_in in;
    memset(&in, 0, sizeof in);
    in.x = v->s[0] + first;
    in.y = v->s[1] + first;
    in.z = v->s[2] + first;
    in.nx = v->s[3] + first;
    in.ny = v->s[4] + first;
    in.nz = v->s[5] + first;
    for (int k = 0; k < 3; k++)
        in.weight[k] = v->s[6 + k] + first;
    return in;
}

static tg_aos_in aos_in_at(const verts *v, size_t first)
{
    const unsigned char *b = v->aos + first * AOS_STRIDE;
    tg_aos_in in = {
        .position = {b, 0, AOS_STRIDE},
        .normal = {b, 12, AOS_STRIDE},
        .weights = {b, 24, AOS_STRIDE},
        .weight_count = 3,
    };
    return in;
}

/* ---- 1. racing first calls ------------------------------------------------------------------- */

/* The cap the child's environment gives (the rule of tg_isa_cap: unknown or unset = no cap),
 * computed without calling texgen. */
static tg_isa env_cap(void)
{
    static const char *const names[] = {"scalar", "sse2", "avx2", "avx512"};
    const char *e = getenv("TEXGEN_ISA");
    for (int i = 0; i < 4; i++)
        if (e && strcmp(e, names[i]) == 0)
            return (tg_isa)i;
    return TG_ISA_AVX512;
}

enum { FC_N = 203 }; /* vertices per run: several vectors and an odd tail */

typedef struct fc_shared {
    pthread_barrier_t barrier;
    tg_isa cap;
    verts *v;
    tg_state st;
} fc_shared;

typedef struct fc_thread {
    fc_shared *sh;
    int id;
    int seen[3];  /* ISAs the thread saw (-1: none) */
    int status;   /* 0 ok, else a failure code */
    float out[2][FC_N];
} fc_thread;

static void *fc_main(void *arg)
{
    fc_thread *t = arg;
    fc_shared *sh = t->sh;
    for (int i = 0; i < 3; i++)
        t->seen[i] = -1;
    pthread_barrier_wait(&sh->barrier);
    switch (t->id % 4) {
    case 0:
        t->seen[0] = (int)tg_isa_active();
        break;
    case 1: {
        tg_plan *p = NULL;
        if (tg_plan_create(&sh->st, &p) != TG_OK) {
            t->status = 10;
            break;
        }
        tg_soa_in in = soa_in_at(sh->v, 0);
        tg_soa_out out = {{t->out[0], t->out[1], NULL, NULL}, 2, 0};
        if (tg_run_soa(p, &in, &out, FC_N) != TG_OK)
            t->status = 11;
        t->seen[0] = (int)tg_plan_isa(p);
        t->seen[1] = (int)tg_isa_active();
        tg_plan_destroy(p);
        break;
    }
    case 2:
        if (tg_isa_set_cap(sh->cap) != TG_OK)
            t->status = 12;
        t->seen[0] = (int)tg_isa_active();
        break;
    default: {
        uint32_t f = tg_cpu_flags();
        tg_isa best = tg_isa_best();
        tg_isa cap = tg_isa_cap();
        if (cap != sh->cap)
            t->status = 13;
        if (!tg_isa_supported(best) || (best >= TG_ISA_SSE2 && !(f & TG_CPU_SSE2)))
            t->status = 14;
        t->seen[0] = (int)tg_isa_active();
        t->seen[1] = (int)(cap < best ? cap : best);
        break;
    }
    }
    return NULL;
}

/* The child: returns its exit status (0: every check passed). */
static int fc_child(void)
{
    if (atomic_load(&tg_active_isa_published) != -1)
        return 2; /* not a first call: the parent called texgen before the fork */
    fc_shared sh;
    verts v;
    verts_make(&v, FC_N, 0xF125u);
    sh.v = &v;
    sh.cap = env_cap();
    tu_rng r;
    tu_rng_init(&r, 0xF1257u);
    m_sdk(&sh.st, &r); /* tg_state_init_* are plain data and read no global state */
    if (pthread_barrier_init(&sh.barrier, NULL, NTHREADS) != 0)
        return 3;
    fc_thread t[NTHREADS];
    pthread_t th[NTHREADS];
    memset(t, 0, sizeof t);
    for (int i = 0; i < NTHREADS; i++) {
        t[i].sh = &sh;
        t[i].id = i;
        if (pthread_create(&th[i], NULL, fc_main, &t[i]) != 0)
            return 4;
    }
    for (int i = 0; i < NTHREADS; i++)
        pthread_join(th[i], NULL);
    pthread_barrier_destroy(&sh.barrier);

    int want = (int)tg_isa_active();
    if (want != (int)(sh.cap < tg_isa_best() ? sh.cap : tg_isa_best()))
        return 5;
    /* the scalar reference's bits (exact tier: every ISA gives them) */
    float ref[2][FC_N];
    tg_plan *p = NULL;
    if (tg_plan_create(&sh.st, &p) != TG_OK || tg_plan_set_isa(p, TG_ISA_SCALAR) != TG_OK)
        return 6;
    tg_soa_in in = soa_in_at(&v, 0);
    tg_soa_out out = {{ref[0], ref[1], NULL, NULL}, 2, 0};
    if (tg_run_soa(p, &in, &out, FC_N) != TG_OK)
        return 7;
    tg_plan_destroy(p);
    int rc = 0;
    for (int i = 0; i < NTHREADS && !rc; i++) {
        if (t[i].status)
            rc = t[i].status;
        for (int k = 0; k < 3 && !rc; k++)
            if (t[i].seen[k] != -1 && t[i].seen[k] != want)
                rc = 20 + i;
        if (!rc && t[i].id % 4 == 1 && memcmp(t[i].out, ref, sizeof ref) != 0)
            rc = 30 + i;
    }
    verts_free(&v);
    return rc;
}

static void test_first_calls_race(void **state)
{
    (void)state;
    /* No texgen call in this process before the last fork: the children inherit its memory. */
    const int rounds = 50;
    for (int round = 0; round < rounds; round++) {
        fflush(NULL);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0)
            _exit(fc_child());
        int wst = 0;
        assert_int_equal(waitpid(pid, &wst, 0), pid);
        if (!WIFEXITED(wst) || WEXITSTATUS(wst) != 0) {
            print_error("round %d: child %s %d (2: not a first call, 5: active ISA is not "
                        "min(best, cap), 1x: a thread's call failed, 2x: thread x-20 saw another "
                        "ISA, 3x: thread x-30's results differ from the scalar reference)\n",
                        round, WIFEXITED(wst) ? "exit status" : "killed by signal",
                        WIFEXITED(wst) ? WEXITSTATUS(wst) : WTERMSIG(wst));
            fail();
        }
    }
    fprintf(stderr, "first calls: %d forked processes x %d threads agreed on the ISA\n", rounds,
            NTHREADS);
}

/* ---- 2. one plan, disjoint slices ------------------------------------------------------------ */

typedef struct slice_job {
    const tg_plan *plan;
    const verts *v;
    uint32_t count;
    size_t lo, hi;
    float *soa_out[4];       /* whole arrays; the thread writes [lo, hi) */
    unsigned char *aos_out;  /* whole buffer, stride 16 */
    int reps;
    tg_status status;
} slice_job;

static void *slice_main(void *arg)
{
    slice_job *j = arg;
    for (int rep = 0; rep < j->reps && j->status == TG_OK; rep++) {
        size_t n = j->hi - j->lo;
        tg_soa_in in = soa_in_at(j->v, j->lo);
        tg_soa_out out = {{NULL, NULL, NULL, NULL}, j->count, 0};
        for (uint32_t c = 0; c < j->count; c++)
            out.c[c] = j->soa_out[c] + j->lo;
        tg_status s = tg_run_soa(j->plan, &in, &out, n);
        if (s == TG_OK) {
            tg_aos_in ai = aos_in_at(j->v, j->lo);
            tg_aos_out ao = {j->aos_out + 16 * j->lo, 0, 16, j->count, 0};
            s = tg_run_aos(j->plan, &ai, &ao, n);
        }
        j->status = s;
    }
    return NULL;
}

static void test_shared_plan_disjoint(void **state)
{
    (void)state;
    const size_t n = 8 * 1237 + 13;
    verts v;
    verts_make(&v, n, tu_seed() ^ 0xD15Au);
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xD15Bu);
    float *ref[4], *got[4];
    for (int c = 0; c < 4; c++) {
        ref[c] = malloc(n * sizeof(float));
        got[c] = malloc(n * sizeof(float));
        assert_non_null(ref[c]);
        assert_non_null(got[c]);
    }
    unsigned char *aref = malloc(16 * n), *agot = malloc(16 * n);
    assert_non_null(aref);
    assert_non_null(agot);
    int runs = 0;
    for (size_t m = 0; m < N_MODES; m++)
        for (int tier = TG_TIER_EXACT; tier <= TG_TIER_FAST; tier++)
            for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
                if (!tg_isa_supported((tg_isa)isa))
                    continue;
                tg_state st;
                modes[m].setup(&st, &r);
                st.tier = (tg_tier)tier;
                tg_plan *p = NULL;
                check_ok(tg_plan_create(&st, &p), modes[m].name);
                check_ok(tg_plan_set_isa(p, (tg_isa)isa), "tg_plan_set_isa");
                uint32_t cnt = modes[m].count;
                /* single-threaded reference: the whole range in one call */
                for (int c = 0; c < 4; c++) {
                    memset(ref[c], 0x5A, n * sizeof(float));
                    memset(got[c], 0x5A, n * sizeof(float));
                }
                memset(aref, 0x5A, 16 * n);
                memset(agot, 0x5A, 16 * n);
                tg_soa_in in = soa_in_at(&v, 0);
                tg_soa_out out = {{ref[0], ref[1], ref[2], ref[3]}, cnt, 0};
                check_ok(tg_run_soa(p, &in, &out, n), "single-threaded SoA");
                tg_aos_in ai = aos_in_at(&v, 0);
                tg_aos_out ao = {aref, 0, 16, cnt, 0};
                check_ok(tg_run_aos(p, &ai, &ao, n), "single-threaded AoS");
                /* 8 threads on slices of uneven, odd sizes */
                slice_job jobs[NTHREADS];
                pthread_t th[NTHREADS];
                size_t lo = 0;
                for (int i = 0; i < NTHREADS; i++) {
                    size_t hi = i == NTHREADS - 1 ? n : lo + n / NTHREADS + (size_t)(i * 7) - 21;
                    jobs[i] = (slice_job){p, &v, cnt, lo, hi, {got[0], got[1], got[2], got[3]},
                                          agot, 3, TG_OK};
                    lo = hi;
                }
                for (int i = 0; i < NTHREADS; i++)
                    assert_int_equal(pthread_create(&th[i], NULL, slice_main, &jobs[i]), 0);
                for (int i = 0; i < NTHREADS; i++)
                    assert_int_equal(pthread_join(th[i], NULL), 0);
                for (int i = 0; i < NTHREADS; i++)
                    check_ok(jobs[i].status, "threaded run");
                char what[160];
                snprintf(what, sizeof what, "%s, tier %d, isa %s", modes[m].name, tier,
                         tg_isa_name((tg_isa)isa));
                for (uint32_t c = 0; c < 4; c++)
                    if (memcmp(ref[c], got[c], n * sizeof(float)) != 0) {
                        print_error("%s: SoA component %u: threaded != single-threaded\n", what,
                                    c);
                        fail();
                    }
                if (memcmp(aref, agot, 16 * n) != 0) {
                    print_error("%s: AoS: threaded != single-threaded\n", what);
                    fail();
                }
                /* and, in the exact tier, the AoS run computed the SoA run's bits */
                for (size_t i = 0; i < n && tier == TG_TIER_EXACT; i++)
                    for (uint32_t c = 0; c < cnt; c++) {
                        float a;
                        memcpy(&a, aref + 16 * i + 4 * c, sizeof a);
                        if (!tu_same_bits(a, ref[c][i])) {
                            print_error("%s: vertex %zu component %u: AoS %.9g, SoA %.9g\n",
                                        what, i, c, (double)a, (double)ref[c][i]);
                            fail();
                        }
                    }
                tg_plan_destroy(p);
                runs++;
            }
    fprintf(stderr, "shared plans: %d mode x tier x ISA cases, %d threads each, equal to the "
                    "single-threaded run\n",
            runs, NTHREADS);
    for (int c = 0; c < 4; c++) {
        free(ref[c]);
        free(got[c]);
    }
    free(aref);
    free(agot);
    verts_free(&v);
}

/* ---- 3. plans created and destroyed concurrently --------------------------------------------- */

enum { PL_ITERS = 150, PL_N = 37 };

typedef struct plan_job {
    int id;
    const verts *v;
    const tg_plan *shared;
    const char *shared_desc, *shared_expl;
    const char *desc[N_MODES], *expl[N_MODES]; /* expected, from a single-threaded run */
    const float *want[N_MODES];                /* expected outputs, 4 x PL_N per mode */
    int errors;
} plan_job;

static void *plan_main(void *arg)
{
    plan_job *j = arg;
    tu_rng r;
    for (int it = 0; it < PL_ITERS; it++) {
        size_t m = (size_t)(it + j->id) % N_MODES;
        tg_state st;
        tu_rng_init(&r, 0x9A11u + m); /* the same state as the reference */
        modes[m].setup(&st, &r);
        tg_plan *p = NULL;
        if (tg_plan_create(&st, &p) != TG_OK) {
            j->errors++;
            continue;
        }
        if (strcmp(tg_plan_describe(p), j->desc[m]) != 0 ||
            strcmp(tg_plan_explain(p), j->expl[m]) != 0)
            j->errors++;
        float o[4][PL_N];
        tg_soa_in in = soa_in_at(j->v, 0);
        tg_soa_out out = {{o[0], o[1], o[2], o[3]}, modes[m].count, 0};
        if (tg_run_soa(p, &in, &out, PL_N) != TG_OK)
            j->errors++;
        for (uint32_t c = 0; c < modes[m].count; c++)
            if (memcmp(o[c], j->want[m] + c * PL_N, sizeof o[c]) != 0)
                j->errors++;
        tg_plan_destroy(p);
        /* the shared plan's strings, read while other threads read them */
        if (strcmp(tg_plan_describe(j->shared), j->shared_desc) != 0 ||
            strcmp(tg_plan_explain(j->shared), j->shared_expl) != 0)
            j->errors++;
        if (strcmp(tg_status_str(TG_ERR_OVERLAP), "an output overlaps an input or another output"))
            j->errors++;
    }
    return NULL;
}

static void test_plans_concurrent(void **state)
{
    (void)state;
    verts v;
    verts_make(&v, PL_N, tu_seed() ^ 0x9A12u);
    plan_job proto;
    memset(&proto, 0, sizeof proto);
    proto.v = &v;
    tg_plan *plans[N_MODES];
    float *want[N_MODES];
    for (size_t m = 0; m < N_MODES; m++) {
        tg_state st;
        tu_rng r;
        tu_rng_init(&r, 0x9A11u + m);
        modes[m].setup(&st, &r);
        check_ok(tg_plan_create(&st, &plans[m]), modes[m].name);
        proto.desc[m] = tg_plan_describe(plans[m]);
        proto.expl[m] = tg_plan_explain(plans[m]);
        want[m] = calloc(4 * PL_N, sizeof(float));
        assert_non_null(want[m]);
        tg_soa_in in = soa_in_at(&v, 0);
        tg_soa_out out = {{want[m], want[m] + PL_N, want[m] + 2 * PL_N, want[m] + 3 * PL_N},
                          modes[m].count, 0};
        check_ok(tg_run_soa(plans[m], &in, &out, PL_N), "reference run");
        proto.want[m] = want[m];
        assert_true(strlen(proto.desc[m]) > 0);
    }
    proto.shared = plans[1];
    proto.shared_desc = proto.desc[1];
    proto.shared_expl = proto.expl[1];
    plan_job jobs[NTHREADS];
    pthread_t th[NTHREADS];
    for (int i = 0; i < NTHREADS; i++) {
        jobs[i] = proto;
        jobs[i].id = i;
        assert_int_equal(pthread_create(&th[i], NULL, plan_main, &jobs[i]), 0);
    }
    int errors = 0;
    for (int i = 0; i < NTHREADS; i++) {
        assert_int_equal(pthread_join(th[i], NULL), 0);
        errors += jobs[i].errors;
    }
    if (errors) {
        print_error("%d mismatches among %d concurrent plan lifecycles\n", errors,
                    NTHREADS * PL_ITERS);
        fail();
    }
    fprintf(stderr, "plans: %d created, described, explained, run and destroyed in %d threads\n",
            NTHREADS * PL_ITERS, NTHREADS);
    for (size_t m = 0; m < N_MODES; m++) {
        tg_plan_destroy(plans[m]);
        free(want[m]);
    }
    verts_free(&v);
}

/* ---- 4. the cap changed while unforced plans run --------------------------------------------- */

enum { CAP_ITERS = 200, CAP_N = 301 };

typedef struct cap_job {
    int id;
    const tg_plan *plan;
    const verts *v;
    const float *want; /* 2 x CAP_N */
    int errors;
} cap_job;

static void *cap_main(void *arg)
{
    cap_job *j = arg;
    for (int it = 0; it < CAP_ITERS; it++) {
        if (j->id % 2 == 0) {
            if (tg_isa_set_cap((tg_isa)((it + j->id) % 4)) != TG_OK)
                j->errors++;
        }
        float o[2][CAP_N];
        tg_soa_in in = soa_in_at(j->v, 0);
        tg_soa_out out = {{o[0], o[1], NULL, NULL}, 2, 0};
        if (tg_run_soa(j->plan, &in, &out, CAP_N) != TG_OK ||
            memcmp(o[0], j->want, sizeof o[0]) != 0 ||
            memcmp(o[1], j->want + CAP_N, sizeof o[1]) != 0)
            j->errors++;
        tg_isa a = tg_isa_active();
        if (!tg_isa_supported(a))
            j->errors++;
    }
    return NULL;
}

static void test_cap_changes_during_runs(void **state)
{
    (void)state;
    tg_isa cap0 = tg_isa_cap();
    verts v;
    verts_make(&v, CAP_N, tu_seed() ^ 0xCA9u);
    tg_state st;
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0xCA8u);
    m_sphere_local(&st, &r);
    tg_plan *p = NULL;
    check_ok(tg_plan_create(&st, &p), "plan");
    float *want = malloc(2 * CAP_N * sizeof(float));
    assert_non_null(want);
    {
        tg_plan *ps = NULL;
        check_ok(tg_plan_create(&st, &ps), "plan");
        check_ok(tg_plan_set_isa(ps, TG_ISA_SCALAR), "scalar");
        tg_soa_in in = soa_in_at(&v, 0);
        tg_soa_out out = {{want, want + CAP_N, NULL, NULL}, 2, 0};
        check_ok(tg_run_soa(ps, &in, &out, CAP_N), "scalar run");
        tg_plan_destroy(ps);
    }
    cap_job jobs[NTHREADS];
    pthread_t th[NTHREADS];
    for (int i = 0; i < NTHREADS; i++) {
        jobs[i] = (cap_job){i, p, &v, want, 0};
        assert_int_equal(pthread_create(&th[i], NULL, cap_main, &jobs[i]), 0);
    }
    int errors = 0;
    for (int i = 0; i < NTHREADS; i++) {
        assert_int_equal(pthread_join(th[i], NULL), 0);
        errors += jobs[i].errors;
    }
    tg_isa best = tg_isa_best(), cap = tg_isa_cap();
    tg_isa want_active = cap < best ? cap : best;
    if (tg_isa_active() != want_active) {
        print_error("after concurrent tg_isa_set_cap: active %s, cap %s, best %s\n",
                    tg_isa_name(tg_isa_active()), tg_isa_name(cap), tg_isa_name(best));
        fail();
    }
    if (errors) {
        print_error("%d failed or differing runs while the cap changed\n", errors);
        fail();
    }
    check_ok(tg_isa_set_cap(cap0), "restore the cap");
    assert_int_equal(tg_isa_cap(), cap0);
    tg_plan_destroy(p);
    free(want);
    verts_free(&v);
}

int main(void)
{
    /* test_first_calls_race must come first: no texgen call may precede its forks. */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_first_calls_race),
        cmocka_unit_test(test_shared_plan_disjoint),
        cmocka_unit_test(test_plans_concurrent),
        cmocka_unit_test(test_cap_changes_during_runs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
