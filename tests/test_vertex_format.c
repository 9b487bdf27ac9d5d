/* test_vertex_format.c - D3D FVF codes and D3D9 vertex declarations decoded into
 * tg_vertex_format (tg_fvf_decode, tg_decl_decode, tg_fvf_check, tg_decl_check):
 *  - the D3D constants and macros against Microsoft's documented values;
 *  - a table of real formats against offsets worked out by hand (in the comments);
 *  - every TEXCOORDSIZE combination of 8 sets (4^8 FVFs) and every low word of an FVF (2^16,
 *    texcoord sizes 0) against an independent computation written here, encoding sizes the way
 *    D3DFVF_TEXCOORDSIZEn does;
 *  - every error: its status, its reason, and the output left untouched (canary bytes);
 *  - declarations equivalent to FVFs (built here from Microsoft's declaration / FVF mapping
 *    table, and as Wine's d3d9 tests record Windows' own conversion) decoding to the same
 *    struct, and the declaration errors with their accepted neighbours. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "texgen.h"

#define A TG_VF_ABSENT

/* D3DFVF_TEXTUREFORMATn (D3DFVF_TEXCOORDSIZEN's page): the 2-bit code of a set of n floats. */
static uint32_t texture_format(uint32_t floats)
{
    switch (floats) {
    case 1:
        return 3;
    case 2:
        return 0;
    case 3:
        return 1;
    default:
        return 2;
    }
}
/* D3DFVF_TEXCOORDSIZEn(set), written from the documented macros. */
static uint32_t texcoordsize(uint32_t floats, uint32_t set)
{
    return texture_format(floats) << (set * 2 + 16);
}

/* ---- canaries ----------------------------------------------------------------------------- */

static void fill_canary(void *p, size_t n)
{
    unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        b[i] = (unsigned char)(0x5Au ^ (i * 29u));
}
static int canary_intact(const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        if (b[i] != (unsigned char)(0x5Au ^ (i * 29u)))
            return 0;
    return 1;
}

/* ---- expected formats --------------------------------------------------------------------- */

/* Every element absent, counts 0, position XYZ at 0 (every successful decode has one). */
static tg_vertex_format want_base(size_t stride)
{
    tg_vertex_format f;
    memset(&f, 0, sizeof f);
    f.stride = stride;
    f.position = TG_VF_POSITION_XYZ;
    f.position_offset = 0;
    f.weight_offset = f.indices_offset = f.normal_offset = A;
    f.psize_offset = f.diffuse_offset = f.specular_offset = A;
    for (int k = 0; k < 8; k++)
        f.tex_offset[k] = A;
    return f;
}

/* Field by field (cmocka prints the values), then every byte: the decoders write every field
 * and the struct has no padding, so a canary left anywhere in *got fails the memcmp. */
static void expect_format_(const tg_vertex_format *got, const tg_vertex_format *want,
                           const char *what)
{
    if (memcmp(got, want, sizeof *got) == 0)
        return;
    print_error("format of %s differs:\n", what);
    assert_int_equal(got->stride, want->stride);
    assert_int_equal(got->position, want->position);
    assert_int_equal(got->position_offset, want->position_offset);
    assert_int_equal(got->weight_count, want->weight_count);
    assert_int_equal(got->weight_offset, want->weight_offset);
    assert_int_equal(got->indices, want->indices);
    assert_int_equal(got->indices_offset, want->indices_offset);
    assert_int_equal(got->normal_offset, want->normal_offset);
    assert_int_equal(got->psize_offset, want->psize_offset);
    assert_int_equal(got->diffuse_offset, want->diffuse_offset);
    assert_int_equal(got->specular_offset, want->specular_offset);
    assert_int_equal(got->tex_count, want->tex_count);
    for (int k = 0; k < 8; k++) {
        assert_int_equal(got->tex_offset[k], want->tex_offset[k]);
        assert_int_equal(got->tex_components[k], want->tex_components[k]);
    }
    fail_msg("%s: the fields agree but the bytes differ (padding or an unwritten byte)", what);
}
#define expect_format(got, want, what) expect_format_((got), (want), (what))

/* tg_fvf_decode into a canary-filled struct, which it must overwrite entirely. */
static tg_status fvf_decode(uint32_t fvf, tg_vertex_format *out)
{
    fill_canary(out, sizeof *out);
    return tg_fvf_decode(fvf, out);
}

/* ---- the constants ------------------------------------------------------------------------ */

/* The values Microsoft documents (d3d9types.h: D3DFVF, D3DFVF_TEXCOORDSIZEN, D3DDECLTYPE,
 * D3DDECLUSAGE, D3DDECLMETHOD, D3DVERTEXELEMENT9). */
static void test_constants(void **state)
{
    (void)state;
    assert_int_equal(TG_FVF_XYZ, 0x002);
    assert_int_equal(TG_FVF_XYZRHW, 0x004);
    assert_int_equal(TG_FVF_XYZB1, 0x006);
    assert_int_equal(TG_FVF_XYZB2, 0x008);
    assert_int_equal(TG_FVF_XYZB3, 0x00A);
    assert_int_equal(TG_FVF_XYZB4, 0x00C);
    assert_int_equal(TG_FVF_XYZB5, 0x00E);
    assert_int_equal(TG_FVF_XYZW, 0x4002);
    assert_int_equal(TG_FVF_POSITION_MASK, 0x400E);
    assert_int_equal(TG_FVF_NORMAL, 0x010);
    assert_int_equal(TG_FVF_PSIZE, 0x020);
    assert_int_equal(TG_FVF_DIFFUSE, 0x040);
    assert_int_equal(TG_FVF_SPECULAR, 0x080);
    assert_int_equal(TG_FVF_TEXCOUNT_MASK, 0xF00);
    assert_int_equal(TG_FVF_TEXCOUNT_SHIFT, 8);
    assert_int_equal(TG_FVF_LASTBETA_UBYTE4, 0x1000);
    assert_int_equal(TG_FVF_LASTBETA_D3DCOLOR, 0x8000);
    assert_int_equal(TG_FVF_TEX(1), 0x100);
    assert_int_equal(TG_FVF_TEX(8), 0x800);
    for (uint32_t set = 0; set < 8; set++) {
        assert_int_equal(TG_FVF_TEXCOORDSIZE1(set), texcoordsize(1, set));
        assert_int_equal(TG_FVF_TEXCOORDSIZE2(set), texcoordsize(2, set));
        assert_int_equal(TG_FVF_TEXCOORDSIZE3(set), texcoordsize(3, set));
        assert_int_equal(TG_FVF_TEXCOORDSIZE4(set), texcoordsize(4, set));
    }
    assert_int_equal(TG_FVF_TEXCOORDSIZE3(1), 0x40000);
    assert_int_equal(TG_FVF_TEXCOORDSIZE1(7), 0xC0000000u);

    assert_int_equal(TG_DECLTYPE_FLOAT1, 0);
    assert_int_equal(TG_DECLTYPE_FLOAT4, 3);
    assert_int_equal(TG_DECLTYPE_D3DCOLOR, 4);
    assert_int_equal(TG_DECLTYPE_UBYTE4, 5);
    assert_int_equal(TG_DECLTYPE_SHORT2, 6);
    assert_int_equal(TG_DECLTYPE_FLOAT16_2, 15);
    assert_int_equal(TG_DECLTYPE_UNUSED, 17);
    assert_int_equal(TG_DECLMETHOD_DEFAULT, 0);
    assert_int_equal(TG_DECLMETHOD_CROSSUV, 3);
    assert_int_equal(TG_DECLMETHOD_LOOKUPPRESAMPLED, 6);
    assert_int_equal(TG_DECLUSAGE_POSITION, 0);
    assert_int_equal(TG_DECLUSAGE_BLENDWEIGHT, 1);
    assert_int_equal(TG_DECLUSAGE_BLENDINDICES, 2);
    assert_int_equal(TG_DECLUSAGE_NORMAL, 3);
    assert_int_equal(TG_DECLUSAGE_PSIZE, 4);
    assert_int_equal(TG_DECLUSAGE_TEXCOORD, 5);
    assert_int_equal(TG_DECLUSAGE_POSITIONT, 9);
    assert_int_equal(TG_DECLUSAGE_COLOR, 10);
    assert_int_equal(TG_DECLUSAGE_SAMPLE, 13);
    assert_int_equal(TG_DECL_END_STREAM, 0xFF);

    /* D3DVERTEXELEMENT9: WORD Stream, WORD Offset, BYTE Type, Method, Usage, UsageIndex. */
    assert_int_equal(sizeof(tg_vertex_element), 8);
    assert_int_equal(offsetof(tg_vertex_element, stream), 0);
    assert_int_equal(offsetof(tg_vertex_element, offset), 2);
    assert_int_equal(offsetof(tg_vertex_element, type), 4);
    assert_int_equal(offsetof(tg_vertex_element, method), 5);
    assert_int_equal(offsetof(tg_vertex_element, usage), 6);
    assert_int_equal(offsetof(tg_vertex_element, usage_index), 7);
}

/* ---- real formats ------------------------------------------------------------------------- */

typedef struct fvf_case {
    const char *name;
    uint32_t fvf;
    size_t stride;
    uint32_t weights;
    size_t weight_off;
    uint32_t indices;
    size_t indices_off;
    size_t normal, psize, diffuse, specular;
    uint32_t ntex;
    size_t tex_off[8]; /* sets 0..ntex-1; the others are absent */
    uint32_t tex_n[8];
} fvf_case;

#define XYZ TG_FVF_XYZ
#define NRM TG_FVF_NORMAL
#define PSZ TG_FVF_PSIZE
#define DIF TG_FVF_DIFFUSE
#define SPC TG_FVF_SPECULAR
#define LBU TG_FVF_LASTBETA_UBYTE4
#define LBC TG_FVF_LASTBETA_D3DCOLOR
#define NOI TG_VF_INDICES_NONE
#define UB4 TG_VF_INDICES_UBYTE4
#define COL TG_VF_INDICES_D3DCOLOR

/* Offsets by hand: position 12 bytes, each beta 4, normal 12, psize / diffuse / specular 4,
 * each texture float 4, packed in that order. */
static const fvf_case fvf_cases[] = {
    /* D3DFVF_VERTEX (D3D7's D3DVERTEX): xyz 0-11, normal 12-23, (tu,tv) 24-31 = 32 bytes */
    {"XYZ|NORMAL|TEX1", XYZ | NRM | TG_FVF_TEX(1), 32, 0, A, NOI, A, 12, A, A, A, 1, {24}, {2}},
    /* xyz 0-11, diffuse 12-15, (tu,tv) 16-23 = 24 */
    {"XYZ|DIFFUSE|TEX1", XYZ | DIF | TG_FVF_TEX(1), 24, 0, A, NOI, A, A, A, 12, A, 1, {16}, {2}},
    /* D3DFVF_LVERTEX (D3D7's D3DLVERTEX: x y z dwReserved color specular tu tv; the reserved
     * bit 0x20 of D3D7 is D3D9's PSIZE): psize 12, diffuse 16, specular 20, tex 24 = 32 */
    {"XYZ|PSIZE|DIFFUSE|SPECULAR|TEX1 (LVERTEX)", XYZ | PSZ | DIF | SPC | TG_FVF_TEX(1), 32, 0, A,
     NOI, A, A, 12, 16, 20, 1, {24}, {2}},
    /* The FVF page's BLENDVERTEX: xyz, blend1-3 12-23, normal 24-35, (tu,tv) 36-43 = 44 */
    {"XYZB3|NORMAL|TEX1", TG_FVF_XYZB3 | NRM | TG_FVF_TEX(1), 44, 3, 12, NOI, A, 24, A, A, A, 1,
     {36}, {2}},
    /* The same page with LASTBETA_UBYTE4: blend1-3 12-23, DWORD indices 24-27, normal 28-39,
     * (tu,tv) 40-47 = 48 */
    {"XYZB4|LASTBETA_UBYTE4|NORMAL|TEX1", TG_FVF_XYZB4 | LBU | NRM | TG_FVF_TEX(1), 48, 3, 12,
     UB4, 24, 28, A, A, A, 1, {40}, {2}},
    /* weights 12-19, normal 20-31, set 0 (2 floats) 32-39, set 1 (3 floats) 40-51 = 52 */
    {"XYZB2|NORMAL|TEX2|TEXCOORDSIZE3(1)",
     TG_FVF_XYZB2 | NRM | TG_FVF_TEX(2) | TG_FVF_TEXCOORDSIZE3(1), 52, 2, 12, NOI, A, 20, A, A,
     A, 2, {32, 40}, {2, 3}},
    /* normal 12, psize 24, diffuse 28, specular 32, sets of 2 floats at 36 + 8k, 36 + 64 = 100 */
    {"XYZ|NORMAL|PSIZE|DIFFUSE|SPECULAR|TEX8", XYZ | NRM | PSZ | DIF | SPC | TG_FVF_TEX(8), 100,
     0, A, NOI, A, 12, 24, 28, 32, 8, {36, 44, 52, 60, 68, 76, 84, 92}, {2, 2, 2, 2, 2, 2, 2, 2}},
    /* The TEXCOORDSIZEN page's example: normal 12, diffuse 24, specular 28, set 0 (1 float)
     * 32-35, set 1 (2 floats) 36-43 = 44 */
    {"XYZ|NORMAL|DIFFUSE|SPECULAR|TEX2|TEXCOORDSIZE1(0)|TEXCOORDSIZE2(1)",
     XYZ | NRM | DIF | SPC | TG_FVF_TEX(2) | TG_FVF_TEXCOORDSIZE1(0) | TG_FVF_TEXCOORDSIZE2(1),
     44, 0, A, NOI, A, 12, A, 24, 28, 2, {32, 36}, {1, 2}},
    /* Wine's d3d9 test (Windows' conversion): POSITION 0, BLENDWEIGHT FLOAT4 12, COLOR0 28,
     * COLOR1 32, TEXCOORD0 FLOAT2 36, TEXCOORD1 FLOAT3 44; 44 + 12 = 56 */
    {"XYZB4|SPECULAR|DIFFUSE|TEX2|TEXCOORDSIZE2(0)|TEXCOORDSIZE3(1)",
     TG_FVF_XYZB4 | SPC | DIF | TG_FVF_TEX(2) | TG_FVF_TEXCOORDSIZE2(0) |
         TG_FVF_TEXCOORDSIZE3(1),
     56, 4, 12, NOI, A, A, A, 28, 32, 2, {36, 44}, {2, 3}},
    /* Wine's four sets of 1, 3, 2, 4 floats (at 0, 4, 16, 24 there), after a position:
     * 12, 16, 28, 36; 36 + 16 = 52 */
    {"XYZ|TEX4|TEXCOORDSIZE1(0)|3(1)|2(2)|4(3)",
     XYZ | TG_FVF_TEX(4) | TG_FVF_TEXCOORDSIZE1(0) | TG_FVF_TEXCOORDSIZE3(1) |
         TG_FVF_TEXCOORDSIZE2(2) | TG_FVF_TEXCOORDSIZE4(3),
     52, 0, A, NOI, A, A, A, A, A, 4, {12, 16, 28, 36}, {1, 3, 2, 4}},
    /* position alone */
    {"XYZ", XYZ, 12, 0, A, NOI, A, A, A, A, A, 0, {0}, {0}},
    /* TEX0 with a normal: 24 */
    {"XYZ|NORMAL", XYZ | NRM, 24, 0, A, NOI, A, 12, A, A, A, 0, {0}, {0}},
    /* one beta, a weight: 12-15 = 16 */
    {"XYZB1", TG_FVF_XYZB1, 16, 1, 12, NOI, A, A, A, A, A, 0, {0}, {0}},
    /* one beta that is the indices: no weight, indices 12-15 = 16 (Wine: BLENDINDICES 12) */
    {"XYZB1|LASTBETA_UBYTE4", TG_FVF_XYZB1 | LBU, 16, 0, A, UB4, 12, A, A, A, A, 0, {0}, {0}},
    /* indices as D3DCOLOR 12-15, normal 16-27 = 28 */
    {"XYZB1|LASTBETA_D3DCOLOR|NORMAL", TG_FVF_XYZB1 | LBC | NRM, 28, 0, A, COL, 12, 16, A, A, A,
     0, {0}, {0}},
    /* one weight 12-15, indices 16-19 = 20 (Wine: BLENDINDICES at 16) */
    {"XYZB2|LASTBETA_D3DCOLOR", TG_FVF_XYZB2 | LBC, 20, 1, 12, COL, 16, A, A, A, A, 0, {0}, {0}},
    /* three weights 12-23, indices 24-27 = 28 (Wine: BLENDINDICES D3DCOLOR at 24) */
    {"XYZB4|LASTBETA_D3DCOLOR", TG_FVF_XYZB4 | LBC, 28, 3, 12, COL, 24, A, A, A, A, 0, {0}, {0}},
    /* five betas, all weights: 12-31 = 32 */
    {"XYZB5", TG_FVF_XYZB5, 32, 5, 12, NOI, A, A, A, A, A, 0, {0}, {0}},
    /* four weights 12-27, indices 28-31, normal 32-43, (tu,tv) 44-51 = 52 (Wine: BLENDWEIGHT
     * FLOAT4 12, BLENDINDICES 28) */
    {"XYZB5|LASTBETA_D3DCOLOR|NORMAL|TEX1", TG_FVF_XYZB5 | LBC | NRM | TG_FVF_TEX(1), 52, 4, 12,
     COL, 28, 32, A, A, A, 1, {44}, {2}},
    /* the sizes of sets past TEXCOUNT describe nothing: set 0 (2 floats) 12-19 = 20 */
    {"XYZ|TEX1|TEXCOORDSIZE3(1)|TEXCOORDSIZE1(7)",
     XYZ | TG_FVF_TEX(1) | TG_FVF_TEXCOORDSIZE3(1) | TG_FVF_TEXCOORDSIZE1(7), 20, 0, A, NOI, A,
     A, A, A, A, 1, {12}, {2}},
};

static tg_vertex_format want_of_case(const fvf_case *c)
{
    tg_vertex_format f = want_base(c->stride);
    f.weight_count = c->weights;
    f.weight_offset = c->weight_off;
    f.indices = c->indices;
    f.indices_offset = c->indices_off;
    f.normal_offset = c->normal;
    f.psize_offset = c->psize;
    f.diffuse_offset = c->diffuse;
    f.specular_offset = c->specular;
    f.tex_count = c->ntex;
    for (uint32_t k = 0; k < c->ntex; k++) {
        f.tex_offset[k] = c->tex_off[k];
        f.tex_components[k] = c->tex_n[k];
    }
    return f;
}

static void test_fvf_real_formats(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof fvf_cases / sizeof fvf_cases[0]; i++) {
        const fvf_case *c = &fvf_cases[i];
        tg_vertex_format got, want = want_of_case(c);
        tg_status s = fvf_decode(c->fvf, &got);
        if (s != TG_OK)
            fail_msg("%s (0x%08x): %s", c->name, (unsigned)c->fvf, tg_status_str(s));
        expect_format(&got, &want, c->name);
        char why[200] = "canary";
        assert_int_equal(tg_fvf_check(c->fvf, why, sizeof why), TG_OK);
        assert_string_equal(why, "");
    }
}

/* ---- every TEXCOORDSIZE combination of 8 sets --------------------------------------------- */

/* Sets k = 0..7 get 1 + ((combo >> 2k) & 3) floats; the FVF is built with the documented
 * TEXCOORDSIZEn encoding, the offsets are the running sum from the end of the fixed part. */
static void test_fvf_every_texcoordsize(void **state)
{
    (void)state;
    /* fixed parts: XYZ|NORMAL (24 bytes), and one with blending and colours:
     * XYZB3|LASTBETA_UBYTE4 (12 + 8 + 4) | DIFFUSE | SPECULAR = 32 bytes */
    static const struct {
        uint32_t fvf;
        size_t base;
    } fixed[2] = {{XYZ | NRM, 24}, {TG_FVF_XYZB3 | LBU | DIF | SPC, 32}};
    for (int p = 0; p < 2; p++) {
        for (uint32_t combo = 0; combo < 65536; combo++) {
            uint32_t floats[8], fvf = fixed[p].fvf | TG_FVF_TEX(8);
            for (uint32_t k = 0; k < 8; k++) {
                floats[k] = 1 + ((combo >> (2 * k)) & 3);
                fvf |= texcoordsize(floats[k], k);
            }
            tg_vertex_format got;
            tg_status s = fvf_decode(fvf, &got);
            if (s != TG_OK)
                fail_msg("0x%08x: %s", (unsigned)fvf, tg_status_str(s));
            size_t at = fixed[p].base;
            for (uint32_t k = 0; k < 8; k++) {
                if (got.tex_offset[k] != at || got.tex_components[k] != floats[k])
                    fail_msg("0x%08x set %u: %zu floats at %zu, want %u at %zu", (unsigned)fvf,
                             (unsigned)k, (size_t)got.tex_components[k], got.tex_offset[k],
                             (unsigned)floats[k], at);
                at += 4 * floats[k];
            }
            if (got.stride != at || got.tex_count != 8)
                fail_msg("0x%08x: stride %zu, %u sets; want %zu, 8", (unsigned)fvf, got.stride,
                         (unsigned)got.tex_count, at);

            /* The same sizes with TEXCOUNT n = combo % 9: the first n sets as above, the sizes of
             * the others ignored, and nothing else changes. */
            const uint32_t n = combo % 9;
            tg_vertex_format few;
            s = fvf_decode((fvf & ~(uint32_t)TG_FVF_TEXCOUNT_MASK) | TG_FVF_TEX(n), &few);
            assert_int_equal(s, TG_OK);
            tg_vertex_format want = got;
            size_t end = fixed[p].base;
            for (uint32_t k = 0; k < 8; k++) {
                if (k < n) {
                    end += 4 * floats[k];
                } else {
                    want.tex_offset[k] = A;
                    want.tex_components[k] = 0;
                }
            }
            want.tex_count = n;
            want.stride = end;
            if (memcmp(&few, &want, sizeof few) != 0)
                expect_format(&few, &want, "TEXCOUNT below 8");
        }
    }
}

/* ---- every low word ----------------------------------------------------------------------- */

/* The statuses an FVF's faults call for (any one of them may be returned when there are
 * several); none for a valid FVF. Written from the D3DFVF page, apart from the library. */
typedef struct faults {
    int n;
    tg_status s[6];
} faults;

static faults fvf_faults(uint32_t fvf)
{
    faults f = {0, {TG_OK}};
    const uint32_t pos = fvf & 0x400Eu;
    const int valid_pos = pos == 0x002 || pos == 0x004 || pos == 0x006 || pos == 0x008 ||
                          pos == 0x00A || pos == 0x00C || pos == 0x00E || pos == 0x4002 || pos == 0;
    const int has_betas = pos >= 0x006 && pos <= 0x00E;
    if (fvf & 0x2001u) /* D3DFVF_RESERVED0, the free bit of D3DFVF_RESERVED2 */
        f.s[f.n++] = TG_ERR_ENUM;
    if (!valid_pos)
        f.s[f.n++] = TG_ERR_ENUM;
    if (((fvf >> 8) & 0xF) > 8)
        f.s[f.n++] = TG_ERR_COMPONENTS;
    if ((fvf & 0x9000u) == 0x9000u)
        f.s[f.n++] = TG_ERR_STATE;
    if ((fvf & 0x9000u) && !has_betas)
        f.s[f.n++] = TG_ERR_STATE;
    if (valid_pos && (pos == 0 || pos == 0x004))
        f.s[f.n++] = TG_ERR_MISSING_STREAM;
    if (pos == 0x4002)
        f.s[f.n++] = TG_ERR_STATE;
    return f;
}

/* All 65536 low words (texcoord sizes 0: 2 floats a set): the status against fvf_faults, the
 * check's status and reason, the output untouched on error; for a valid FVF the vertex size
 * as a sum of element sizes and the element order. */
static void test_fvf_every_low_word(void **state)
{
    (void)state;
    int valid = 0;
    for (uint32_t fvf = 0; fvf < 0x10000u; fvf++) {
        const faults want = fvf_faults(fvf);
        tg_vertex_format got;
        const tg_status s = fvf_decode(fvf, &got);
        char why[256];
        memset(why, 'x', sizeof why);
        const tg_status sc = tg_fvf_check(fvf, why, sizeof why);
        assert_int_equal(sc, s);
        if (want.n == 0) {
            if (s != TG_OK)
                fail_msg("0x%04x: %s (%s), want TG_OK", (unsigned)fvf, tg_status_str(s), why);
            assert_string_equal(why, "");
        } else {
            int listed = 0;
            for (int i = 0; i < want.n; i++)
                listed |= want.s[i] == s;
            if (!listed)
                fail_msg("0x%04x: %s (%s), not a status its faults call for", (unsigned)fvf,
                         tg_status_str(s), why);
            if (!canary_intact(&got, sizeof got))
                fail_msg("0x%04x: the output was written on error", (unsigned)fvf);
            char head[32];
            snprintf(head, sizeof head, "fvf 0x%08x: ", (unsigned)fvf);
            if (strncmp(why, head, strlen(head)) != 0 || strlen(why) <= strlen(head))
                fail_msg("0x%04x: reason '%s'", (unsigned)fvf, why);
            continue;
        }
        valid++;
        const uint32_t pos = fvf & 0x400Eu;
        const uint32_t betas = pos == 0x002 ? 0 : (pos - 0x006) / 2 + 1;
        const int lastbeta = (fvf & 0x9000u) != 0;
        const uint32_t ntex = (fvf >> 8) & 0xF;
        const size_t size = 12 + 4 * (size_t)betas + ((fvf & 0x10) ? 12 : 0) +
                            ((fvf & 0x20) ? 4 : 0) + ((fvf & 0x40) ? 4 : 0) +
                            ((fvf & 0x80) ? 4 : 0) + 8 * (size_t)ntex;
        assert_int_equal(got.stride, size);
        assert_int_equal(got.position, TG_VF_POSITION_XYZ);
        assert_int_equal(got.position_offset, 0);
        assert_int_equal(got.weight_count, betas - (uint32_t)lastbeta);
        assert_int_equal(got.weight_offset, got.weight_count ? 12 : A);
        assert_int_equal(got.indices, !lastbeta                ? TG_VF_INDICES_NONE
                                      : (fvf & 0x1000u) != 0u ? TG_VF_INDICES_UBYTE4
                                                              : TG_VF_INDICES_D3DCOLOR);
        assert_int_equal(got.indices_offset, lastbeta ? 12 + 4 * (size_t)(betas - 1) : A);
        assert_int_equal(got.tex_count, ntex);
        /* each element present starts where the ones before it end, in the FVF order */
        size_t at = 12 + 4 * (size_t)betas;
        const size_t *const opt[4] = {&got.normal_offset, &got.psize_offset, &got.diffuse_offset,
                                      &got.specular_offset};
        static const uint32_t bit[4] = {0x10, 0x20, 0x40, 0x80};
        static const size_t bytes[4] = {12, 4, 4, 4};
        for (int i = 0; i < 4; i++) {
            if (fvf & bit[i]) {
                assert_int_equal(*opt[i], at);
                at += bytes[i];
            } else {
                assert_int_equal(*opt[i], A);
            }
        }
        for (uint32_t k = 0; k < 8; k++) {
            assert_int_equal(got.tex_offset[k], k < ntex ? at + 8 * k : A);
            assert_int_equal(got.tex_components[k], k < ntex ? 2 : 0);
        }
    }
    /* 6 positions x (1 + 2 LASTBETA for the 5 with betas) x 16 optional-element choices x 9
     * texcounts */
    assert_int_equal(valid, (1 + 5 * 3) * 16 * 9);
}

/* ---- FVF errors --------------------------------------------------------------------------- */

typedef struct fvf_error {
    uint32_t fvf;
    tg_status status;
    const char *reason; /* a part of the reason */
} fvf_error;

static const fvf_error fvf_errors[] = {
    /* unknown bits */
    {XYZ | 0x001, TG_ERR_ENUM, "reserved bits 0x1"},
    {XYZ | NRM | 0x2000, TG_ERR_ENUM, "reserved bits 0x2000"},
    {0x4006, TG_ERR_ENUM, "position bits 0x4006"},
    {0x4000 | NRM, TG_ERR_ENUM, "position bits 0x4000"},
    {0x400E | TG_FVF_TEX(1), TG_ERR_ENUM, "position bits 0x400e"},
    /* more than 8 texture coordinate sets */
    {XYZ | TG_FVF_TEX(9), TG_ERR_COMPONENTS, "TEXCOUNT 9"},
    {XYZ | NRM | TG_FVF_TEX(15), TG_ERR_COMPONENTS, "TEXCOUNT 15"},
    /* LASTBETA flags */
    {TG_FVF_XYZB2 | LBU | LBC, TG_ERR_STATE, "LASTBETA_UBYTE4 and LASTBETA_D3DCOLOR together"},
    {TG_FVF_XYZB5 | LBU | LBC | NRM, TG_ERR_STATE, "together"},
    {XYZ | LBU | NRM, TG_ERR_STATE, "LASTBETA_UBYTE4 needs a position with betas"},
    {XYZ | LBC, TG_ERR_STATE, "LASTBETA_D3DCOLOR needs a position with betas (XYZB1..XYZB5), "
                              "got XYZ"},
    {LBC | NRM, TG_ERR_STATE, "got no position"},
    {TG_FVF_XYZRHW | LBU, TG_ERR_STATE, "got XYZRHW"},
    {TG_FVF_XYZW | LBC, TG_ERR_STATE, "got XYZW"},
    /* no position texgen can transform */
    {0, TG_ERR_MISSING_STREAM, "no position"},
    {NRM | TG_FVF_TEX(1), TG_ERR_MISSING_STREAM, "no position"},
    {TG_FVF_XYZRHW | DIF | TG_FVF_TEX(1), TG_ERR_MISSING_STREAM, "XYZRHW vertices are already "
                                                                 "transformed"},
    {TG_FVF_XYZW | TG_FVF_TEX(1), TG_ERR_STATE, "XYZW is a clip-space position"},
};

static void test_fvf_errors(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof fvf_errors / sizeof fvf_errors[0]; i++) {
        const fvf_error *e = &fvf_errors[i];
        tg_vertex_format out;
        const tg_status s = fvf_decode(e->fvf, &out);
        if (s != e->status)
            fail_msg("0x%08x: %s, want %s", (unsigned)e->fvf, tg_status_str(s),
                     tg_status_str(e->status));
        if (!canary_intact(&out, sizeof out))
            fail_msg("0x%08x: the output was written", (unsigned)e->fvf);
        char why[256];
        assert_int_equal(tg_fvf_check(e->fvf, why, sizeof why), e->status);
        char head[32];
        snprintf(head, sizeof head, "fvf 0x%08x: ", (unsigned)e->fvf);
        if (strncmp(why, head, strlen(head)) != 0 || !strstr(why, e->reason))
            fail_msg("0x%08x: reason '%s', want '%s...%s...'", (unsigned)e->fvf, why, head,
                     e->reason);
        /* NULL why, and a short one: truncated, NUL-terminated, nothing past len */
        assert_int_equal(tg_fvf_check(e->fvf, NULL, 0), e->status);
        assert_int_equal(tg_fvf_check(e->fvf, NULL, 100), e->status);
        char small[12];
        memset(small, 'x', sizeof small);
        assert_int_equal(tg_fvf_check(e->fvf, small, 8), e->status);
        assert_int_equal(strlen(small), 7);
        assert_memory_equal(small, why, 7);
        assert_int_equal(small[8], 'x');
        memset(small, 'x', sizeof small);
        assert_int_equal(tg_fvf_check(e->fvf, small, 0), e->status);
        assert_int_equal(small[0], 'x');
    }
    /* a NULL output: TG_ERR_NULL, for valid and invalid codes */
    assert_int_equal(tg_fvf_decode(XYZ | NRM | TG_FVF_TEX(1), NULL), TG_ERR_NULL);
    assert_int_equal(tg_fvf_decode(0x4006, NULL), TG_ERR_NULL);
}

/* ---- declarations ------------------------------------------------------------------------- */

#define EL(stream, offset, type, usage, index)                                                    \
    {(uint16_t)(stream), (uint16_t)(offset), (uint8_t)(type), TG_DECLMETHOD_DEFAULT,              \
     (uint8_t)(usage), (uint8_t)(index)}
#define END {0xFF, 0, TG_DECLTYPE_UNUSED, 0, 0, 0}
#define COUNT_OF(a) (sizeof(a) / sizeof((a)[0]))

/* tg_decl_decode into a canary-filled struct. */
static tg_status decl_decode(const tg_vertex_element *el, size_t n, size_t stride,
                             tg_vertex_format *out)
{
    fill_canary(out, sizeof *out);
    return tg_decl_decode(el, n, stride, out);
}

/* The declaration of an FVF's vertex, from Microsoft's mapping table: POSITION FLOAT3,
 * BLENDWEIGHT FLOATn (n weights), BLENDINDICES UBYTE4 / D3DCOLOR, NORMAL FLOAT3, PSIZE FLOAT1,
 * COLOR 0 / 1 D3DCOLOR, TEXCOORD k FLOATm, at the packed FVF offsets; ended by D3DDECL_END.
 * Returns the number of elements before the end, or -1 for an FVF with more than 4 weights
 * (XYZB5 without a LASTBETA flag: no FLOATn holds 5). *stride gets the vertex size. */
static int decl_of_fvf(uint32_t fvf, tg_vertex_element el[16], size_t *stride)
{
    const uint32_t pos = fvf & 0x400Eu;
    const uint32_t betas = pos == 0x002 ? 0 : (pos - 0x006) / 2 + 1;
    const uint32_t lastbeta = fvf & 0x9000u;
    const uint32_t weights = lastbeta ? betas - 1 : betas;
    if (weights > 4)
        return -1;
    int n = 0;
    uint32_t at = 0;
    const tg_vertex_element end = END;
    tg_vertex_element e = EL(0, at, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0);
    el[n++] = e;
    at += 12;
    if (weights) {
        tg_vertex_element w =
            EL(0, at, TG_DECLTYPE_FLOAT1 + weights - 1, TG_DECLUSAGE_BLENDWEIGHT, 0);
        el[n++] = w;
        at += 4 * weights;
    }
    if (lastbeta) {
        tg_vertex_element b =
            EL(0, at, lastbeta == 0x1000u ? TG_DECLTYPE_UBYTE4 : TG_DECLTYPE_D3DCOLOR,
               TG_DECLUSAGE_BLENDINDICES, 0);
        el[n++] = b;
        at += 4;
    }
    if (fvf & 0x10) {
        tg_vertex_element x = EL(0, at, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_NORMAL, 0);
        el[n++] = x;
        at += 12;
    }
    if (fvf & 0x20) {
        tg_vertex_element x = EL(0, at, TG_DECLTYPE_FLOAT1, TG_DECLUSAGE_PSIZE, 0);
        el[n++] = x;
        at += 4;
    }
    for (uint32_t c = 0; c < 2; c++) {
        if (fvf & (0x40u << c)) {
            tg_vertex_element x = EL(0, at, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, c);
            el[n++] = x;
            at += 4;
        }
    }
    const uint32_t ntex = (fvf >> 8) & 0xF;
    for (uint32_t k = 0; k < ntex; k++) {
        const uint32_t code = (fvf >> (16 + 2 * k)) & 3;
        uint32_t floats = 1;
        while (texture_format(floats) != code)
            floats++;
        tg_vertex_element x =
            EL(0, at, TG_DECLTYPE_FLOAT1 + floats - 1, TG_DECLUSAGE_TEXCOORD, k);
        el[n++] = x;
        at += 4 * floats;
    }
    el[n] = end;
    *stride = at;
    return n;
}

/* Every format of the table with a declaration decodes to the same struct both ways, with the
 * count given exactly, ended by D3DDECL_END, and with the elements in reverse order. */
/* ProcessVertices destinations are usually transformed vertices: tg_fvf_decode_dest takes
 * XYZRHW, hand-worked: D3DFVF_XYZRHW | DIFFUSE | SPECULAR | TEX2 with set 1 of 3 floats:
 * position (4 floats) 0..15, diffuse at 16, specular at 20, set 0 (2 floats) at 24, set 1 (3
 * floats) at 32, stride 44. As an input it is refused (no object-space position), and
 * tg_aos_out_from_format gives exactly the two sets. The other errors are tg_fvf_decode's. */
static void test_fvf_dest(void **state)
{
    (void)state;
    tg_vertex_format vf;
    const uint32_t fvf = TG_FVF_XYZRHW | TG_FVF_DIFFUSE | TG_FVF_SPECULAR | TG_FVF_TEX(2) |
                         TG_FVF_TEXCOORDSIZE3(1);
    assert_int_equal(tg_fvf_decode(fvf, &vf), TG_ERR_MISSING_STREAM);
    assert_int_equal(tg_fvf_decode_dest(fvf, &vf), TG_OK);
    assert_int_equal(vf.position, TG_VF_POSITION_XYZRHW);
    assert_int_equal(vf.position_offset, 0);
    assert_int_equal(vf.diffuse_offset, 16);
    assert_int_equal(vf.specular_offset, 20);
    assert_int_equal(vf.tex_count, 2);
    assert_int_equal(vf.tex_offset[0], 24);
    assert_int_equal(vf.tex_components[0], 2);
    assert_int_equal(vf.tex_offset[1], 32);
    assert_int_equal(vf.tex_components[1], 3);
    assert_int_equal(vf.stride, 44);
    assert_true(vf.normal_offset == TG_VF_ABSENT && vf.weight_offset == TG_VF_ABSENT);
    char why[160];
    assert_int_equal(tg_fvf_check_dest(fvf, why, sizeof why), TG_OK);
    assert_string_equal(why, "");
    unsigned char buf[44 * 3];
    tg_aos_in in;
    assert_int_equal(tg_aos_in_from_format(&vf, buf, &in), TG_ERR_MISSING_STREAM);
    tg_aos_out out[TG_MAX_STAGES];
    uint32_t n = 99;
    assert_int_equal(tg_aos_out_from_format(&vf, buf, 0, out, &n), TG_OK);
    assert_int_equal(n, 2);
    assert_true(out[0].base == buf && out[0].offset == 24 && out[0].stride == 44 &&
                out[0].count == 2);
    assert_true(out[1].base == buf && out[1].offset == 32 && out[1].stride == 44 &&
                out[1].count == 3);
    /* an XYZ destination decodes as tg_fvf_decode does it */
    tg_vertex_format a, b;
    assert_int_equal(tg_fvf_decode(TG_FVF_XYZ | TG_FVF_NORMAL | TG_FVF_TEX(1), &a), TG_OK);
    assert_int_equal(tg_fvf_decode_dest(TG_FVF_XYZ | TG_FVF_NORMAL | TG_FVF_TEX(1), &b), TG_OK);
    assert_memory_equal(&a, &b, sizeof a);
    /* XYZW and a missing position stay errors; NULL out */
    assert_int_equal(tg_fvf_decode_dest(TG_FVF_XYZW, &vf), TG_ERR_STATE);
    assert_int_equal(tg_fvf_decode_dest(TG_FVF_TEX(1), &vf), TG_ERR_MISSING_STREAM);
    assert_int_equal(tg_fvf_decode_dest(TG_FVF_XYZRHW, NULL), TG_ERR_NULL);
}

/* A vertex holds the weights its FVF declares: XYZB1 one. VERTEXBLEND 2WEIGHTS over it would
 * read the normal's first float as the second weight; the run refuses it with
 * TG_ERR_COMPONENTS and writes nothing, and 1WEIGHTS runs. */
static void test_weights_of_format(void **state)
{
    (void)state;
    tg_vertex_format vf;
    assert_int_equal(tg_fvf_decode(TG_FVF_XYZB1 | TG_FVF_NORMAL, &vf), TG_OK);
    assert_int_equal(vf.weight_count, 1);
    float vb[2][7] = {{0, 0, 5, 0.5f, 0, 0, -1}, {1, 0, 5, 0.25f, 0, 1, 0}};
    tg_aos_in in;
    assert_int_equal(tg_aos_in_from_format(&vf, vb, &in), TG_OK);
    assert_int_equal(in.weight_count, 1);
    float o[2][4] = {{-7, -7, -7, -7}, {-7, -7, -7, -7}};
    tg_aos_out out = {o, 0, 16, 4, 0};
    tg_state st;
    tg_state_init_d3d(&st);
    st.stage[0].texcoord_index = TG_TCI_CAMERASPACENORMAL;
    st.vertex_blend = TG_VBLEND_2WEIGHTS;
    assert_int_equal(tg_eval_aos(&st, &in, &out, 2), TG_ERR_COMPONENTS);
    for (int i = 0; i < 2; i++)
        for (int c = 0; c < 4; c++)
            assert_true(o[i][c] == -7.0f);
    st.vertex_blend = TG_VBLEND_1WEIGHTS; /* identity worlds: N = n */
    assert_int_equal(tg_eval_aos(&st, &in, &out, 2), TG_OK);
    assert_true(o[0][0] == 0.0f && o[0][1] == 0.0f && o[0][2] == -1.0f && o[0][3] == 0.0f);
    assert_true(o[1][0] == 0.0f && o[1][1] == 1.0f && o[1][2] == 0.0f);
}

static void test_decl_equals_fvf(void **state)
{
    (void)state;
    int compared = 0;
    for (size_t i = 0; i < COUNT_OF(fvf_cases); i++) {
        const fvf_case *c = &fvf_cases[i];
        tg_vertex_element el[16], rev[16];
        size_t stride;
        const int n = decl_of_fvf(c->fvf, el, &stride);
        if (n < 0)
            continue;
        assert_int_equal(stride, c->stride);
        tg_vertex_format from_fvf, from_decl;
        assert_int_equal(fvf_decode(c->fvf, &from_fvf), TG_OK);
        assert_int_equal(decl_decode(el, (size_t)n, stride, &from_decl), TG_OK);
        expect_format(&from_decl, &from_fvf, c->name);
        assert_int_equal(decl_decode(el, 16, stride, &from_decl), TG_OK); /* up to END */
        expect_format(&from_decl, &from_fvf, c->name);
        for (int k = 0; k < n; k++)
            rev[k] = el[n - 1 - k];
        assert_int_equal(decl_decode(rev, (size_t)n, stride, &from_decl), TG_OK);
        expect_format(&from_decl, &from_fvf, c->name);
        char why[64] = "canary";
        assert_int_equal(tg_decl_check(el, (size_t)n, stride, why, sizeof why), TG_OK);
        assert_string_equal(why, "");
        compared++;
    }
    assert_int_equal(compared, (int)COUNT_OF(fvf_cases) - 1); /* all but XYZB5 */

    /* every TEXCOORDSIZE combination of 8 sets, with blending, both ways */
    for (uint32_t combo = 0; combo < 65536; combo++) {
        uint32_t fvf = TG_FVF_XYZB4 | LBC | NRM | SPC | TG_FVF_TEX(8);
        for (uint32_t k = 0; k < 8; k++)
            fvf |= texcoordsize(1 + ((combo >> (2 * k)) & 3), k);
        tg_vertex_element el[16];
        size_t stride;
        const int n = decl_of_fvf(fvf, el, &stride);
        tg_vertex_format a, b;
        assert_int_equal(fvf_decode(fvf, &a), TG_OK);
        assert_int_equal(decl_decode(el, (size_t)n, stride, &b), TG_OK);
        if (memcmp(&a, &b, sizeof a) != 0)
            expect_format(&b, &a, "TEXCOORDSIZE combination");
    }
}

/* Declarations as Wine's d3d9 vertexdeclaration test records Windows' FVF conversion, with
 * their offsets as written there. */
static void test_decl_windows_conversions(void **state)
{
    (void)state;
    static const tg_vertex_element b4_color[] = {
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0),
        EL(0, 12, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_BLENDWEIGHT, 0),
        EL(0, 24, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_BLENDINDICES, 0), END};
    static const tg_vertex_element b5_ubyte4[] = {
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0),
        EL(0, 12, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_BLENDWEIGHT, 0),
        EL(0, 28, TG_DECLTYPE_UBYTE4, TG_DECLUSAGE_BLENDINDICES, 0), END};
    static const tg_vertex_element combination[] = {
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0),
        EL(0, 12, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_BLENDWEIGHT, 0),
        EL(0, 28, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, 0),
        EL(0, 32, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, 1),
        EL(0, 36, TG_DECLTYPE_FLOAT2, TG_DECLUSAGE_TEXCOORD, 0),
        EL(0, 44, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_TEXCOORD, 1), END};
    static const struct {
        const tg_vertex_element *el;
        uint32_t fvf;
        size_t stride;
    } cases[] = {
        {b4_color, TG_FVF_XYZB4 | LBC, 28},
        {b5_ubyte4, TG_FVF_XYZB5 | LBU, 32},
        {combination,
         TG_FVF_XYZB4 | SPC | DIF | TG_FVF_TEXCOORDSIZE2(0) | TG_FVF_TEXCOORDSIZE3(1) |
             TG_FVF_TEX(2),
         56},
    };
    for (size_t i = 0; i < COUNT_OF(cases); i++) {
        tg_vertex_format a, b;
        assert_int_equal(fvf_decode(cases[i].fvf, &a), TG_OK);
        assert_int_equal(a.stride, cases[i].stride);
        assert_int_equal(decl_decode(cases[i].el, 64, cases[i].stride, &b), TG_OK);
        expect_format(&b, &a, "Windows' conversion");
    }

    /* D3DVERTEXELEMENT9 arrays copy straight in */
    struct d3dvertexelement9 {
        uint16_t Stream, Offset;
        uint8_t Type, Method, Usage, UsageIndex;
    } d3d[3] = {{0, 0, 2, 0, 0, 0}, {0, 12, 2, 0, 3, 0}, {0xFF, 0, 17, 0, 0, 0}};
    tg_vertex_element el[3];
    assert_int_equal(sizeof d3d, sizeof el);
    memcpy(el, d3d, sizeof el);
    tg_vertex_format f, want = want_base(24);
    want.normal_offset = 12;
    assert_int_equal(decl_decode(el, 3, 24, &f), TG_OK);
    expect_format(&f, &want, "copied D3DVERTEXELEMENT9");
}

/* What a declaration says that an FVF cannot: offsets in any order with gaps, a stride larger
 * than the elements, texcoord sets left out, and the elements texgen ignores. */
static void test_decl_layouts(void **state)
{
    (void)state;
    tg_vertex_format f, want;

    /* normal first, position at 16, TEXCOORD0 FLOAT2 at 40 and TEXCOORD2 FLOAT4 at 48 (set 1
     * left out), stride 64 */
    static const tg_vertex_element gaps[] = {
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_NORMAL, 0),
        EL(0, 16, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0),
        EL(0, 40, TG_DECLTYPE_FLOAT2, TG_DECLUSAGE_TEXCOORD, 0),
        EL(0, 48, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_TEXCOORD, 2), END};
    want = want_base(64);
    want.position_offset = 16;
    want.normal_offset = 0;
    want.tex_count = 3;
    want.tex_offset[0] = 40;
    want.tex_components[0] = 2;
    want.tex_offset[2] = 48;
    want.tex_components[2] = 4;
    assert_int_equal(decl_decode(gaps, COUNT_OF(gaps), 64, &f), TG_OK);
    expect_format(&f, &want, "gaps");
    /* the last element ends exactly at the stride: 48 + 16 = 64 */
    char why[200];
    assert_int_equal(tg_decl_check(gaps, COUNT_OF(gaps), 64, why, sizeof why), TG_OK);
    assert_int_equal(tg_decl_check(gaps, COUNT_OF(gaps), 63, why, sizeof why), TG_ERR_STRIDE);

    /* ignored: TEXCOORD 8, POSITION 1 and NORMAL 1 (tweening), TANGENT as FLOAT16_4, FOG,
     * SAMPLE with method LOOKUP, COLOR 0 as FLOAT4 (not the FVF's diffuse), COLOR 1 on stream 1,
     * PSIZE with method UV, BLENDWEIGHT 1, an element of stream 3; elements after END */
    static const tg_vertex_element ignored[] = {
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0),
        EL(0, 12, TG_DECLTYPE_FLOAT2, TG_DECLUSAGE_TEXCOORD, 8),
        EL(0, 20, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 1),
        EL(1, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_NORMAL, 1),
        EL(0, 32, TG_DECLTYPE_FLOAT16_4, TG_DECLUSAGE_TANGENT, 0),
        EL(0, 40, TG_DECLTYPE_FLOAT1, TG_DECLUSAGE_FOG, 0),
        {0, 0, TG_DECLTYPE_FLOAT2, TG_DECLMETHOD_LOOKUP, TG_DECLUSAGE_SAMPLE, 0},
        EL(0, 44, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_COLOR, 0),
        EL(1, 4, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, 1),
        {0, 0, TG_DECLTYPE_UNUSED, TG_DECLMETHOD_UV, TG_DECLUSAGE_PSIZE, 0},
        EL(0, 60, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_BLENDWEIGHT, 1),
        EL(3, 500, TG_DECLTYPE_SHORT2, TG_DECLUSAGE_BINORMAL, 0),
        END,
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0), /* past END: a duplicate */
        {0xFFFF, 0xFFFF, 0xFF, 0xFF, 0xFF, 0xFF},               /* past END: invalid */
    };
    want = want_base(16);
    assert_int_equal(decl_decode(ignored, COUNT_OF(ignored), 16, &f), TG_OK);
    expect_format(&f, &want, "ignored elements");

    /* count stops before END: the elements after it are not read */
    assert_int_equal(decl_decode(ignored, 1, 12, &f), TG_OK);
    want = want_base(12);
    expect_format(&f, &want, "count 1");

    /* described but not read: PSIZE, COLOR 0 and 1 with the FVF's types, any order;
     * indices as UBYTE4 without weights; one weight */
    static const tg_vertex_element colours[] = {
        EL(0, 24, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, 1),
        EL(0, 20, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, 0),
        EL(0, 16, TG_DECLTYPE_FLOAT1, TG_DECLUSAGE_PSIZE, 0),
        EL(0, 12, TG_DECLTYPE_UBYTE4, TG_DECLUSAGE_BLENDINDICES, 0),
        EL(0, 28, TG_DECLTYPE_FLOAT1, TG_DECLUSAGE_BLENDWEIGHT, 0),
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0), END};
    want = want_base(40);
    want.specular_offset = 24;
    want.diffuse_offset = 20;
    want.psize_offset = 16;
    want.indices = TG_VF_INDICES_UBYTE4;
    want.indices_offset = 12;
    want.weight_count = 1;
    want.weight_offset = 28;
    assert_int_equal(decl_decode(colours, COUNT_OF(colours), 40, &f), TG_OK);
    expect_format(&f, &want, "colours");

    /* TEXCOORD7 alone: 8 sets, the first 7 absent */
    static const tg_vertex_element tex7[] = {
        EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0),
        EL(0, 12, TG_DECLTYPE_FLOAT1, TG_DECLUSAGE_TEXCOORD, 7)};
    want = want_base(16);
    want.tex_count = 8;
    want.tex_offset[7] = 12;
    want.tex_components[7] = 1;
    assert_int_equal(decl_decode(tex7, COUNT_OF(tex7), 16, &f), TG_OK);
    expect_format(&f, &want, "TEXCOORD7");
}

typedef struct decl_error {
    const char *name;
    tg_vertex_element el[4]; /* ended by END or by the 4th */
    size_t stride;
    tg_status status;
    const char *reason; /* a part of the reason */
} decl_error;

#define POS0 EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0)

static const decl_error decl_errors[] = {
    {"empty", {END}, 32, TG_ERR_MISSING_STREAM, "no POSITION 0 element"},
    {"normal only",
     {EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_NORMAL, 0), END},
     32,
     TG_ERR_MISSING_STREAM,
     "no POSITION 0"},
    {"POSITION 1 only",
     {EL(0, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 1), END},
     32,
     TG_ERR_MISSING_STREAM,
     "no POSITION 0"},
    {"POSITIONT (XYZRHW)",
     {EL(0, 0, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_POSITIONT, 0), END},
     16,
     TG_ERR_MISSING_STREAM,
     "element 0 (POSITIONT 0): the vertices are already transformed"},
    {"POSITION and POSITIONT",
     {POS0, EL(0, 12, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_POSITIONT, 0), END},
     28,
     TG_ERR_MISSING_STREAM,
     "element 1 (POSITIONT 0)"},
    /* values outside D3D9's enumerations */
    {"stream 16", {POS0, EL(16, 0, 0, TG_DECLUSAGE_FOG, 0), END}, 12, TG_ERR_ENUM, "element 1: "
                                                                                   "stream 16"},
    {"type 18", {POS0, EL(0, 12, 18, TG_DECLUSAGE_TANGENT, 0), END}, 32, TG_ERR_ENUM, "type 18"},
    {"method 7",
     {POS0, {0, 12, 0, 7, TG_DECLUSAGE_FOG, 0}, END},
     32,
     TG_ERR_ENUM,
     "method 7 is not a D3DDECLMETHOD"},
    {"usage 14", {POS0, EL(0, 12, 0, 14, 0), END}, 32, TG_ERR_ENUM, "usage 14"},
    /* types texgen cannot read for an element */
    {"POSITION FLOAT4 (XYZW)",
     {EL(0, 0, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_POSITION, 0), END},
     16,
     TG_ERR_STATE,
     "element 0 (POSITION 0): type FLOAT4: texgen reads POSITION as FLOAT3"},
    {"POSITION SHORT4",
     {EL(0, 0, TG_DECLTYPE_SHORT4, TG_DECLUSAGE_POSITION, 0), END},
     16,
     TG_ERR_STATE,
     "type SHORT4"},
    {"POSITION FLOAT16_4",
     {EL(0, 0, TG_DECLTYPE_FLOAT16_4, TG_DECLUSAGE_POSITION, 0), END},
     16,
     TG_ERR_STATE,
     "type FLOAT16_4"},
    {"NORMAL DEC3N",
     {POS0, EL(0, 12, TG_DECLTYPE_DEC3N, TG_DECLUSAGE_NORMAL, 0), END},
     16,
     TG_ERR_STATE,
     "element 1 (NORMAL 0): type DEC3N: texgen reads NORMAL as FLOAT3"},
    {"NORMAL FLOAT2",
     {POS0, EL(0, 12, TG_DECLTYPE_FLOAT2, TG_DECLUSAGE_NORMAL, 0), END},
     24,
     TG_ERR_STATE,
     "type FLOAT2"},
    /* Windows' own conversion of XYZB2|LASTBETA_D3DCOLOR types the weight D3DCOLOR (Wine's
     * d3d9 test); texgen reads weights as floats */
    {"BLENDWEIGHT D3DCOLOR",
     {POS0, EL(0, 12, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_BLENDWEIGHT, 0), END},
     20,
     TG_ERR_STATE,
     "texgen reads BLENDWEIGHT as FLOAT1..FLOAT4"},
    /* and that of a plain XYZB5 makes the fifth beta BLENDINDICES FLOAT1 */
    {"BLENDINDICES FLOAT1",
     {POS0, EL(0, 12, TG_DECLTYPE_FLOAT1, TG_DECLUSAGE_BLENDINDICES, 0), END},
     16,
     TG_ERR_STATE,
     "texgen reads BLENDINDICES as UBYTE4 or D3DCOLOR"},
    {"BLENDINDICES UBYTE4N",
     {POS0, EL(0, 12, TG_DECLTYPE_UBYTE4N, TG_DECLUSAGE_BLENDINDICES, 0), END},
     16,
     TG_ERR_STATE,
     "type UBYTE4N"},
    {"TEXCOORD0 FLOAT16_2",
     {POS0, EL(0, 12, TG_DECLTYPE_FLOAT16_2, TG_DECLUSAGE_TEXCOORD, 0), END},
     16,
     TG_ERR_STATE,
     "element 1 (TEXCOORD 0): type FLOAT16_2: texgen reads TEXCOORD as FLOAT1..FLOAT4"},
    {"TEXCOORD3 SHORT2",
     {POS0, EL(0, 12, TG_DECLTYPE_SHORT2, TG_DECLUSAGE_TEXCOORD, 3), END},
     16,
     TG_ERR_STATE,
     "(TEXCOORD 3): type SHORT2"},
    {"TEXCOORD1 UNUSED",
     {POS0, EL(0, 12, TG_DECLTYPE_UNUSED, TG_DECLUSAGE_TEXCOORD, 1), END},
     16,
     TG_ERR_STATE,
     "type UNUSED"},
    /* methods other than DEFAULT */
    {"NORMAL CROSSUV",
     {POS0, {0, 12, TG_DECLTYPE_FLOAT3, TG_DECLMETHOD_CROSSUV, TG_DECLUSAGE_NORMAL, 0}, END},
     24,
     TG_ERR_STATE,
     "element 1 (NORMAL 0): method CROSSUV"},
    {"TEXCOORD0 UV",
     {POS0, {0, 0, TG_DECLTYPE_UNUSED, TG_DECLMETHOD_UV, TG_DECLUSAGE_TEXCOORD, 0}, END},
     12,
     TG_ERR_STATE,
     "method UV"},
    {"POSITION PARTIALU",
     {{0, 0, TG_DECLTYPE_FLOAT3, TG_DECLMETHOD_PARTIALU, TG_DECLUSAGE_POSITION, 0}, END},
     12,
     TG_ERR_STATE,
     "method PARTIALU"},
    /* streams other than 0 for an element texgen reads */
    {"NORMAL on stream 1",
     {POS0, EL(1, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_NORMAL, 0), END},
     12,
     TG_ERR_STATE,
     "element 1 (NORMAL 0): stream 1: texgen reads one interleaved stream"},
    {"POSITION on stream 2",
     {EL(2, 0, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0), END},
     12,
     TG_ERR_STATE,
     "stream 2"},
    /* duplicates */
    {"POSITION twice",
     {POS0, EL(0, 12, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0), END},
     24,
     TG_ERR_STATE,
     "element 1 (POSITION 0): given twice (element 0 is POSITION 0 too)"},
    {"TEXCOORD3 twice",
     {POS0, EL(0, 12, TG_DECLTYPE_FLOAT2, TG_DECLUSAGE_TEXCOORD, 3),
      EL(0, 20, TG_DECLTYPE_FLOAT1, TG_DECLUSAGE_TEXCOORD, 3), END},
     24,
     TG_ERR_STATE,
     "element 2 (TEXCOORD 3): given twice (element 1"},
    {"COLOR0 twice (described, not read)",
     {POS0, EL(0, 12, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, 0),
      EL(1, 0, TG_DECLTYPE_FLOAT4, TG_DECLUSAGE_COLOR, 0), END},
     16,
     TG_ERR_STATE,
     "(COLOR 0): given twice"},
    /* elements past the stride */
    {"TEXCOORD0 past the stride",
     {POS0, EL(0, 28, TG_DECLTYPE_FLOAT2, TG_DECLUSAGE_TEXCOORD, 0), END},
     32,
     TG_ERR_STRIDE,
     "element 1 (TEXCOORD 0): bytes 28..35 end past the stride 32"},
    {"stride 0", {POS0, END}, 0, TG_ERR_STRIDE, "bytes 0..11 end past the stride 0"},
    {"POSITION at 65535",
     {EL(0, 65535, TG_DECLTYPE_FLOAT3, TG_DECLUSAGE_POSITION, 0), END},
     65536,
     TG_ERR_STRIDE,
     "bytes 65535..65546"},
    {"diffuse past the stride (described elements too)",
     {POS0, EL(0, 30, TG_DECLTYPE_D3DCOLOR, TG_DECLUSAGE_COLOR, 0), END},
     32,
     TG_ERR_STRIDE,
     "(COLOR 0): bytes 30..33"},
};

static void test_decl_errors(void **state)
{
    (void)state;
    for (size_t i = 0; i < COUNT_OF(decl_errors); i++) {
        const decl_error *e = &decl_errors[i];
        size_t n = 0;
        while (n < 4 && e->el[n].stream != 0xFF)
            n++;
        /* as counted, and with the END element and beyond read too */
        for (int with_end = 0; with_end < 2; with_end++) {
            const size_t count = with_end ? 4 : n;
            tg_vertex_format out;
            const tg_status s = decl_decode(e->el, count, e->stride, &out);
            if (s != e->status)
                fail_msg("%s: %s, want %s", e->name, tg_status_str(s), tg_status_str(e->status));
            if (!canary_intact(&out, sizeof out))
                fail_msg("%s: the output was written", e->name);
            char why[300];
            assert_int_equal(tg_decl_check(e->el, count, e->stride, why, sizeof why), e->status);
            if (!strstr(why, e->reason))
                fail_msg("%s: reason '%s', want '...%s...'", e->name, why, e->reason);
            assert_int_equal(tg_decl_check(e->el, count, e->stride, NULL, 0), e->status);
        }
    }

    /* NULL pointers */
    static const tg_vertex_element one[] = {POS0};
    tg_vertex_format out;
    char why[100];
    assert_int_equal(tg_decl_decode(one, 1, 12, NULL), TG_ERR_NULL);
    assert_int_equal(decl_decode(NULL, 1, 12, &out), TG_ERR_NULL);
    assert_true(canary_intact(&out, sizeof out));
    assert_int_equal(tg_decl_check(NULL, 3, 12, why, sizeof why), TG_ERR_NULL);
    assert_string_equal(why, "the declaration is NULL (count 3)");
    /* NULL with count 0 is an empty declaration */
    assert_int_equal(decl_decode(NULL, 0, 12, &out), TG_ERR_MISSING_STREAM);
    assert_true(canary_intact(&out, sizeof out));
    /* a valid one through the same calls */
    assert_int_equal(decl_decode(one, 1, 12, &out), TG_OK);
    tg_vertex_format want = want_base(12);
    expect_format(&out, &want, "position only");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_constants),
        cmocka_unit_test(test_fvf_real_formats),
        cmocka_unit_test(test_fvf_every_texcoordsize),
        cmocka_unit_test(test_fvf_every_low_word),
        cmocka_unit_test(test_fvf_errors),
        cmocka_unit_test(test_fvf_dest),
        cmocka_unit_test(test_weights_of_format),
        cmocka_unit_test(test_decl_equals_fvf),
        cmocka_unit_test(test_decl_windows_conversions),
        cmocka_unit_test(test_decl_layouts),
        cmocka_unit_test(test_decl_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
