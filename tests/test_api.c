/* test_api.c - every error path of the public API: the exact status, that nothing is written
 * (outputs are filled with a canary and compared byte for byte), that tg_plan_create leaves
 * *plan NULL on error, and the accepted neighbours of each error (adjacent but disjoint
 * buffers, in-place ProcessVertices with disjoint fields, unneeded NULL streams). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "texgen_tools.h"
#include "testutil.h"

/* ---- allocation failure ------------------------------------------------------------------------
 * To reach TG_ERR_NOMEM, the test executable interposes malloc, calloc and aligned_alloc
 * (glibc forwards to its __libc_* entry points) and makes them fail on request. Elsewhere the
 * test is skipped. */
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define ALLOC_HOOK 1
extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_memalign(size_t align, size_t size);
static volatile int alloc_fail;  /* fail every allocation while set */
static volatile int alloc_calls; /* allocations seen while failing */
void *malloc(size_t size)
{
    if (alloc_fail) {
        alloc_calls++;
        return NULL;
    }
    return __libc_malloc(size);
}
void *calloc(size_t n, size_t size)
{
    if (alloc_fail) {
        alloc_calls++;
        return NULL;
    }
    return __libc_calloc(n, size);
}
void *aligned_alloc(size_t align, size_t size)
{
    if (alloc_fail) {
        alloc_calls++;
        return NULL;
    }
    return __libc_memalign(align, size);
}
#endif

#define NV 16     /* vertices in the standard buffers */
#define POOL 1024 /* floats in the shared pool used to build overlapping streams */

/* ---- canaries ------------------------------------------------------------------------------ */

static unsigned char canary_byte(size_t i)
{
    return (unsigned char)(0xA5u ^ (i * 37u));
}

static void fill_canary(void *p, size_t bytes)
{
    unsigned char *b = p;
    for (size_t i = 0; i < bytes; i++)
        b[i] = canary_byte(i);
}

static int canary_intact(const void *p, size_t bytes)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < bytes; i++)
        if (b[i] != canary_byte(i))
            return 0;
    return 1;
}

/* ---- standard buffers ---------------------------------------------------------------------- */

typedef struct bufs {
    float pos[3][NV], nrm[3][NV], w[3][NV], tex[4][NV];
    float out[4][NV];
    tg_soa_in in;
    tg_soa_out o;
} bufs;

static void bufs_init(bufs *b)
{
    memset(b, 0, sizeof *b);
    for (int i = 0; i < NV; i++) {
        for (int k = 0; k < 3; k++) {
            b->pos[k][i] = (float)(0.25 * (i + 1) * (k + 1) - 1.5);
            b->nrm[k][i] = (float)(k == 2 ? -1.0 : 0.125 * (i % 5) - 0.25);
            b->w[k][i] = 0.2f;
        }
        for (int k = 0; k < 4; k++)
            b->tex[k][i] = (float)(0.0625 * i + 0.5 * k);
    }
    b->in.x = b->pos[0];
    b->in.y = b->pos[1];
    b->in.z = b->pos[2];
    b->in.nx = b->nrm[0];
    b->in.ny = b->nrm[1];
    b->in.nz = b->nrm[2];
    for (int k = 0; k < 3; k++)
        b->in.weight[k] = b->w[k];
    for (int k = 0; k < 4; k++)
        b->in.texcoord[0][k] = b->tex[k];
    b->in.texcoord_size[0] = 4;
    for (int k = 0; k < 4; k++)
        b->o.c[k] = b->out[k];
    b->o.count = 4;
    fill_canary(b->out, sizeof b->out);
}

/* A D3D state that reads every stream: 3-weight blending, local-viewer reflection, COUNT4. */
static void d3d_full(tg_state *st)
{
    tg_state_init_d3d(st);
    st->vertex_blend = TG_VBLEND_3WEIGHTS;
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
    st->stage[0].ttff = TG_TTFF_COUNT4;
}

/* A GL state with a different mode on each coordinate (EYE, OBJECT, NORMAL_MAP, NONE). */
static void gl_mixed(tg_state *st)
{
    tg_state_init_gl(st);
    st->stage[0].gl_texgen[0] = TG_GL_EYE_LINEAR;
    st->stage[0].gl_texgen[1] = TG_GL_OBJECT_LINEAR;
    st->stage[0].gl_texgen[2] = TG_GL_NORMAL_MAP;
    st->stage[0].gl_texgen[3] = TG_GL_NONE;
}

/* ---- expectation helpers ------------------------------------------------------------------- */

/* tg_plan_create must fail with `want`, set *plan to NULL; the one-shot tg_eval_soa and
 * tg_eval_aos must fail the same way and leave their outputs alone. */
static void expect_plan_error_at(const tg_state *st, tg_status want, const char *what, int line)
{
    static int sentinel;
    tg_plan *p = (tg_plan *)(void *)&sentinel;
    tg_status s = tg_plan_create(st, &p);
    if (s != want || p != NULL) {
        print_error("line %d (%s): tg_plan_create returned %d (%s), plan %s; want %d (%s)\n", line,
                    what, (int)s, tg_status_str(s), p ? "not NULL" : "NULL", (int)want,
                    tg_status_str(want));
        if (s == TG_OK && p != (tg_plan *)(void *)&sentinel)
            tg_plan_destroy(p);
        fail();
    }

    /* tg_state_check runs the same checks: the same status, and one line of reason */
    char why[256];
    memset(why, 'x', sizeof why);
    s = tg_state_check(st, why, sizeof why);
    if (s != want || !memchr(why, '\0', sizeof why) || strlen(why) < 8 || strchr(why, '\n')) {
        print_error("line %d (%s): tg_state_check returned %d, want %d; reason '%.*s'\n", line,
                    what, (int)s, (int)want, (int)sizeof why, why);
        fail();
    }

    bufs b;
    bufs_init(&b);
    s = tg_eval_soa(st, &b.in, &b.o, NV);
    if (s != want || !canary_intact(b.out, sizeof b.out)) {
        print_error("line %d (%s): tg_eval_soa returned %d, want %d; output %s\n", line, what,
                    (int)s, (int)want, canary_intact(b.out, sizeof b.out) ? "intact" : "WRITTEN");
        fail();
    }

    /* AoS: one 32-float vertex record per vertex, every stream present, output separate. */
    float vb[NV * 16];
    for (int i = 0; i < NV * 16; i++)
        vb[i] = (float)(0.03125 * (i % 29) - 0.3);
    float ob[NV * 4];
    fill_canary(ob, sizeof ob);
    tg_aos_in ai = {
        .position = {vb, 0, 64},
        .normal = {vb, 12, 64},
        .weights = {vb, 24, 64},
        .weight_count = 3,
        .texcoord = {{vb, 36, 64}},
        .texcoord_size = {4},
    };
    tg_aos_out ao = {ob, 0, 16, 4, 0};
    s = tg_eval_aos(st, &ai, &ao, NV);
    if (s != want || !canary_intact(ob, sizeof ob)) {
        print_error("line %d (%s): tg_eval_aos returned %d, want %d; output %s\n", line, what,
                    (int)s, (int)want, canary_intact(ob, sizeof ob) ? "intact" : "WRITTEN");
        fail();
    }
}
#define expect_plan_error(st, want, what) expect_plan_error_at((st), (want), (what), __LINE__)

static tg_plan *make_plan(const tg_state *st)
{
    tg_plan *p = NULL;
    tg_status s = tg_plan_create(st, &p);
    if (s != TG_OK) {
        print_error("tg_plan_create failed: %d (%s)\n", (int)s, tg_status_str(s));
        fail();
    }
    assert_non_null(p);
    return p;
}

/* tg_run_soa (and tg_eval_soa) must return `want`; every output float array listed in `canary`
 * (n_canary arrays of `len` floats, canary-filled by this helper) must be unchanged. */
static void expect_soa_at(const tg_state *st, const tg_soa_in *in, const tg_soa_out *out, size_t n,
                          tg_status want, float *const *canary, int n_canary, size_t len,
                          const char *what, int line)
{
    tg_plan *p = make_plan(st);
    for (int pass = 0; pass < 2; pass++) {
        for (int k = 0; k < n_canary; k++)
            fill_canary(canary[k], len * sizeof(float));
        tg_status s = pass == 0 ? tg_run_soa(p, in, out, n) : tg_eval_soa(st, in, out, n);
        int intact = 1;
        for (int k = 0; k < n_canary; k++)
            intact &= canary_intact(canary[k], len * sizeof(float));
        if (s != want || (want != TG_OK && !intact)) {
            print_error("line %d (%s): %s returned %d (%s), want %d (%s); output %s\n", line, what,
                        pass == 0 ? "tg_run_soa" : "tg_eval_soa", (int)s, tg_status_str(s),
                        (int)want, tg_status_str(want), intact ? "intact" : "WRITTEN");
            tg_plan_destroy(p);
            fail();
        }
    }
    tg_plan_destroy(p);
}
#define expect_soa(st, in, out, n, want, canary, nc, len, what)                                    \
    expect_soa_at((st), (in), (out), (n), (want), (canary), (nc), (len), (what), __LINE__)

/* The same for AoS; `canary` is a byte range that must stay unchanged on error. */
static void expect_aos_at(const tg_state *st, const tg_aos_in *in, const tg_aos_out *out, size_t n,
                          tg_status want, void *canary, size_t bytes, const void *refill,
                          const char *what, int line)
{
    tg_plan *p = make_plan(st);
    for (int pass = 0; pass < 2; pass++) {
        /* the canary region may be the input buffer itself (in-place cases): refill it from
         * `refill` (its intended content) instead of the canary pattern if given */
        if (refill)
            memcpy(canary, refill, bytes);
        else
            fill_canary(canary, bytes);
        tg_status s = pass == 0 ? tg_run_aos(p, in, out, n) : tg_eval_aos(st, in, out, n);
        int intact = refill ? memcmp(canary, refill, bytes) == 0 : canary_intact(canary, bytes);
        if (s != want || (want != TG_OK && !intact)) {
            print_error("line %d (%s): %s returned %d (%s), want %d (%s); buffer %s\n", line, what,
                        pass == 0 ? "tg_run_aos" : "tg_eval_aos", (int)s, tg_status_str(s),
                        (int)want, tg_status_str(want), intact ? "intact" : "WRITTEN");
            tg_plan_destroy(p);
            fail();
        }
    }
    tg_plan_destroy(p);
}
#define expect_aos(st, in, out, n, want, canary, bytes, refill, what)                              \
    expect_aos_at((st), (in), (out), (n), (want), (canary), (bytes), (refill), (what), __LINE__)

/* ---- tg_status_str, names, version ---------------------------------------------------------- */

static const tg_status all_status[] = {
    TG_OK,         TG_ERR_NULL,        TG_ERR_ENUM,    TG_ERR_STATE,          TG_ERR_MATRIX,
    TG_ERR_STRIDE, TG_ERR_OVERFLOW,    TG_ERR_OVERLAP, TG_ERR_MISSING_STREAM, TG_ERR_COMPONENTS,
    TG_ERR_NOMEM,  TG_ERR_UNSUPPORTED, TG_ERR_INDEX,
};
#define N_STATUS (sizeof all_status / sizeof all_status[0])

static void test_status_str(void **state)
{
    (void)state;
    const char *msg[N_STATUS];
    for (size_t i = 0; i < N_STATUS; i++) {
        msg[i] = tg_status_str(all_status[i]);
        assert_non_null(msg[i]);
        assert_true(strlen(msg[i]) > 0);
        assert_string_not_equal(msg[i], "unknown status");
    }
    for (size_t i = 0; i < N_STATUS; i++)
        for (size_t j = i + 1; j < N_STATUS; j++)
            if (strcmp(msg[i], msg[j]) == 0) {
                print_error("status %d and %d share the message \"%s\"\n", (int)all_status[i],
                            (int)all_status[j], msg[i]);
                fail();
            }
    const int foreign[] = {1, 2, -13, -100, 12345, INT32_MIN, INT32_MAX};
    for (size_t i = 0; i < sizeof foreign / sizeof foreign[0]; i++) {
        const char *m = tg_status_str((tg_status)foreign[i]);
        assert_non_null(m);
        assert_string_equal(m, "unknown status");
    }
}

static void test_isa_name_version(void **state)
{
    (void)state;
    assert_string_equal(tg_isa_name(TG_ISA_SCALAR), "scalar");
    assert_string_equal(tg_isa_name(TG_ISA_SSE2), "sse2");
    assert_string_equal(tg_isa_name(TG_ISA_AVX2), "avx2");
    assert_string_equal(tg_isa_name(TG_ISA_AVX512), "avx512");
    assert_string_equal(tg_isa_name((tg_isa)4), "unknown");
    assert_string_equal(tg_isa_name((tg_isa)-1), "unknown");
    char v[32];
    snprintf(v, sizeof v, "%d.%d.%d", TG_VERSION_MAJOR, TG_VERSION_MINOR, TG_VERSION_PATCH);
    assert_non_null(tg_version());
    assert_string_equal(tg_version(), v);
    /* the active ISA has a name */
    assert_string_not_equal(tg_isa_name(tg_isa_active()), "unknown");
}

/* ---- tg_plan_create ------------------------------------------------------------------------ */

static void test_plan_null(void **state)
{
    (void)state;
    static int sentinel;
    tg_plan *p = (tg_plan *)(void *)&sentinel;
    assert_int_equal(tg_plan_create(NULL, &p), TG_ERR_NULL);
    assert_null(p);
    tg_state st;
    tg_state_init_d3d(&st);
    assert_int_equal(tg_plan_create(&st, NULL), TG_ERR_NULL);
    expect_plan_error(NULL, TG_ERR_NULL, "state NULL");
}

static void test_plan_nomem(void **state)
{
    (void)state;
#ifdef ALLOC_HOOK
    tg_state st;
    d3d_full(&st);
    static int sentinel;
    tg_plan *p = (tg_plan *)(void *)&sentinel;
    float out[4][NV];
    fill_canary(out, sizeof out);
    float in[13][NV];
    memset(in, 0, sizeof in);
    tg_soa_in si = {in[0],
                    in[1],
                    in[2],
                    in[3],
                    in[4],
                    in[5],
                    {in[6], in[7], in[8]},
                    {{in[9], in[10], in[11], in[12]}},
                    {4},
                    NULL,
                    0};
    tg_soa_out so = {{out[0], out[1], out[2], out[3]}, 4, 0};
    alloc_calls = 0;
    alloc_fail = 1;
    tg_status s = tg_plan_create(&st, &p);
    tg_status se = tg_eval_soa(&st, &si, &so, NV);
    alloc_fail = 0;
    if (s == TG_OK && alloc_calls == 0) {
        tg_plan_destroy(p);
        skip(); /* the library allocates some other way (or not at all) */
    }
    assert_int_equal(s, TG_ERR_NOMEM);
    assert_null(p);
    assert_int_equal(se, TG_ERR_NOMEM);
    assert_true(canary_intact(out, sizeof out));
#else
    skip();
#endif
}

static void test_plan_bad_api(void **state)
{
    (void)state;
    const uint32_t bad[] = {2, 3, 0x7FFFFFFFu, 0xFFFFFFFFu};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tg_state st;
        tg_state_init_d3d(&st);
        st.api = (tg_api)bad[i];
        expect_plan_error(&st, TG_ERR_ENUM, "api");
        tg_state_init_gl(&st);
        st.api = (tg_api)bad[i];
        expect_plan_error(&st, TG_ERR_ENUM, "api (GL defaults)");
    }
}

static void test_plan_bad_tci(void **state)
{
    (void)state;
    const uint32_t bad[] = {0x50000,    0x60000,    0x80000,     0xFFFF0000u, 0x7F000000u,
                            0x7F030000, 0x7F040000, 0x80000000u, 0xFFFFFFFFu};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tg_state st;
        tg_state_init_d3d(&st);
        st.stage[0].texcoord_index = bad[i];
        expect_plan_error(&st, TG_ERR_ENUM, "tci");
    }
}

/* Every TEXTURETRANSFORMFLAGS value is accepted, as the Direct3D runtime accepts it (what
 * each gives: test_policies.c, test_windows_texture_transform); with several stages, a stage
 * past stage_count is not read at all. */
static void test_plan_any_ttff(void **state)
{
    (void)state;
    const uint32_t any[] = {5,     6,     7,     8,           0xFF,       0x105,
                            0x200, 0x201, 0x100, 0x80000002u, 0xFFFFFFFFu, 0xFFFFFF03u,
                            TG_TTFF_COUNT1 | TG_TTFF_PROJECTED};
    for (size_t i = 0; i < sizeof any / sizeof any[0]; i++)
        for (int c1 = 0; c1 < 2; c1++) {
            tg_state st;
            tg_state_init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
            st.count1 = c1 ? TG_COUNT1_TRANSFORM : TG_COUNT1_NO_TRANSFORM;
            st.stage[0].ttff = any[i];
            char why[256];
            assert_int_equal(tg_state_check(&st, why, sizeof why), TG_OK);
            assert_string_equal(why, "");
            tg_plan *p = NULL;
            assert_int_equal(tg_plan_create(&st, &p), TG_OK);
            assert_non_null(p);
            tg_plan_destroy(p);
        }
}

static void test_plan_bad_vertex_blend(void **state)
{
    (void)state;
    const uint32_t bad[] = {4, 5, 254, 257, 0x80000000u, 0xFFFFFFFFu};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tg_state st;
        tg_state_init_d3d(&st);
        st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
        st.vertex_blend = bad[i];
        expect_plan_error(&st, TG_ERR_ENUM, "vertex_blend");
    }
    /* D3DVBF_TWEENING is a valid D3D value texgen does not implement; 0WEIGHTS is one
     * matrix of weight 1 */
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.vertex_blend = TG_VBLEND_TWEENING;
    expect_plan_error(&st, TG_ERR_UNSUPPORTED, "vertex_blend TWEENING");
    st.vertex_blend = TG_VBLEND_0WEIGHTS;
    tg_plan *p = NULL;
    assert_int_equal(tg_plan_create(&st, &p), TG_OK);
    tg_plan_destroy(p);
}

/* Each policy field and the tier, one past the last value and two far-out values. The D3D
 * state uses a mode in which every policy matters; the GL state gets the policies GL uses. */
static void test_plan_bad_policies(void **state)
{
    (void)state;
    const uint32_t far[] = {0x7FFFFFFFu, 0xFFFFFFFFu};
    for (int field = 0; field < 8; field++) {
        static const uint32_t first_bad[8] = {2, 3, 2, 2, 2, 2, 2, 4};
        for (int v = 0; v < 3; v++) {
            uint32_t val = v == 0 ? first_bad[field] : far[v - 1];
            tg_state st;
            tg_state_init_d3d(&st);
            st.stage[0].texcoord_index = TG_TCI_SPHEREMAP;
            st.local_viewer = 0;
            st.vertex_blend = TG_VBLEND_1WEIGHTS;
            st.stage[0].ttff = TG_TTFF_COUNT3 | TG_TTFF_PROJECTED;
            switch (field) {
            case 0:
                st.spheremap = (tg_spheremap_policy)val;
                break;
            case 1:
                st.nonlocal = (tg_nonlocal_policy)val;
                break;
            case 2:
                st.count1 = (tg_count1_policy)val;
                break;
            case 3:
                st.blend_normal = (tg_blend_normal_policy)val;
                break;
            case 4:
                st.singular = (tg_singular_policy)val;
                break;
            case 5:
                st.position = (tg_position_policy)val;
                break;
            case 6:
                st.projected = (tg_projected_policy)val;
                break;
            default:
                st.tier = (tg_tier)val;
                break;
            }
            char what[64];
            snprintf(what, sizeof what, "D3D policy field %d = 0x%x", field, (unsigned)val);
            expect_plan_error(&st, TG_ERR_ENUM, what);
            if (field == 4 || field == 7) {
                tg_state_init_gl(&st);
                st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
                if (field == 4)
                    st.singular = (tg_singular_policy)val;
                else
                    st.tier = (tg_tier)val;
                snprintf(what, sizeof what, "GL policy field %d = 0x%x", field, (unsigned)val);
                expect_plan_error(&st, TG_ERR_ENUM, what);
            }
        }
    }
}

static void test_plan_bad_gl_modes(void **state)
{
    (void)state;
    const uint32_t bad[] = {1, 0x2403, 0x2500, 0x8510, 0x8513, 0xFFFFFFFFu};
    for (int c = 0; c < 4; c++)
        for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            tg_state st;
            tg_state_init_gl(&st);
            st.stage[0].gl_texgen[c] = bad[i];
            char what[64];
            snprintf(what, sizeof what, "gl_texgen[%d] = 0x%x", c, (unsigned)bad[i]);
            expect_plan_error(&st, TG_ERR_ENUM, what);
        }
    /* valid modes on coordinates that cannot take them */
    struct {
        int c;
        uint32_t m;
    } bad_state[] = {
        {2, TG_GL_SPHERE_MAP},
        {3, TG_GL_SPHERE_MAP},
        {3, TG_GL_NORMAL_MAP},
        {3, TG_GL_REFLECTION_MAP},
    };
    for (size_t i = 0; i < sizeof bad_state / sizeof bad_state[0]; i++) {
        tg_state st;
        tg_state_init_gl(&st);
        st.stage[0].gl_texgen[bad_state[i].c] = bad_state[i].m;
        expect_plan_error(&st, TG_ERR_STATE, "GL mode on a coordinate that cannot take it");
    }
}

static void test_plan_sdk_state(void **state)
{
    (void)state;
    const uint32_t tci[] = {TG_TCI_SDK_SPHEREMAP, TG_TCI_LEGACY_SDK_SPHEREMAP};
    for (int k = 0; k < 2; k++) {
        tg_state st;
        for (uint32_t vb = 1; vb <= 3; vb++) {
            tg_state_init_d3d(&st);
            st.stage[0].texcoord_index = tci[k];
            st.vertex_blend = vb;
            expect_plan_error(&st, TG_ERR_STATE, "SDK mapping with blending");
        }
        const uint32_t tt[] = {TG_TTFF_COUNT2, TG_TTFF_COUNT3, TG_TTFF_COUNT4,
                               TG_TTFF_COUNT3 | TG_TTFF_PROJECTED};
        for (size_t i = 0; i < sizeof tt / sizeof tt[0]; i++) {
            tg_state_init_d3d(&st);
            st.stage[0].texcoord_index = tci[k];
            st.stage[0].ttff = tt[i];
            expect_plan_error(&st, TG_ERR_STATE, "SDK mapping with a texture transform");
        }
    }
}

static const float bad_values[3] = {NAN, INFINITY, -INFINITY};

/* Every element of every matrix and plane, NaN / +Inf / -Inf in turn. */
static void test_plan_nonfinite_matrices(void **state)
{
    (void)state;
    int v = 0;
    for (int e = 0; e < 16; e++, v++) {
        float bad = bad_values[v % 3];
        tg_state st;
        for (int i = 0; i < 4; i++) {
            d3d_full(&st);
            st.world[i][e] = bad;
            expect_plan_error(&st, TG_ERR_MATRIX, "D3D world[i]");
        }
        d3d_full(&st);
        st.view[e] = bad;
        expect_plan_error(&st, TG_ERR_MATRIX, "D3D view");
        d3d_full(&st);
        st.stage[0].texture[e] = bad;
        expect_plan_error(&st, TG_ERR_MATRIX, "D3D texture");

        gl_mixed(&st);
        st.modelview[e] = bad;
        expect_plan_error(&st, TG_ERR_MATRIX, "GL modelview");
        gl_mixed(&st);
        st.stage[0].texture[e] = bad;
        expect_plan_error(&st, TG_ERR_MATRIX, "GL texture");
        if (e < 4) {
            gl_mixed(&st);
            st.stage[0].eye_plane[0][e] = bad;
            expect_plan_error(&st, TG_ERR_MATRIX, "GL eye plane S");
            gl_mixed(&st);
            st.stage[0].object_plane[1][e] = bad;
            expect_plan_error(&st, TG_ERR_MATRIX, "GL object plane T");
            /* linear modes on R and Q too */
            for (int c = 2; c < 4; c++) {
                tg_state_init_gl(&st);
                st.stage[0].gl_texgen[c] = TG_GL_EYE_LINEAR;
                st.stage[0].eye_plane[c][e] = bad;
                expect_plan_error(&st, TG_ERR_MATRIX, "GL eye plane R/Q");
                tg_state_init_gl(&st);
                st.stage[0].gl_texgen[c] = TG_GL_OBJECT_LINEAR;
                st.stage[0].object_plane[c][e] = bad;
                expect_plan_error(&st, TG_ERR_MATRIX, "GL object plane R/Q");
            }
        }
    }
}

/* "Fields of the other API are ignored": garbage there must not make a plan fail. */
static void test_plan_other_api_ignored(void **state)
{
    (void)state;
    tg_state st;
    d3d_full(&st);
    for (int e = 0; e < 16; e++)
        st.modelview[e] = NAN;
    for (int c = 0; c < 4; c++) {
        st.stage[0].gl_texgen[c] = 0xDEADBEEFu;
        for (int e = 0; e < 4; e++)
            st.stage[0].eye_plane[c][e] = st.stage[0].object_plane[c][e] = INFINITY;
    }
    st.gl_normalize = 12345;
    tg_plan *p = NULL;
    assert_int_equal(tg_plan_create(&st, &p), TG_OK);
    assert_non_null(p);
    tg_plan_destroy(p);

    gl_mixed(&st);
    for (int i = 0; i < 4; i++)
        for (int e = 0; e < 16; e++)
            st.world[i][e] = NAN;
    for (int e = 0; e < 16; e++)
        st.view[e] = -INFINITY;
    st.stage[0].texcoord_index = 0xDEADBEEFu;
    st.stage[0].ttff = TG_TTFF_COUNT1 | TG_TTFF_PROJECTED;
    st.vertex_blend = 77;
    p = NULL;
    assert_int_equal(tg_plan_create(&st, &p), TG_OK);
    assert_non_null(p);
    tg_plan_destroy(p);
}

/* ---- tg_run_soa / tg_eval_soa ---------------------------------------------------------------- */

static void test_soa_null(void **state)
{
    (void)state;
    tg_state st;
    d3d_full(&st);
    tg_plan *p = make_plan(&st);
    bufs b;
    bufs_init(&b);
    assert_int_equal(tg_run_soa(NULL, &b.in, &b.o, NV), TG_ERR_NULL);
    assert_int_equal(tg_run_soa(p, NULL, &b.o, NV), TG_ERR_NULL);
    assert_int_equal(tg_run_soa(p, &b.in, NULL, NV), TG_ERR_NULL);
    assert_int_equal(tg_eval_soa(&st, NULL, &b.o, NV), TG_ERR_NULL);
    assert_int_equal(tg_eval_soa(&st, &b.in, NULL, NV), TG_ERR_NULL);
    assert_true(canary_intact(b.out, sizeof b.out));
    tg_plan_destroy(p);

    /* an output array the count asks for is NULL */
    float *arrays[4] = {b.out[0], b.out[1], b.out[2], b.out[3]};
    for (uint32_t count = 1; count <= 4; count++)
        for (uint32_t k = 0; k < count; k++) {
            bufs_init(&b);
            b.o.count = count;
            b.o.c[k] = NULL;
            expect_soa(&st, &b.in, &b.o, NV, TG_ERR_NULL, arrays, 4, NV, "output array NULL");
        }
}

typedef enum stream_id {
    S_X,
    S_Y,
    S_Z,
    S_NX,
    S_NY,
    S_NZ,
    S_W0,
    S_W1,
    S_W2,
    S_T0,
    S_T1,
    S_T2,
    S_T3,
    S_COUNT
} stream_id;

static const float **soa_stream(tg_soa_in *in, int s)
{
    switch (s) {
    case S_X:
        return &in->x;
    case S_Y:
        return &in->y;
    case S_Z:
        return &in->z;
    case S_NX:
        return &in->nx;
    case S_NY:
        return &in->ny;
    case S_NZ:
        return &in->nz;
    case S_W0:
    case S_W1:
    case S_W2:
        return &in->weight[s - S_W0];
    default:
        return &in->texcoord[0][s - S_T0];
    }
}

enum { NEED_P = 1, NEED_N = 2, NEED_W1 = 4, NEED_W2 = 8, NEED_W3 = 16, NEED_T = 32 };

typedef struct mode_case {
    const char *name;
    void (*setup)(tg_state *st);
    uint32_t tex_count;
    int needs; /* NEED_*; for NEED_T: the first tex_count texcoord streams */
} mode_case;

static void m_pos(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEPOSITION;
}
static void m_nrm(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
}
static void m_refl(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = TG_TCI_CAMERASPACEREFLECTIONVECTOR;
}
static void m_refl_nonlocal(tg_state *st)
{
    m_refl(st);
    st->local_viewer = 0;
}
static void m_sphere(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = TG_TCI_SPHEREMAP;
}
static void m_sphere_nonlocal(tg_state *st)
{
    m_sphere(st);
    st->local_viewer = 0;
    st->spheremap = TG_SPHEREMAP_GL_VERBATIM;
}
static void m_blend2_nrm(tg_state *st)
{
    m_nrm(st);
    st->vertex_blend = TG_VBLEND_2WEIGHTS;
}
static void m_blend3_pos(tg_state *st)
{
    m_pos(st);
    st->vertex_blend = TG_VBLEND_3WEIGHTS;
}
static void m_blend1_pos(tg_state *st)
{
    m_pos(st);
    st->vertex_blend = TG_VBLEND_1WEIGHTS;
}
static void m_pass(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage[0].ttff = TG_TTFF_COUNT4;
}
static void m_sdk(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = TG_TCI_SDK_SPHEREMAP;
}
static void m_sdk_legacy(tg_state *st)
{
    tg_state_init_d3d(st);
    st->stage[0].texcoord_index = TG_TCI_LEGACY_SDK_SPHEREMAP;
}
static void m_gl_eye(tg_state *st)
{
    tg_state_init_gl(st);
    st->stage[0].gl_texgen[0] = TG_GL_EYE_LINEAR;
}
static void m_gl_obj(tg_state *st)
{
    tg_state_init_gl(st);
    st->stage[0].gl_texgen[3] = TG_GL_OBJECT_LINEAR;
}
static void m_gl_sphere(tg_state *st)
{
    tg_state_init_gl(st);
    st->stage[0].gl_texgen[0] = st->stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
}
static void m_gl_nmap(tg_state *st)
{
    tg_state_init_gl(st);
    st->stage[0].gl_texgen[2] = TG_GL_NORMAL_MAP;
}
static void m_gl_rmap(tg_state *st)
{
    tg_state_init_gl(st);
    st->stage[0].gl_texgen[1] = TG_GL_REFLECTION_MAP;
}
static void m_gl_none(tg_state *st)
{
    tg_state_init_gl(st);
}

static const mode_case mode_cases[] = {
    {"D3D position", m_pos, 0, NEED_P},
    {"D3D normal", m_nrm, 0, NEED_N},
    {"D3D reflection, local viewer", m_refl, 0, NEED_P | NEED_N},
    {"D3D reflection, non-local viewer", m_refl_nonlocal, 0, NEED_N},
    {"D3D spheremap, local viewer", m_sphere, 0, NEED_P | NEED_N},
    {"D3D spheremap (GL verbatim), non-local viewer", m_sphere_nonlocal, 0, NEED_N},
    {"D3D blend 1 weight, position", m_blend1_pos, 0, NEED_P | NEED_W1},
    {"D3D blend 2 weights, normal", m_blend2_nrm, 0, NEED_N | NEED_W1 | NEED_W2},
    {"D3D blend 3 weights, position", m_blend3_pos, 0, NEED_P | NEED_W1 | NEED_W2 | NEED_W3},
    {"D3D passthru 1", m_pass, 1, NEED_T},
    {"D3D passthru 3", m_pass, 3, NEED_T},
    {"D3D passthru 4", m_pass, 4, NEED_T},
    {"D3D passthru 0 (reads (0,0))", m_pass, 0, 0},
    {"D3D SDK spheremap", m_sdk, 0, NEED_N},
    {"D3D legacy SDK spheremap", m_sdk_legacy, 0, NEED_N},
    {"GL eye linear", m_gl_eye, 0, NEED_P},
    {"GL object linear", m_gl_obj, 0, NEED_P},
    {"GL sphere map", m_gl_sphere, 0, NEED_P | NEED_N},
    {"GL normal map", m_gl_nmap, 0, NEED_N},
    {"GL reflection map", m_gl_rmap, 0, NEED_P | NEED_N},
    {"GL no texgen, 2 texcoords", m_gl_none, 2, NEED_T},
    {"GL no texgen, 4 texcoords", m_gl_none, 4, NEED_T},
};

static int stream_needed(const mode_case *mc, int s)
{
    if (s <= S_Z)
        return (mc->needs & NEED_P) != 0;
    if (s <= S_NZ)
        return (mc->needs & NEED_N) != 0;
    if (s == S_W0)
        return (mc->needs & NEED_W1) != 0;
    if (s == S_W1)
        return (mc->needs & NEED_W2) != 0;
    if (s == S_W2)
        return (mc->needs & NEED_W3) != 0;
    return (mc->needs & NEED_T) && (uint32_t)(s - S_T0) < mc->tex_count;
}

/* Each stream the mode needs, NULL: TG_ERR_MISSING_STREAM. Each stream it does not need, NULL:
 * accepted. Everything NULL that is not needed: accepted. */
static void test_soa_missing_streams(void **state)
{
    (void)state;
    for (size_t m = 0; m < sizeof mode_cases / sizeof mode_cases[0]; m++) {
        const mode_case *mc = &mode_cases[m];
        tg_state st;
        mc->setup(&st);
        bufs b;
        float *arrays[4];
        for (int s = 0; s < S_COUNT; s++) {
            bufs_init(&b);
            for (int k = 0; k < 4; k++)
                arrays[k] = b.out[k];
            b.in.texcoord_size[0] = mc->tex_count;
            *soa_stream(&b.in, s) = NULL;
            char what[128];
            snprintf(what, sizeof what, "%s, stream %d NULL", mc->name, s);
            expect_soa(&st, &b.in, &b.o, NV, stream_needed(mc, s) ? TG_ERR_MISSING_STREAM : TG_OK,
                       arrays, 4, NV, what);
        }
        bufs_init(&b);
        b.in.texcoord_size[0] = mc->tex_count;
        for (int s = 0; s < S_COUNT; s++)
            if (!stream_needed(mc, s))
                *soa_stream(&b.in, s) = NULL;
        for (int k = 0; k < 4; k++)
            arrays[k] = b.out[k];
        expect_soa(&st, &b.in, &b.o, NV, TG_OK, arrays, 4, NV, mc->name);
        /* and the output really was written, with the oracle's values */
        for (int i = 0; i < NV; i++) {
            oracle_vertex ov;
            memset(&ov, 0, sizeof ov);
            ov.x = (double)b.pos[0][i];
            ov.y = (double)b.pos[1][i];
            ov.z = (double)b.pos[2][i];
            ov.nx = (double)b.nrm[0][i];
            ov.ny = (double)b.nrm[1][i];
            ov.nz = (double)b.nrm[2][i];
            for (int k = 0; k < 3; k++)
                ov.w[k] = (double)b.w[k][i];
            for (int k = 0; k < 4; k++)
                ov.tex[k] = (double)b.tex[k][i];
            ov.tex_count = mc->tex_count;
            double want[4];
            float got[4];
            for (int k = 0; k < 4; k++)
                got[k] = b.out[k][i];
            if (st.stage[0].texcoord_index == TG_TCI_LEGACY_SDK_SPHEREMAP) {
                /* skipped vertices keep whatever was in the output: the last pass's canary */
                ov.old_uv[0] = (double)got[0];
                ov.old_uv[1] = (double)got[1];
            }
            assert_int_equal(oracle_eval(&st, &ov, want), 0);
            int ncomp = (st.stage[0].texcoord_index == TG_TCI_SDK_SPHEREMAP ||
                         st.stage[0].texcoord_index == TG_TCI_LEGACY_SDK_SPHEREMAP)
                            ? 2
                            : 4;
            for (int k = 0; k < ncomp; k++)
                if (!(tu_abs_err((double)got[k], want[k]) <= 1e-5 * fmax(1.0, fabs(want[k])))) {
                    print_error("%s: vertex %d comp %d: got %.9g want %.9g\n", mc->name, i, k,
                                (double)got[k], want[k]);
                    fail();
                }
        }
    }
}

static void test_soa_components(void **state)
{
    (void)state;
    tg_state st;
    d3d_full(&st);
    bufs b;
    float *arrays[4];
    const uint32_t bad_count[] = {0, 5, 8, 0xFFFFFFFFu};
    for (size_t i = 0; i < sizeof bad_count / sizeof bad_count[0]; i++) {
        bufs_init(&b);
        for (int k = 0; k < 4; k++)
            arrays[k] = b.out[k];
        b.o.count = bad_count[i];
        expect_soa(&st, &b.in, &b.o, NV, TG_ERR_COMPONENTS, arrays, 4, NV, "output count");
    }
    /* tex_count outside 0..4 */
    m_pass(&st);
    const uint32_t bad_tex[] = {5, 0xFFFFFFFFu};
    for (size_t i = 0; i < sizeof bad_tex / sizeof bad_tex[0]; i++) {
        bufs_init(&b);
        for (int k = 0; k < 4; k++)
            arrays[k] = b.out[k];
        b.in.texcoord_size[0] = bad_tex[i];
        expect_soa(&st, &b.in, &b.o, NV, TG_ERR_COMPONENTS, arrays, 4, NV, "tex_count");
    }
    /* the SDK mappings write two components: one is not enough */
    m_sdk(&st);
    bufs_init(&b);
    for (int k = 0; k < 4; k++)
        arrays[k] = b.out[k];
    b.o.count = 1;
    expect_soa(&st, &b.in, &b.o, NV, TG_ERR_COMPONENTS, arrays, 4, NV, "SDK with count 1");
    m_sdk_legacy(&st);
    expect_soa(&st, &b.in, &b.o, NV, TG_ERR_COMPONENTS, arrays, 4, NV, "legacy SDK count 1");
}

/* n * 4 overflows size_t, or the end of an array wraps the address space. */
/* Output flags, SoA and AoS, for a fused kernel (SDK), a program (the engine) and the block
 * path (a general plan), n = NV and n = 0: unknown bits are TG_ERR_ENUM; CACHED with STREAM or
 * with WRITE_COMBINED (a write-combined destination takes streaming stores only) TG_ERR_STATE,
 * nothing written; every other combination is accepted. */
static void test_out_flags(void **state)
{
    (void)state;
    static const struct {
        uint32_t flags;
        tg_status want;
    } cases[] = {
        {0, TG_OK},
        {TG_OUT_WRITE_COMBINED, TG_OK},
        {TG_OUT_STREAM, TG_OK},
        {TG_OUT_WRITE_COMBINED | TG_OUT_STREAM, TG_OK},
        {TG_OUT_CACHED, TG_OK},
        {TG_OUT_WRITE_COMBINED | TG_OUT_CACHED, TG_ERR_STATE},
        {TG_OUT_STREAM | TG_OUT_CACHED, TG_ERR_STATE},
        {TG_OUT_WRITE_COMBINED | TG_OUT_STREAM | TG_OUT_CACHED, TG_ERR_STATE},
        {1u << 3, TG_ERR_ENUM},
        {TG_OUT_WRITE_COMBINED | (1u << 3), TG_ERR_ENUM},
        {TG_OUT_WRITE_COMBINED | TG_OUT_CACHED | (1u << 4), TG_ERR_ENUM},
        {0x80000000u, TG_ERR_ENUM},
        {0xFFFFFFFFu, TG_ERR_ENUM},
    };
    for (int which = 0; which < 3; which++) {
        tg_state st;
        if (which == 0)
            m_sdk(&st);
        else
            d3d_full(&st);
        for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
            for (size_t n = 0; n <= NV; n += NV) {
                char what[96];
                snprintf(what, sizeof what, "%s, flags 0x%x, n = %zu",
                         which == 0   ? "SDK"
                         : which == 1 ? "reflection COUNT4, blending"
                                      : "general plan",
                         (unsigned)cases[i].flags, n);
                bufs b;
                bufs_init(&b);
                float *arrays[4] = {b.out[0], b.out[1], b.out[2], b.out[3]};
                b.o.flags = cases[i].flags;
                if (which < 2) {
                    expect_soa(&st, &b.in, &b.o, n, cases[i].want, arrays, 4, NV, what);
                } else {
                    tg_plan *p = NULL;
                    assert_int_equal(tg_plan_create_general(&st, &p), TG_OK);
                    tg_status s = tg_run_soa(p, &b.in, &b.o, n);
                    if (s != cases[i].want || (s != TG_OK && !canary_intact(b.out, sizeof b.out))) {
                        tg_plan_destroy(p);
                        fail_msg("%s: tg_run_soa returned %d, want %d", what, (int)s,
                                 (int)cases[i].want);
                    }
                    tg_plan_destroy(p);
                }
                /* AoS: 64-byte vertices, every stream, a separate output */
                float vb[NV * 16];
                for (int k = 0; k < NV * 16; k++)
                    vb[k] = (float)(0.03125 * (k % 29) - 0.3);
                float ob[NV * 4];
                tg_aos_in ai = {
                    {vb, 0, 64}, {vb, 12, 64}, {vb, 24, 64}, 3, {{vb, 36, 64}}, {4}, {NULL, 0, 0}, 0};
                tg_aos_out ao = {ob, 0, 16, which == 0 ? 2u : 4u, cases[i].flags};
                if (which < 2) {
                    expect_aos(&st, &ai, &ao, n, cases[i].want, ob, sizeof ob, NULL, what);
                } else {
                    tg_plan *p = NULL;
                    assert_int_equal(tg_plan_create_general(&st, &p), TG_OK);
                    fill_canary(ob, sizeof ob);
                    tg_status s = tg_run_aos(p, &ai, &ao, n);
                    if (s != cases[i].want || (s != TG_OK && !canary_intact(ob, sizeof ob))) {
                        tg_plan_destroy(p);
                        fail_msg("%s: tg_run_aos returned %d, want %d", what, (int)s,
                                 (int)cases[i].want);
                    }
                    tg_plan_destroy(p);
                }
            }
    }
}

static void test_soa_overflow(void **state)
{
    (void)state;
    tg_state st;
    d3d_full(&st);
    bufs b;
    float *arrays[4];
    const size_t bad_n[] = {SIZE_MAX, SIZE_MAX - 1, SIZE_MAX / 2, SIZE_MAX / 4 + 1,
                            SIZE_MAX / 4 + 2};
    for (size_t i = 0; i < sizeof bad_n / sizeof bad_n[0]; i++) {
        bufs_init(&b);
        for (int k = 0; k < 4; k++)
            arrays[k] = b.out[k];
        expect_soa(&st, &b.in, &b.o, bad_n[i], TG_ERR_OVERFLOW, arrays, 4, NV, "n * 4 overflows");
        /* a mode with no input stream: only the outputs' ranges can overflow */
        tg_state pass;
        m_pass(&pass);
        tg_soa_in none;
        memset(&none, 0, sizeof none);
        expect_soa(&pass, &none, &b.o, bad_n[i], TG_ERR_OVERFLOW, arrays, 4, NV,
                   "n * 4 overflows, outputs only");
    }
    /* n * 4 fits in size_t, but p + n*4 passes the top of the address space */
    bufs_init(&b);
    for (int k = 0; k < 4; k++)
        arrays[k] = b.out[k];
    uintptr_t lowest = (uintptr_t)b.out[0];
    size_t n = (size_t)((UINTPTR_MAX - lowest) / sizeof(float)) + 2;
    assert_true(n <= SIZE_MAX / sizeof(float));
    tg_state pass;
    m_pass(&pass);
    tg_soa_in none;
    memset(&none, 0, sizeof none);
    expect_soa(&pass, &none, &b.o, n, TG_ERR_OVERFLOW, arrays, 4, NV,
               "end wraps the address space");
}

static void test_soa_overlap(void **state)
{
    (void)state;
    const size_t n = 8;
    static float pool[POOL];
    tg_state st;
    d3d_full(&st); /* reads x y z nx ny nz w0 w1 w2 */
    tg_state pass;
    m_pass(&pass); /* reads tex0..3 */

    /* inputs at pool[64..64+13*n), outputs after them (at pool[256..]). Only the streams the
     * state reads are given (whether an unread stream may overlap an output is not specified). */
    tg_soa_in in;
    tg_soa_out out;
    for (int variant = 0; variant < 32; variant++) {
        memset(&in, 0, sizeof in);
        for (int s = 0; s < S_COUNT; s++)
            *soa_stream(&in, s) = pool + 64 + (size_t)s * n;
        in.texcoord_size[0] = 4;
        for (int k = 0; k < 4; k++)
            out.c[k] = pool + 256 + (size_t)k * n;
        out.count = 4;
        out.flags = 0;
        const tg_state *use = &st;
        tg_status want = TG_ERR_OVERLAP;
        const char *what;
        switch (variant) {
        case 0:
            out.c[0] = (float *)in.x;
            what = "c0 == x";
            break;
        case 1:
            out.c[1] = (float *)in.y;
            what = "c1 == y";
            break;
        case 2:
            out.c[2] = (float *)in.nz;
            what = "c2 == nz";
            break;
        case 3:
            out.c[3] = (float *)in.weight[2];
            what = "c3 == weight2";
            break;
        case 4:
            out.c[0] = (float *)in.x + 1;
            what = "c0 = x + 1";
            break;
        case 5:
            out.c[0] = (float *)in.x - (n - 1);
            what = "c0 ends at x[0]";
            break;
        case 6:
            out.c[2] = (float *)in.nx + (n - 1);
            what = "c2 starts at nx[n-1]";
            break;
        case 7:
            out.c[1] = out.c[0];
            what = "c1 == c0";
            break;
        case 8:
            out.c[3] = out.c[2] + (n - 1);
            what = "c3 starts at c2[n-1]";
            break;
        case 9:
            out.c[0] = out.c[3] + 3;
            what = "c0 inside c3";
            break;
        case 10:
            use = &pass;
            out.c[0] = (float *)in.texcoord[0][0];
            what = "c0 == tex0";
            break;
        case 11:
            use = &pass;
            out.c[3] = (float *)in.texcoord[0][3] + 5;
            what = "c3 = tex3 + 5";
            break;
        case 12:
            use = &pass;
            out.c[1] = (float *)in.texcoord[0][0] + 7;
            what = "c1 ends in tex0/tex1";
            break;
        /* accepted neighbours */
        case 13:
            want = TG_OK;
            out.c[0] = (float *)in.weight[2] + n;
            what = "c0 right after w2";
            break;
        case 14:
            want = TG_OK;
            out.c[1] = out.c[0] + n;
            out.c[2] = out.c[1] + n;
            out.c[3] = out.c[2] + n;
            what = "outputs back to back";
            break;
        case 15:
            want = TG_OK;
            in.y = in.x;
            in.z = in.x;
            what = "x == y == z (input aliasing)";
            break;
        case 16:
            want = TG_OK;
            in.nx = in.x + 1;
            in.ny = in.x + 2;
            what = "inputs overlapping each other";
            break;
        case 17:
            want = TG_OK;
            out.count = 2;
            out.c[2] = (float *)in.x;
            out.c[3] = (float *)in.y;
            what = "unused output pointers equal to inputs";
            break;
        case 18:
            want = TG_OK;
            out.c[0] = (float *)in.x - n;
            what = "c0 ends right before x";
            break;
        default:
            continue;
        }
        if (use == &st) {
            for (int k = 0; k < 4; k++)
                in.texcoord[0][k] = NULL;
            in.texcoord_size[0] = 0;
        } else {
            for (int s2 = S_X; s2 <= S_W2; s2++)
                *soa_stream(&in, s2) = NULL;
        }
        for (int i = 0; i < 256; i++)
            pool[i] = (float)(0.015625 * (i % 41) - 0.25);
        float saved[POOL];
        memcpy(saved, pool, sizeof pool);
        tg_plan *p = make_plan(use);
        fill_canary(pool + 256, (POOL - 256) * sizeof(float));
        memcpy(saved + 256, pool + 256, (POOL - 256) * sizeof(float));
        tg_status s = tg_run_soa(p, &in, &out, n);
        tg_plan_destroy(p);
        if (s != want) {
            print_error("overlap case \"%s\": got %d (%s), want %d\n", what, (int)s,
                        tg_status_str(s), (int)want);
            fail();
        }
        if (want != TG_OK && memcmp(pool, saved, sizeof pool) != 0) {
            print_error("overlap case \"%s\": memory written on error\n", what);
            fail();
        }
    }
}

/* ---- tg_run_aos / tg_eval_aos ---------------------------------------------------------------- */

/* A vertex buffer of `nv` 64-byte vertices: position @0, normal @12, weights @24 (3),
 * tex @36 (4), spare @52 (3 floats). */
typedef struct vbuf {
    _Alignas(64) unsigned char bytes[NV * 64 + 256];
} vbuf;

static void vbuf_fill(vbuf *v)
{
    for (size_t i = 0; i < sizeof v->bytes / 4; i++) {
        float f = (float)(0.0078125 * (double)(i % 53) - 0.2);
        memcpy(v->bytes + 4 * i, &f, 4);
    }
}

static tg_aos_in aos_in_all(const void *base)
{
    tg_aos_in in = {
        .position = {base, 0, 64},
        .normal = {base, 12, 64},
        .weights = {base, 24, 64},
        .weight_count = 3,
        .texcoord = {{base, 36, 64}},
        .texcoord_size = {4},
    };
    return in;
}

static void test_aos_null(void **state)
{
    (void)state;
    tg_state st;
    d3d_full(&st);
    tg_plan *p = make_plan(&st);
    static vbuf v;
    vbuf_fill(&v);
    float ob[NV * 4];
    fill_canary(ob, sizeof ob);
    tg_aos_in in = aos_in_all(v.bytes);
    tg_aos_out out = {ob, 0, 16, 4, 0};
    assert_int_equal(tg_run_aos(NULL, &in, &out, NV), TG_ERR_NULL);
    assert_int_equal(tg_run_aos(p, NULL, &out, NV), TG_ERR_NULL);
    assert_int_equal(tg_run_aos(p, &in, NULL, NV), TG_ERR_NULL);
    assert_int_equal(tg_eval_aos(NULL, &in, &out, NV), TG_ERR_NULL);
    assert_int_equal(tg_eval_aos(&st, NULL, &out, NV), TG_ERR_NULL);
    assert_int_equal(tg_eval_aos(&st, &in, NULL, NV), TG_ERR_NULL);
    assert_true(canary_intact(ob, sizeof ob));
    tg_plan_destroy(p);
    tg_aos_out nobase = {NULL, 0, 16, 4, 0};
    expect_aos(&st, &in, &nobase, NV, TG_ERR_NULL, ob, sizeof ob, NULL, "output base NULL");
}

static void test_aos_missing_streams(void **state)
{
    (void)state;
    static vbuf v;
    vbuf_fill(&v);
    float ob[NV * 4];
    for (size_t m = 0; m < sizeof mode_cases / sizeof mode_cases[0]; m++) {
        const mode_case *mc = &mode_cases[m];
        tg_state st;
        mc->setup(&st);
        for (int s = 0; s < 4; s++) {
            tg_aos_in in = aos_in_all(v.bytes);
            in.texcoord_size[0] = mc->tex_count;
            int needed;
            switch (s) {
            case 0:
                in.position.base = NULL;
                needed = mc->needs & NEED_P;
                break;
            case 1:
                in.normal.base = NULL;
                needed = mc->needs & NEED_N;
                break;
            case 2:
                in.weights.base = NULL;
                needed = mc->needs & (NEED_W1 | NEED_W2 | NEED_W3);
                break;
            default:
                in.texcoord[0].base = NULL;
                needed = (mc->needs & NEED_T) && mc->tex_count > 0;
                break;
            }
            tg_aos_out out = {ob, 0, 16, 4, 0};
            char what[128];
            snprintf(what, sizeof what, "%s, AoS stream %d absent", mc->name, s);
            expect_aos(&st, &in, &out, NV, needed ? TG_ERR_MISSING_STREAM : TG_OK, ob, sizeof ob,
                       NULL, what);
        }
    }
}

static void test_aos_components(void **state)
{
    (void)state;
    static vbuf v;
    vbuf_fill(&v);
    float ob[NV * 8];
    tg_state st;
    d3d_full(&st);
    const uint32_t bad[] = {0, 5, 0xFFFFFFFFu};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tg_aos_in in = aos_in_all(v.bytes);
        tg_aos_out out = {ob, 0, 32, bad[i], 0};
        expect_aos(&st, &in, &out, NV, TG_ERR_COMPONENTS, ob, sizeof ob, NULL, "output count");
    }
    m_pass(&st);
    tg_aos_in in = aos_in_all(v.bytes);
    in.texcoord_size[0] = 5;
    tg_aos_out out = {ob, 0, 16, 4, 0};
    expect_aos(&st, &in, &out, NV, TG_ERR_COMPONENTS, ob, sizeof ob, NULL, "tex_count 5");
    m_sdk(&st);
    in = aos_in_all(v.bytes);
    out.count = 1;
    expect_aos(&st, &in, &out, NV, TG_ERR_COMPONENTS, ob, sizeof ob, NULL, "SDK with count 1");
}

/* Strides smaller than the element, not a multiple of 4, and bases/offsets misaligned to
 * float (texgen.h: "No alignment beyond that of float is required" and TG_ERR_STRIDE for
 * "a stride ... misaligned to float"). Build with -DAOS_FLOAT_ALIGNED=0 if the contract
 * becomes "AoS streams may have any byte alignment": the misaligned-only cases are then
 * expected to succeed (test_streams.c checks their values). */
#ifndef AOS_FLOAT_ALIGNED
#define AOS_FLOAT_ALIGNED 0 /* texgen.h: AoS bases, offsets and strides need no alignment */
#endif
static void test_aos_stride(void **state)
{
    (void)state;
    static vbuf v;
    vbuf_fill(&v);
    float ob[NV * 8];
    tg_state st;
    d3d_full(&st); /* position 12, normal 12, weights 12 bytes */
    tg_state pass;
    m_pass(&pass); /* tex 4 * 4 = 16 bytes */
    const unsigned char *base = v.bytes;
    for (int c = 0; c < 40; c++) {
        tg_aos_in in = aos_in_all(base);
        tg_aos_out out = {ob, 0, 16, 4, 0};
        const tg_state *use = &st;
        tg_status want = TG_ERR_STRIDE;
        switch (c) {
        case 0:
            in.position.stride = 0;
            break;
        case 1:
            in.position.stride = 8;
            break;
        case 2:
            in.position.stride = 11;
            break;
        case 3:
            in.position.stride = 13;
            break;
        case 4:
            in.position.stride = 14;
            break;
        case 5:
            in.normal.stride = 4;
            break;
        case 6:
            in.normal.stride = 66;
            break;
        case 7:
            in.weights.stride = 8;
            break; /* 3 weights need 12 bytes */
        case 8:
            in.weights.stride = 63;
            break;
        case 9:
            use = &pass;
            in.texcoord[0].stride = 12;
            break; /* 4 texcoords need 16 */
        case 10:
            use = &pass;
            in.texcoord[0].stride = 18;
            break;
        case 11:
            out.stride = 12;
            break; /* 4 components need 16 */
        case 12:
            out.stride = 0;
            break;
        case 13:
            out.stride = 17;
            break;
        case 14:
            in.position.base = base + 1;
            break;
        case 15:
            in.position.base = base + 3;
            break;
        case 16:
            in.position.offset = 2;
            break;
        case 17:
            in.normal.offset = 13;
            break;
        case 18:
            in.weights.base = base + 2;
            break;
        case 19:
            use = &pass;
            in.texcoord[0].offset = 37;
            break;
        case 20:
            out.base = (unsigned char *)ob + 1;
            break;
        case 21:
            out.offset = 3;
            break;
        case 22:
            out.offset = 6;
            break;
        /* accepted: stride exactly the element, and 1-weight / 2-weight sizes */
        case 23:
            want = TG_OK;
            in.position.stride = 12;
            in.normal.stride = 12;
            in.weights.stride = 12;
            in.texcoord[0].stride = 16;
            out.stride = 16;
            break;
        case 24:
            want = TG_OK;
            use = &pass;
            in.texcoord[0].stride = 16;
            out.stride = 16;
            break;
        case 25:
            want = TG_OK;
            out.count = 3;
            out.stride = 12;
            break;
        case 26:
            want = TG_OK;
            out.count = 1;
            out.stride = 4;
            break;
        default:
            continue;
        }
        /* cases 3..22 other than those with a too-small stride are misaligned only */
        int misaligned_only = c >= 3 && c <= 22 && c != 5 && c != 7 && c != 9 && c != 11 && c != 12;
        if (misaligned_only && !AOS_FLOAT_ALIGNED)
            want = TG_OK;
        char what[64];
        snprintf(what, sizeof what, "stride case %d", c);
        expect_aos(use, &in, &out, NV, want, ob, sizeof ob, NULL, what);
    }
    /* A 1-weight blend needs a 4-byte weight stream: stride 4 is enough, stride 2 is not. */
    tg_state b1;
    m_blend1_pos(&b1);
    tg_aos_in in = aos_in_all(base);
    in.weights.stride = 4;
    tg_aos_out out = {ob, 0, 16, 4, 0};
    expect_aos(&b1, &in, &out, NV, TG_OK, ob, sizeof ob, NULL, "1 weight, stride 4");
    in.weights.stride = 2;
    expect_aos(&b1, &in, &out, NV, TG_ERR_STRIDE, ob, sizeof ob, NULL, "1 weight, stride 2");
}

static void test_aos_overflow(void **state)
{
    (void)state;
    static vbuf v;
    vbuf_fill(&v);
    float ob[NV * 4];
    tg_state st;
    d3d_full(&st);
    for (int c = 0; c < 16; c++) {
        tg_aos_in in = aos_in_all(v.bytes);
        tg_aos_out out = {ob, 0, 16, 4, 0};
        size_t n = NV;
        switch (c) {
        case 0:
            n = SIZE_MAX;
            break;
        case 1:
            n = SIZE_MAX / 64 + 1;
            break; /* input stride 64 overflows, output 16 does not */
        case 2:
            n = SIZE_MAX / 16 + 1;
            break;
        case 3:
            n = SIZE_MAX / 2;
            break;
        case 4:
            in.position.stride = SIZE_MAX / 4 * 4;
            n = 3;
            break;
        case 5:
            out.stride = (SIZE_MAX / 2 + 1);
            n = 3;
            break;
        case 6:
            in.normal.offset = SIZE_MAX - 11;
            n = 1;
            break; /* base + offset wraps */
        case 7:
            out.offset = SIZE_MAX - 15;
            n = 1;
            break;
        case 8: /* base + offset fits, the element's end does not */
            in.position.offset = (size_t)(UINTPTR_MAX - (uintptr_t)v.bytes) / 4 * 4;
            n = 1;
            break;
        default:
            continue;
        }
        char what[64];
        snprintf(what, sizeof what, "overflow case %d", c);
        expect_aos(&st, &in, &out, n, TG_ERR_OVERFLOW, ob, sizeof ob, NULL, what);
    }
}

/* Overlap inside one vertex buffer: ProcessVertices into place is accepted when the written
 * bytes are disjoint from the bytes read, rejected otherwise. */
static void test_aos_overlap(void **state)
{
    (void)state;
    /* 32-byte vertex: x y z nx ny nz tu tv */
    enum { NVX = 8 };
    static _Alignas(64) unsigned char vb[NVX * 32 + 64];
    static unsigned char ref[sizeof vb];
    for (size_t i = 0; i < sizeof vb / 4; i++) {
        float f = (float)(0.125 * (double)(i % 7) - 0.4);
        memcpy(ref + 4 * i, &f, 4);
    }
    tg_state refl;
    m_refl(&refl); /* reads position and normal */
    tg_state pass;
    m_pass(&pass); /* reads tex (2 floats at 24) */
    for (int c = 0; c < 16; c++) {
        tg_aos_in in = {.position = {vb, 0, 32},
                        .normal = {vb, 12, 32},
                        .texcoord = {{vb, 24, 32}},
                        .texcoord_size = {2}};
        tg_aos_out out = {vb, 24, 32, 2, 0};
        const tg_state *use = &refl;
        tg_status want = TG_ERR_OVERLAP;
        size_t n = NVX;
        const char *what;
        switch (c) {
        case 0:
            out.offset = 0;
            what = "output over the position";
            break;
        case 1:
            out.offset = 12;
            out.count = 3;
            what = "output over the normal";
            break;
        case 2:
            out.offset = 8;
            what = "output over z and nx";
            break;
        case 3:
            out.offset = 20;
            what = "output over nz";
            break;
        case 4:
            out.count = 4;
            what = "output over the next vertex's position";
            break;
        case 5:
            out.count = 3;
            what = "3 floats at 24 run into the next vertex";
            break;
        case 6:
            use = &pass;
            what = "output over the texcoord read";
            break;
        case 7:
            use = &pass;
            out.offset = 28;
            out.count = 1;
            what = "output over tv";
            break;
        case 8:
            out.base = vb + 4;
            out.offset = 0;
            what = "output base inside the position";
            break;
        case 9:
            out.stride = 16;
            out.offset = 24;
            what = "stride-16 output into the inputs";
            break;
        /* accepted */
        case 10:
            want = TG_OK;
            what = "in place: tu tv from position and normal";
            break;
        case 11:
            want = TG_OK;
            out.count = 4;
            n = 1;
            what = "one vertex, 4 floats at 24";
            break;
        case 12:
            want = TG_OK;
            out.offset = 24;
            out.count = 1;
            out.stride = 32;
            what = "in place, tu only";
            break;
        case 13:
            want = TG_OK;
            use = &pass;
            in.texcoord[0].offset = 24;
            out.offset = 12;
            out.count = 3;
            /* passthru reads only tex (24..32); writing over position/normal is fine */
            what = "passthru into the position/normal bytes";
            break;
        default:
            continue;
        }
        /* give only the streams the state reads */
        if (use == &refl) {
            in.texcoord[0].base = NULL;
            in.texcoord_size[0] = 0;
        } else {
            in.position.base = NULL;
            in.normal.base = NULL;
        }
        char wbuf[128];
        snprintf(wbuf, sizeof wbuf, "AoS overlap: %s", what);
        expect_aos(use, &in, &out, n, want, vb, sizeof vb, ref, wbuf);
        if (want == TG_OK && c == 10) {
            /* the read bytes are unchanged, tu/tv equal the oracle */
            for (size_t i = 0; i < NVX; i++) {
                assert_memory_equal(vb + 32 * i, ref + 32 * i, 24);
                float f[8];
                memcpy(f, vb + 32 * i, sizeof f);
                oracle_vertex ov;
                memset(&ov, 0, sizeof ov);
                ov.x = (double)f[0];
                ov.y = (double)f[1];
                ov.z = (double)f[2];
                ov.nx = (double)f[3];
                ov.ny = (double)f[4];
                ov.nz = (double)f[5];
                double want4[4];
                assert_int_equal(oracle_eval(use, &ov, want4), 0);
                for (int k = 0; k < 2; k++)
                    assert_true(tu_abs_err((double)f[6 + k], want4[k]) <= 1e-5);
            }
        }
    }
}

/* In place with different strides, the issue's layout: normals (and positions) in 32-byte
 * records, (tu, tv) every 64 bytes at +24, so each output lands on the free bytes of every
 * other record. The bytes are disjoint: accepted on every ISA, by the SDK mapping's interleaved
 * kernel and by the block path (reflection), with the values of a run into a separate buffer
 * (bit for bit) and of the double oracle. Then true overlaps with different strides: a layout
 * whose only shared byte is one byte of record 7 is rejected with 8 vertices and accepted with
 * 7. */
static void test_aos_overlap_strides(void **state)
{
    (void)state;
    enum { NVX = 40 };
    static unsigned char vb[NVX * 64 + 64], init[sizeof vb], sep[NVX * 64 + 64];
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x0E71Au);
    for (size_t i = 0; i < sizeof init / 4; i++) {
        float f = (float)tu_uniform(&r, -1.0, 1.0);
        memcpy(init + 4 * i, &f, 4);
    }
    for (int which = 0; which < 2; which++) {
        tg_state st;
        if (which == 0) {
            m_sdk(&st);
            tu_random_affine(&r, st.world[0], 1.0, 1.0, 0.5, 0);
        } else {
            m_refl(&st);
            tu_random_affine(&r, st.world[0], 0.5, 2.0, 0.5, 1);
            st.view[14] = 5.0f;
        }
        for (int isa = TG_ISA_SCALAR; isa <= TG_ISA_AVX512; isa++) {
            if (!tg_isa_supported((tg_isa)isa))
                continue;
            tg_plan *p = make_plan(&st);
            assert_int_equal(tg_plan_set_isa(p, (tg_isa)isa), TG_OK);
            memcpy(vb, init, sizeof vb);
            tg_aos_in in = {.position = {which ? vb : NULL, 0, 32}, .normal = {vb, 12, 32}};
            tg_aos_out out = {vb, 24, 64, 2, 0};
            tg_status s = tg_run_aos(p, &in, &out, NVX);
            if (s != TG_OK)
                fail_msg("%s, isa %s: in place with strides 32 / 64: %d (%s), want TG_OK",
                         which ? "reflection" : "SDK", tg_isa_name((tg_isa)isa), (int)s,
                         tg_status_str(s));
            /* the same inputs, the output in a buffer of its own */
            memcpy(sep, init, sizeof sep);
            tg_aos_out out2 = {sep, 24, 64, 2, 0};
            assert_int_equal(tg_run_aos(p, &in, &out2, NVX), TG_OK);
            for (size_t b = 0; b < sizeof vb; b++) {
                int written = b >= 24 && (b - 24) % 64 < 8 && (b - 24) / 64 < NVX;
                if (vb[b] != (written ? sep[b] : init[b]))
                    fail_msg("%s, isa %s: byte %zu is %d, want %d (%s)",
                             which ? "reflection" : "SDK", tg_isa_name((tg_isa)isa), b, vb[b],
                             written ? sep[b] : init[b],
                             written ? "the separate buffer's" : "unchanged");
            }
            for (size_t i = 0; i < NVX; i++) {
                float f[6], uv[2];
                memcpy(f, init + 32 * i, sizeof f);
                memcpy(uv, vb + 24 + 64 * i, sizeof uv);
                oracle_vertex ov;
                memset(&ov, 0, sizeof ov);
                ov.x = (double)f[0], ov.y = (double)f[1], ov.z = (double)f[2];
                ov.nx = (double)f[3], ov.ny = (double)f[4], ov.nz = (double)f[5];
                double want[4];
                assert_int_equal(oracle_eval(&st, &ov, want), 0);
                for (int k = 0; k < 2; k++)
                    if (!(tu_abs_err((double)uv[k], want[k]) <= 1e-5 * fmax(1.0, fabs(want[k]))))
                        fail_msg("%s, isa %s, vertex %zu, component %d: %.9g, oracle %.9g",
                                 which ? "reflection" : "SDK", tg_isa_name((tg_isa)isa), i, k,
                                 (double)uv[k], want[k]);
            }
            tg_plan_destroy(p);
        }
    }

    /* normals at 40 + 60 i, (tu, tv) at 5 + 64 j: record k's output starts 35 - 4k bytes before
     * its normal, so only record 7's output reaches its normal, by one byte (460); the other
     * pairs are at least 29 bytes apart */
    tg_state sdk;
    m_sdk(&sdk);
    for (size_t n = 1; n <= 9; n++) {
        tg_aos_in in = {.normal = {vb, 40, 60}};
        tg_aos_out out = {vb, 5, 64, 2, 0};
        char what[96];
        snprintf(what, sizeof what, "strides 60 / 64, %zu vertices (one byte of record 7 shared)",
                 n);
        memcpy(vb, init, sizeof vb);
        expect_aos(&sdk, &in, &out, n, n >= 8 ? TG_ERR_OVERLAP : TG_OK, vb, sizeof vb, init, what);
        /* the strides exchanged: normals at 5 + 64 j, (tu, tv) at 44 + 60 i, 39 - 4k bytes after
         * record k's normal: only record 7's output starts on its normal's last byte (464) */
        tg_aos_in in2 = {.normal = {vb, 5, 64}};
        tg_aos_out out2 = {vb, 44, 60, 2, 0};
        expect_aos(&sdk, &in2, &out2, n, n >= 8 ? TG_ERR_OVERLAP : TG_OK, vb, sizeof vb, init,
                   what);
    }
}

/* The bytes each stream of a random small layout touches, against tg_run_aos: overlap exactly
 * when a byte is both read and written (brute force over a byte map), on many layouts with equal
 * and different strides, byte-odd offsets and strides, 0-24 vertices, for plans that read one
 * to three streams; an accepted call writes exactly the output's bytes, with the values of a run
 * into a separate buffer. */
static void test_aos_overlap_random(void **state)
{
    (void)state;
    enum { POOLB = 1600 };
    static unsigned char vb[POOLB], init[POOLB], sep[POOLB], map[POOLB];
    tu_rng r;
    tu_rng_init(&r, tu_seed() ^ 0x0B17Eu);
    for (size_t i = 0; i < POOLB / 4; i++) {
        float f = (float)tu_uniform(&r, -1.0, 1.0);
        memcpy(init + 4 * i, &f, 4);
    }
    /* plans: SDK (normal), reflection (position, normal), passthru (texcoord, 1-4 floats),
     * blending (position, 2 weights) */
    tg_state st[4];
    m_sdk(&st[0]);
    m_refl(&st[1]);
    m_pass(&st[2]);
    m_blend1_pos(&st[3]);
    st[3].vertex_blend = TG_VBLEND_2WEIGHTS;
    tg_plan *plans[4][4];
    for (int k = 0; k < 4; k++)
        for (int isa = 0; isa < 4; isa++) {
            plans[k][isa] = make_plan(&st[k]);
            if (tg_plan_set_isa(plans[k][isa], (tg_isa)isa) != TG_OK)
                assert_int_equal(tg_plan_set_isa(plans[k][isa], TG_ISA_SCALAR), TG_OK);
        }
    int seen[2][2] = {{0, 0}, {0, 0}}; /* [equal strides][overlap] */
    for (int it = 0; it < 40000; it++) {
        int k = (int)(tu_next(&r) % 4);
        size_t n = (size_t)(tu_next(&r) % 25);
        /* the streams the plan reads: position, normal, weights, texcoord */
        size_t size[4] = {0, 0, 0, 0};
        uint32_t tex_count = 0;
        if (k == 0)
            size[1] = 12;
        else if (k == 1)
            size[0] = size[1] = 12;
        else if (k == 2)
            tex_count = 1 + (uint32_t)(tu_next(&r) % 4), size[3] = 4 * tex_count;
        else
            size[0] = 12, size[2] = 8;
        uint32_t count = (k == 0 ? 2 : 1) + (uint32_t)(tu_next(&r) % (k == 0 ? 3 : 4));
        size_t osize = 4 * count;
        /* one stride for everything (a vertex buffer) or one per stream */
        int equal = tu_next(&r) % 3 == 0;
        size_t vstride = 16 + tu_next(&r) % 48;
        size_t off[5], stride[5], sz[5] = {size[0], size[1], size[2], size[3], osize};
        int fits = 1;
        for (int s = 0; s < 5; s++) {
            if (s < 4 && !sz[s])
                continue;
            stride[s] = equal ? vstride : sz[s] + tu_next(&r) % 40;
            if (stride[s] < sz[s])
                stride[s] = sz[s];
            off[s] = tu_next(&r) % 96;
            if (n && off[s] + (n - 1) * stride[s] + sz[s] > POOLB)
                fits = 0;
        }
        if (!fits)
            continue;
        /* one time in two, an output record placed against an input record: ending on its
         * first byte, just before it, starting on its last byte or just after it */
        if (n && tu_next(&r) % 2) {
            int s = (int)(tu_next(&r) % 4);
            while (!sz[s])
                s = (s + 1) % 4;
            size_t rec = off[s] + (size_t)(tu_next(&r) % n) * stride[s];
            size_t j = (size_t)(tu_next(&r) % n);
            long long at; /* where output record j starts */
            switch (tu_next(&r) % 4) {
            case 0:
                at = (long long)(rec + sz[s]) - 1;
                break;
            case 1:
                at = (long long)(rec + sz[s]);
                break;
            case 2:
                at = (long long)rec + 1 - (long long)osize;
                break;
            default:
                at = (long long)rec - (long long)osize;
                break;
            }
            at -= (long long)(j * stride[4]);
            if (at < 0 || (size_t)at + (n - 1) * stride[4] + osize > POOLB)
                continue;
            off[4] = (size_t)at;
        }
        /* the brute-force oracle: 1 = read, 2 = written */
        memset(map, 0, sizeof map);
        for (int s = 0; s < 4; s++)
            for (size_t i = 0; sz[s] && i < n; i++)
                memset(map + off[s] + i * stride[s], 1, sz[s]);
        int overlap = 0;
        for (size_t i = 0; i < n; i++)
            for (size_t b = 0; b < osize; b++) {
                unsigned char *m = &map[off[4] + i * stride[4] + b];
                overlap |= *m == 1;
                *m = 2;
            }
        int eq = 1;
        for (int s = 0; s < 4; s++)
            eq &= !sz[s] || stride[s] == stride[4];
        seen[eq][overlap]++;
        tg_aos_in in;
        memset(&in, 0, sizeof in);
        tg_aos_stream *sp[4] = {&in.position, &in.normal, &in.weights, &in.texcoord[0]};
        for (int s = 0; s < 4; s++)
            if (sz[s])
                *sp[s] = (tg_aos_stream){vb, off[s], stride[s]};
        in.weight_count = (uint32_t)(sz[2] / sizeof(float));
        in.texcoord_size[0] = tex_count;
        tg_aos_out out = {vb, off[4], stride[4], count, 0};
        int isa = (int)(tu_next(&r) % 4);
        tg_plan *p = plans[k][isa];
        memcpy(vb, init, sizeof vb);
        tg_status s = tg_run_aos(p, &in, &out, n);
        tg_status want = overlap ? TG_ERR_OVERLAP : TG_OK;
        if (s != want) {
            char desc[256];
            int len = snprintf(desc, sizeof desc, "plan %d, n %zu:", k, n);
            for (int t = 0; t < 5; t++)
                if (t == 4 || sz[t])
                    len += snprintf(desc + len, sizeof desc - (size_t)len, " %s %zu+%zu*i (%zu)",
                                    t == 4 ? "out" : "in", off[t], stride[t], sz[t]);
            fail_msg("random layout %d: %s: got %d (%s), want %d", it, desc, (int)s,
                     tg_status_str(s), (int)want);
        }
        if (s != TG_OK) {
            assert_memory_equal(vb, init, sizeof vb);
            continue;
        }
        /* the same run into a separate buffer; floats compared bitwise (the inputs read at
         * byte-odd offsets can be any bits, NaN included: equal NaN-ness is enough there) */
        memcpy(sep, init, sizeof sep);
        tg_aos_out o2 = {sep, off[4], stride[4], count, 0};
        for (int t = 0; t < 4; t++)
            if (sz[t])
                sp[t]->base = init;
        assert_int_equal(tg_run_aos(p, &in, &o2, n), TG_OK);
        for (size_t b = 0; b < POOLB; b++)
            if (map[b] != 2 && vb[b] != init[b])
                fail_msg("random layout %d: byte %zu written outside the output", it, b);
        for (size_t i = 0; i < n; i++)
            for (uint32_t c = 0; c < count; c++) {
                float x, y;
                size_t at = off[4] + i * stride[4] + 4 * c;
                memcpy(&x, vb + at, 4);
                memcpy(&y, sep + at, 4);
                if (!(tu_same_bits(x, y) || (isnan(x) && isnan(y))))
                    fail_msg("random layout %d: vertex %zu component %u: %.9g in place, %.9g "
                             "separate",
                             it, i, (unsigned)c, (double)x, (double)y);
            }
    }
    for (int k = 0; k < 4; k++)
        for (int isa = 0; isa < 4; isa++)
            tg_plan_destroy(plans[k][isa]);
    fprintf(stderr,
            "random layouts: equal strides %d disjoint / %d overlapping, different strides %d "
            "/ %d\n",
            seen[1][0], seen[1][1], seen[0][0], seen[0][1]);
    /* the draw must reach all four kinds in numbers */
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            assert_true(seen[a][b] > 1000);
}

/* ---- tg_gl_eye_plane ------------------------------------------------------------------------ */

/* tg_state_check: for each cause of TG_ERR_ENUM, _STATE and _MATRIX, the reason written out by
 * hand (it names the field and its value), the status tg_plan_create returns, and TG_OK with ""
 * for valid states. */
static void test_state_check_reasons(void **state)
{
    (void)state;
    enum { D3D, GL };
    struct {
        int api;
        int field; /* which change below */
        uint32_t value;
        tg_status want;
        const char *why;
    } cases[] = {
        {D3D, 0, 2, TG_ERR_ENUM, "api: 2 is neither TG_API_D3D (0) nor TG_API_GL (1)"},
        {D3D, 1, 2, TG_ERR_ENUM, "spheremap: 2 is not a valid value (0..1)"},
        {D3D, 2, 3, TG_ERR_ENUM, "nonlocal: 3 is not a valid value (0..2)"},
        {D3D, 3, 2, TG_ERR_ENUM, "count1: 2 is not a valid value (0..1)"},
        {D3D, 4, 2, TG_ERR_ENUM, "blend_normal: 2 is not a valid value (0..1)"},
        {GL, 5, 7, TG_ERR_ENUM, "singular: 7 is not a valid value (0..1)"},
        {D3D, 6, 2, TG_ERR_ENUM, "position: 2 is not a valid value (0..1)"},
        {D3D, 7, 2, TG_ERR_ENUM, "projected: 2 is not a valid value (0..1)"},
        {GL, 8, 4, TG_ERR_ENUM, "tier: 4 is not a valid value (0..3)"},
        {D3D, 9, 0x50000, TG_ERR_ENUM,
         "stage[0].texcoord_index: TCI 0x50000 is not a D3DTSS_TCI_* mode (0x0, 0x10000 .. "
         "0x40000) or an SDK mapping "
         "(0x7f010000, 0x7f020000)"},
        {D3D, 11, 4, TG_ERR_ENUM, "vertex_blend: 4 is not DISABLE or 1..3 WEIGHTS (0..3) or 0WEIGHTS (256)"},
        {D3D, 12, 2, TG_ERR_STATE,
         "vertex_blend: stage[0]'s TCI SDK_SPHEREMAP takes no vertex blending, got 2 weights"},
        {D3D, 13, TG_TTFF_COUNT3 | TG_TTFF_PROJECTED, TG_ERR_STATE,
         "stage[0].ttff: TCI LEGACY_SDK_SPHEREMAP takes no texture transform (DISABLE), "
         "got COUNT3|PROJECTED"},
        {GL, 14, 1, TG_ERR_ENUM,
         "stage[0].gl_texgen[1] (T): 0x2403 is not a GL texgen mode (0 none, 0x2400..0x2402, "
         "0x8511, "
         "0x8512)"},
        {GL, 15, 2, TG_ERR_STATE,
         "stage[0].gl_texgen[2] (R): SPHERE_MAP is only valid for S and T"},
        {GL, 15, 3, TG_ERR_STATE,
         "stage[0].gl_texgen[3] (Q): SPHERE_MAP is only valid for S and T"},
        {GL, 16, TG_GL_NORMAL_MAP, TG_ERR_STATE,
         "stage[0].gl_texgen[3] (Q): NORMAL_MAP is only valid for S, T and R"},
        {GL, 16, TG_GL_REFLECTION_MAP, TG_ERR_STATE,
         "stage[0].gl_texgen[3] (Q): REFLECTION_MAP is only valid for S, T and R"},
        {D3D, 17, 0, TG_ERR_MATRIX, "world[2]: element 5 (_22) is NaN"},
        {D3D, 18, 0, TG_ERR_MATRIX, "view: element 12 (_41) is +Inf"},
        {D3D, 19, 0, TG_ERR_MATRIX, "stage[0].texture: element 15 (_44) is -Inf"},
        {D3D, 20, 0, TG_ERR_MATRIX, "world[1] * view: the product overflows float"},
        {GL, 21, 0, TG_ERR_MATRIX, "modelview: element 3 is NaN"},
        {GL, 22, 0, TG_ERR_MATRIX, "stage[0].eye_plane[2] (R): element 1 is +Inf"},
        {GL, 23, 0, TG_ERR_MATRIX, "stage[0].object_plane[3] (Q): element 0 is NaN"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        tg_state st;
        if (cases[k].api == GL)
            tg_state_init_gl(&st);
        else
            tg_state_init_d3d(&st);
        uint32_t v = cases[k].value;
        switch (cases[k].field) {
        case 0: st.api = (tg_api)v; break;
        case 1: st.spheremap = (tg_spheremap_policy)v; break;
        case 2: st.nonlocal = (tg_nonlocal_policy)v; break;
        case 3: st.count1 = (tg_count1_policy)v; break;
        case 4: st.blend_normal = (tg_blend_normal_policy)v; break;
        case 5: st.singular = (tg_singular_policy)v; break;
        case 6: st.position = (tg_position_policy)v; break;
        case 7: st.projected = (tg_projected_policy)v; break;
        case 8: st.tier = (tg_tier)v; break;
        case 9:
            st.stage[0].texcoord_index = v;
            break;
        case 10:
            st.stage[0].ttff = v;
            break;
        case 11: st.vertex_blend = v; break;
        case 12:
            st.stage[0].texcoord_index = TG_TCI_SDK_SPHEREMAP, st.vertex_blend = v;
            break;
        case 13:
            st.stage[0].texcoord_index = TG_TCI_LEGACY_SDK_SPHEREMAP, st.stage[0].ttff = v;
            break;
        case 14:
            st.stage[0].gl_texgen[v] = 0x2403u;
            break;
        case 15:
            st.stage[0].gl_texgen[v] = TG_GL_SPHERE_MAP;
            break;
        case 16:
            st.stage[0].gl_texgen[3] = v;
            break;
        case 17: st.vertex_blend = 2, st.world[2][5] = NAN; break;
        case 18: st.view[12] = INFINITY; break;
        case 19:
            st.stage[0].texture[15] = -INFINITY;
            break;
        case 20: /* finite matrices whose product does not fit a float: 1e20 * 1e20 */
            st.vertex_blend = 1;
            st.world[1][0] = 1e20f, st.view[0] = 1e20f;
            break;
        case 21: st.modelview[3] = NAN; break;
        case 22:
            st.stage[0].eye_plane[2][1] = INFINITY;
            break;
        default:
            st.stage[0].object_plane[3][0] = NAN;
            break;
        }
        char why[256];
        tg_status s = tg_state_check(&st, why, sizeof why);
        tg_plan *p = NULL;
        tg_status sp = tg_plan_create(&st, &p);
        if (s != cases[k].want || sp != s || strcmp(why, cases[k].why) != 0) {
            print_error("case %zu: tg_state_check %d (tg_plan_create %d), want %d;\n  reason "
                        "'%s'\n  want   '%s'\n",
                        k, (int)s, (int)sp, (int)cases[k].want, why, cases[k].why);
            tg_plan_destroy(p);
            fail();
        }
    }

    /* valid states: TG_OK and an empty reason; NULL: TG_ERR_NULL */
    tg_state st;
    char why[64];
    tg_state_init_d3d(&st);
    st.vertex_blend = 3;
    st.world[3][0] = 2.0f;
    st.stage[0].ttff = TG_TTFF_COUNT2 | TG_TTFF_PROJECTED;
    memset(why, 'x', sizeof why);
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_OK);
    assert_string_equal(why, "");
    tg_state_init_gl(&st);
    st.stage[0].gl_texgen[0] = st.stage[0].gl_texgen[1] = TG_GL_SPHERE_MAP;
    st.stage[0].gl_texgen[2] = TG_GL_REFLECTION_MAP;
    assert_int_equal(tg_state_check(&st, why, sizeof why), TG_OK);
    assert_string_equal(why, "");
    assert_int_equal(tg_state_check(&st, NULL, 0), TG_OK);
    assert_int_equal(tg_state_check(NULL, why, sizeof why), TG_ERR_NULL);
    assert_string_equal(why, "the state is NULL");

    /* a short buffer holds the start of the reason, terminated; NULL or 0 bytes: status only */
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_SDK_SPHEREMAP;
    st.stage[0].ttff = TG_TTFF_COUNT2;
    memset(why, 'x', sizeof why);
    assert_int_equal(tg_state_check(&st, why, 9), TG_ERR_STATE);
    assert_string_equal(why, "stage[0]");
    assert_int_equal(why[9], 'x');
    assert_int_equal(tg_state_check(&st, why, 0), TG_ERR_STATE);
    assert_int_equal(why[0], 's');
    assert_int_equal(tg_state_check(&st, NULL, 100), TG_ERR_STATE);
}

static void test_gl_eye_plane(void **state)
{
    (void)state;
    float mv[16], plane[4] = {0, 0, 1, 0}, out[4];
    tu_identity(mv);
    mv[14] = -5.0f; /* glTranslatef(0, 0, -5) */
    assert_int_equal(tg_gl_eye_plane(NULL, mv, out), TG_ERR_NULL);
    assert_int_equal(tg_gl_eye_plane(plane, NULL, out), TG_ERR_NULL);
    assert_int_equal(tg_gl_eye_plane(plane, mv, NULL), TG_ERR_NULL);

    /* hand-worked: plane z = 0 in object space is z_eye = -5, i.e. (0, 0, 1, 5) */
    fill_canary(out, sizeof out);
    assert_int_equal(tg_gl_eye_plane(plane, mv, out), TG_OK);
    assert_true(out[0] == 0.0f && out[1] == 0.0f && out[2] == 1.0f && out[3] == 5.0f);

    for (int c = 0; c < 8; c++) {
        tu_identity(mv);
        switch (c) {
        case 0:
            mv[5] = 0.0f;
            break; /* scale 0 on y */
        case 1:
            mv[0] = mv[5] = mv[10] = 0.0f;
            break; /* all scales 0 */
        case 2:
            mv[15] = 0.0f;
            break; /* 4x4 singular, 3x3 fine */
        case 3:
            mv[1] = 1.0f;
            mv[5] = 1.0f;
            mv[4] = 1.0f;
            mv[0] = 1.0f;
            break; /* equal rows */
        case 4:
            mv[3] = NAN;
            break;
        case 5:
            mv[12] = INFINITY;
            break;
        case 6:
            mv[9] = -INFINITY;
            break;
        default:
            for (int e = 0; e < 16; e++)
                mv[e] = 0.0f;
            break;
        }
        fill_canary(out, sizeof out);
        tg_status s = tg_gl_eye_plane(plane, mv, out);
        if (s != TG_ERR_MATRIX || !canary_intact(out, sizeof out)) {
            print_error("eye plane case %d: got %d (%s), output %s\n", c, (int)s, tg_status_str(s),
                        canary_intact(out, sizeof out) ? "intact" : "WRITTEN");
            fail();
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_str),
        cmocka_unit_test(test_isa_name_version),
        cmocka_unit_test(test_plan_null),
        cmocka_unit_test(test_plan_nomem),
        cmocka_unit_test(test_plan_bad_api),
        cmocka_unit_test(test_plan_bad_tci),
        cmocka_unit_test(test_plan_any_ttff),
        cmocka_unit_test(test_plan_bad_vertex_blend),
        cmocka_unit_test(test_plan_bad_policies),
        cmocka_unit_test(test_plan_bad_gl_modes),
        cmocka_unit_test(test_plan_sdk_state),
        cmocka_unit_test(test_plan_nonfinite_matrices),
        cmocka_unit_test(test_plan_other_api_ignored),
        cmocka_unit_test(test_state_check_reasons),
        cmocka_unit_test(test_soa_null),
        cmocka_unit_test(test_soa_missing_streams),
        cmocka_unit_test(test_soa_components),
        cmocka_unit_test(test_out_flags),
        cmocka_unit_test(test_soa_overflow),
        cmocka_unit_test(test_soa_overlap),
        cmocka_unit_test(test_aos_null),
        cmocka_unit_test(test_aos_missing_streams),
        cmocka_unit_test(test_aos_components),
        cmocka_unit_test(test_aos_stride),
        cmocka_unit_test(test_aos_overflow),
        cmocka_unit_test(test_aos_overlap),
        cmocka_unit_test(test_aos_overlap_strides),
        cmocka_unit_test(test_aos_overlap_random),
        cmocka_unit_test(test_gl_eye_plane),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
