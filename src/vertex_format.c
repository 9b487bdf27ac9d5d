/* vertex_format.c - D3D FVF codes and D3D9 vertex declarations decoded into the layout of one
 * interleaved vertex (tg_vertex_format; include/texgen.h, "Vertex formats").
 *
 * Facts used (Microsoft's D3D9 reference: D3DFVF, D3DFVF_TEXCOORDSIZEN, D3DDECLTYPE,
 * D3DDECLUSAGE, D3DDECLMETHOD, D3DVERTEXELEMENT9, "Mapping between a Direct3D Declaration and
 * FVF Codes"; the FVF-to-declaration conversion that Wine's d3d9 vertexdeclaration tests record
 * from Windows):
 *  - an FVF vertex holds its elements in a fixed order, packed: position, betas (XYZBn: n
 *    floats, the last of them the blend indices with a LASTBETA flag), normal, point size,
 *    diffuse, specular, texture coordinate sets 0..TEXCOUNT-1;
 *  - TEXCOORDSIZE: 2 bits per set at bit 16 + 2*set, 0 = 2 floats, 1 = 3, 2 = 4, 3 = 1;
 *  - FVF elements map onto declaration elements: XYZ = POSITION FLOAT3, XYZBn = BLENDWEIGHT
 *    FLOATn, the last beta with LASTBETA_UBYTE4 / _D3DCOLOR = BLENDINDICES UBYTE4 / D3DCOLOR,
 *    NORMAL = NORMAL FLOAT3, PSIZE = PSIZE FLOAT1, DIFFUSE / SPECULAR = COLOR 0 / 1 D3DCOLOR,
 *    set k = TEXCOORD k FLOATm. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "internal.h"

_Static_assert(sizeof(tg_vertex_element) == 8, "tg_vertex_element has D3DVERTEXELEMENT9's size");
_Static_assert(sizeof(tg_vertex_format) == 16 * sizeof(size_t) + 12 * sizeof(uint32_t),
               "tg_vertex_format has no padding (memcmp compares two formats)");

/* A format with every element absent. */
static void vf_empty(tg_vertex_format *f)
{
    memset(f, 0, sizeof *f);
    f->position_offset = TG_VF_ABSENT;
    f->weight_offset = TG_VF_ABSENT;
    f->indices_offset = TG_VF_ABSENT;
    f->normal_offset = TG_VF_ABSENT;
    f->psize_offset = TG_VF_ABSENT;
    f->diffuse_offset = TG_VF_ABSENT;
    f->specular_offset = TG_VF_ABSENT;
    for (int k = 0; k < TG_VF_MAX_TEX; k++)
        f->tex_offset[k] = TG_VF_ABSENT;
}

/* ---- FVF codes ---------------------------------------------------------------------------- */

/* The name of a valid position field (fvf & TG_FVF_POSITION_MASK). */
static const char *fvf_position_name(uint32_t pos)
{
    static const char *const names[8] = {"no position", "XYZ",   "XYZRHW", "XYZB1",
                                         "XYZB2",       "XYZB3", "XYZB4",  "XYZB5"};
    return pos == TG_FVF_XYZW ? "XYZW" : names[(pos >> 1) & 7];
}

/* tg_fvf_decode's and tg_fvf_check's code: decodes fvf into *f, or returns the error with its
 * reason in why. */
static tg_status fvf_decode(uint32_t fvf, int dest, tg_vertex_format *f, char *why, size_t len)
{
    if (why && len)
        why[0] = '\0';

    /* Every bit but D3DFVF_RESERVED0 (0x1) and the bit of D3DFVF_RESERVED2 (0x6000) that
     * D3DFVF_XYZW does not use (0x2000) has a meaning; bits 16..31 are the TEXCOORDSIZE
     * fields. */
    const uint32_t known = TG_FVF_POSITION_MASK | TG_FVF_NORMAL | TG_FVF_PSIZE | TG_FVF_DIFFUSE |
                           TG_FVF_SPECULAR | TG_FVF_TEXCOUNT_MASK | TG_FVF_LASTBETA_UBYTE4 |
                           TG_FVF_LASTBETA_D3DCOLOR | 0xFFFF0000u;
    if (fvf & ~known)
        return tg_reject(
            TG_ERR_ENUM, why, len,
            "fvf 0x%08x: reserved bits 0x%x (D3DFVF_RESERVED0 is 0x1, D3DFVF_RESERVED2 "
            "0x6000 less XYZW's 0x4000)",
            (unsigned)fvf, (unsigned)(fvf & ~known));
    const uint32_t pos = fvf & TG_FVF_POSITION_MASK;
    if ((pos & 0x4000u) && pos != TG_FVF_XYZW)
        return tg_reject(TG_ERR_ENUM, why, len,
                         "fvf 0x%08x: position bits 0x%x are no D3DFVF position (the bit 0x4000 is "
                         "only in XYZW, 0x4002)",
                         (unsigned)fvf, (unsigned)pos);
    const uint32_t ntex = (fvf & TG_FVF_TEXCOUNT_MASK) >> TG_FVF_TEXCOUNT_SHIFT;
    if (ntex > TG_VF_MAX_TEX)
        return tg_reject(TG_ERR_COMPONENTS, why, len,
                         "fvf 0x%08x: TEXCOUNT %u: at most 8 texture coordinate sets (TEX0..TEX8)",
                         (unsigned)fvf, (unsigned)ntex);
    const uint32_t lastbeta = fvf & (TG_FVF_LASTBETA_UBYTE4 | TG_FVF_LASTBETA_D3DCOLOR);
    if (lastbeta == (TG_FVF_LASTBETA_UBYTE4 | TG_FVF_LASTBETA_D3DCOLOR))
        return tg_reject(
            TG_ERR_STATE, why, len,
            "fvf 0x%08x: LASTBETA_UBYTE4 and LASTBETA_D3DCOLOR together (the last beta "
            "has one type)",
            (unsigned)fvf);
    const uint32_t betas =
        pos >= TG_FVF_XYZB1 && pos <= TG_FVF_XYZB5 ? (pos - TG_FVF_XYZB1) / 2 + 1 : 0;
    if (lastbeta && betas == 0)
        return tg_reject(
            TG_ERR_STATE, why, len,
            "fvf 0x%08x: %s needs a position with betas (XYZB1..XYZB5), got %s", (unsigned)fvf,
            lastbeta == TG_FVF_LASTBETA_UBYTE4 ? "LASTBETA_UBYTE4" : "LASTBETA_D3DCOLOR",
            fvf_position_name(pos));
    if (pos == 0)
        return tg_reject(TG_ERR_MISSING_STREAM, why, len,
                         "fvf 0x%08x: no position (XYZ or XYZB1..XYZB5)", (unsigned)fvf);
    if (pos == TG_FVF_XYZRHW && !dest)
        return tg_reject(
            TG_ERR_MISSING_STREAM, why, len,
            "fvf 0x%08x: XYZRHW vertices are already transformed (screen space); texgen "
            "transforms object-space positions (XYZ, XYZB1..XYZB5)",
            (unsigned)fvf);
    if (pos == TG_FVF_XYZW)
        return tg_reject(TG_ERR_STATE, why, len,
                         "fvf 0x%08x: XYZW is a clip-space position for programmable vertex "
                         "processing only; texgen transforms object-space positions (XYZ, "
                         "XYZB1..XYZB5)",
                         (unsigned)fvf);

    tg_vertex_format v;
    vf_empty(&v);
    size_t at = 0;
    v.position = pos == TG_FVF_XYZRHW ? TG_VF_POSITION_XYZRHW : TG_VF_POSITION_XYZ;
    v.position_offset = at;
    at += pos == TG_FVF_XYZRHW ? 16 : 12;
    v.weight_count = lastbeta ? betas - 1 : betas;
    if (v.weight_count) {
        v.weight_offset = at;
        at += 4 * (size_t)v.weight_count;
    }
    if (lastbeta) {
        v.indices =
            lastbeta == TG_FVF_LASTBETA_UBYTE4 ? TG_VF_INDICES_UBYTE4 : TG_VF_INDICES_D3DCOLOR;
        v.indices_offset = at;
        at += 4;
    }
    if (fvf & TG_FVF_NORMAL) {
        v.normal_offset = at;
        at += 12;
    }
    if (fvf & TG_FVF_PSIZE) {
        v.psize_offset = at;
        at += 4;
    }
    if (fvf & TG_FVF_DIFFUSE) {
        v.diffuse_offset = at;
        at += 4;
    }
    if (fvf & TG_FVF_SPECULAR) {
        v.specular_offset = at;
        at += 4;
    }
    /* D3DFVF_TEXTUREFORMAT1..4 are 3, 0, 1, 2: the floats of a set by its 2-bit field. */
    static const uint32_t floats_of_field[4] = {2, 3, 4, 1};
    v.tex_count = ntex;
    for (uint32_t k = 0; k < ntex; k++) {
        v.tex_offset[k] = at;
        v.tex_components[k] = floats_of_field[(fvf >> (16 + 2 * k)) & 3u];
        at += 4 * (size_t)v.tex_components[k];
    }
    v.stride = at;
    if (f)
        memcpy(f, &v, sizeof v);
    return TG_OK;
}

tg_status tg_fvf_decode(uint32_t fvf, tg_vertex_format *out)
{
    if (!out)
        return TG_ERR_NULL;
    return fvf_decode(fvf, 0, out, NULL, 0);
}

tg_status tg_fvf_check(uint32_t fvf, char *why, size_t len)
{
    return fvf_decode(fvf, 0, NULL, why, len);
}

tg_status tg_fvf_decode_dest(uint32_t fvf, tg_vertex_format *out)
{
    if (!out)
        return TG_ERR_NULL;
    return fvf_decode(fvf, 1, out, NULL, 0);
}

tg_status tg_fvf_check_dest(uint32_t fvf, char *why, size_t len)
{
    return fvf_decode(fvf, 1, NULL, why, len);
}

/* ---- vertex declarations ------------------------------------------------------------------ */

static const char *const decltype_names[] = {
    "FLOAT1",   "FLOAT2", "FLOAT3",  "FLOAT4",    "D3DCOLOR",  "UBYTE4",
    "SHORT2",   "SHORT4", "UBYTE4N", "SHORT2N",   "SHORT4N",   "USHORT2N",
    "USHORT4N", "UDEC3",  "DEC3N",   "FLOAT16_2", "FLOAT16_4", "UNUSED",
};
static const char *const declmethod_names[] = {
    "DEFAULT", "PARTIALU", "PARTIALV", "CROSSUV", "UV", "LOOKUP", "LOOKUPPRESAMPLED",
};
static const char *const declusage_names[] = {
    "POSITION", "BLENDWEIGHT", "BLENDINDICES", "NORMAL", "PSIZE", "TEXCOORD", "TANGENT",
    "BINORMAL", "TESSFACTOR",  "POSITIONT",    "COLOR",  "FOG",   "DEPTH",    "SAMPLE",
};
#define COUNT_OF(a) (sizeof(a) / sizeof((a)[0]))

/* The elements a tg_vertex_format describes, one slot each. */
enum {
    ROLE_POSITION,
    ROLE_WEIGHTS,
    ROLE_INDICES,
    ROLE_NORMAL,
    ROLE_PSIZE,    /* described, not read by texgen */
    ROLE_DIFFUSE,  /* described, not read by texgen */
    ROLE_SPECULAR, /* described, not read by texgen */
    ROLE_TEX0,     /* ROLE_TEX0 + k: TEXCOORD k */
    ROLE_COUNT = ROLE_TEX0 + TG_VF_MAX_TEX,
};

/* The slot of an element by its usage and usage index, or -1 for one not described. */
static int decl_role(const tg_vertex_element *e)
{
    switch (e->usage) {
    case TG_DECLUSAGE_POSITION:
        return e->usage_index == 0 ? ROLE_POSITION : -1;
    case TG_DECLUSAGE_BLENDWEIGHT:
        return e->usage_index == 0 ? ROLE_WEIGHTS : -1;
    case TG_DECLUSAGE_BLENDINDICES:
        return e->usage_index == 0 ? ROLE_INDICES : -1;
    case TG_DECLUSAGE_NORMAL:
        return e->usage_index == 0 ? ROLE_NORMAL : -1;
    case TG_DECLUSAGE_PSIZE:
        return e->usage_index == 0 ? ROLE_PSIZE : -1;
    case TG_DECLUSAGE_COLOR:
        return e->usage_index == 0 ? ROLE_DIFFUSE : e->usage_index == 1 ? ROLE_SPECULAR : -1;
    case TG_DECLUSAGE_TEXCOORD:
        return e->usage_index < TG_VF_MAX_TEX ? ROLE_TEX0 + e->usage_index : -1;
    }
    return -1;
}

/* What texgen reads a role as (for the reasons). */
static const char *decl_role_types(int role)
{
    switch (role) {
    case ROLE_POSITION:
    case ROLE_NORMAL:
        return "FLOAT3";
    case ROLE_INDICES:
        return "UBYTE4 or D3DCOLOR";
    default:
        return "FLOAT1..FLOAT4";
    }
}

/* The bytes an element of a role takes if texgen can read it with its type (and, for the
 * vertex, its float count or index kind in *n), else 0. */
static size_t decl_element_size(int role, uint32_t type, uint32_t *n)
{
    switch (role) {
    case ROLE_POSITION:
    case ROLE_NORMAL:
        return type == TG_DECLTYPE_FLOAT3 ? 12 : 0;
    case ROLE_INDICES:
        if (type == TG_DECLTYPE_UBYTE4)
            *n = TG_VF_INDICES_UBYTE4;
        else if (type == TG_DECLTYPE_D3DCOLOR)
            *n = TG_VF_INDICES_D3DCOLOR;
        else
            return 0;
        return 4;
    case ROLE_PSIZE:
        return type == TG_DECLTYPE_FLOAT1 ? 4 : 0;
    case ROLE_DIFFUSE:
    case ROLE_SPECULAR:
        return type == TG_DECLTYPE_D3DCOLOR ? 4 : 0;
    default: /* weights, texture coordinates */
        if (type > TG_DECLTYPE_FLOAT4)
            return 0;
        *n = type + 1;
        return 4 * (size_t)*n;
    }
}

/* tg_decl_decode's and tg_decl_check's code. */
static tg_status decl_decode(const tg_vertex_element *elems, size_t count, size_t stride,
                             tg_vertex_format *f, char *why, size_t len)
{
    if (why && len)
        why[0] = '\0';
    if (!elems && count)
        return tg_reject(TG_ERR_NULL, why, len, "the declaration is NULL (count %zu)", count);

    tg_vertex_format v;
    vf_empty(&v);
    size_t seen[ROLE_COUNT] = {0}; /* 1 + the index of the element that gave the slot */
    for (size_t i = 0; i < count; i++) {
        const tg_vertex_element *e = &elems[i];
        if (e->stream == TG_DECL_END_STREAM)
            break;
        if (e->stream > 15)
            return tg_reject(TG_ERR_ENUM, why, len,
                             "element %zu: stream %u: D3D9 has streams 0..15 (0xFF ends the "
                             "declaration)",
                             i, (unsigned)e->stream);
        if (e->type >= COUNT_OF(decltype_names))
            return tg_reject(TG_ERR_ENUM, why, len,
                             "element %zu: type %u is not a D3DDECLTYPE (FLOAT1 0 .. UNUSED 17)", i,
                             (unsigned)e->type);
        if (e->method >= COUNT_OF(declmethod_names))
            return tg_reject(TG_ERR_ENUM, why, len,
                             "element %zu: method %u is not a D3DDECLMETHOD (DEFAULT 0 .. "
                             "LOOKUPPRESAMPLED 6)",
                             i, (unsigned)e->method);
        if (e->usage >= COUNT_OF(declusage_names))
            return tg_reject(
                TG_ERR_ENUM, why, len,
                "element %zu: usage %u is not a D3DDECLUSAGE (POSITION 0 .. SAMPLE 13)", i,
                (unsigned)e->usage);
        const char *uname = declusage_names[e->usage];
        const unsigned uidx = e->usage_index;
        if (e->usage == TG_DECLUSAGE_POSITIONT)
            return tg_reject(TG_ERR_MISSING_STREAM, why, len,
                             "element %zu (POSITIONT %u): the vertices are already transformed "
                             "(screen space); texgen transforms object-space positions (POSITION "
                             "FLOAT3)",
                             i, uidx);
        const int role = decl_role(e);
        if (role < 0)
            continue; /* not an element texgen reads or describes */
        if (seen[role])
            return tg_reject(TG_ERR_STATE, why, len,
                             "element %zu (%s %u): given twice (element %zu is %s %u too)", i,
                             uname, uidx, seen[role] - 1, uname, uidx);
        seen[role] = i + 1;
        const int read = role != ROLE_PSIZE && role != ROLE_DIFFUSE && role != ROLE_SPECULAR;
        if (e->stream != 0) {
            if (!read)
                continue; /* not in the stream-0 vertex: absent from it */
            return tg_reject(TG_ERR_STATE, why, len,
                             "element %zu (%s %u): stream %u: texgen reads one interleaved stream, "
                             "stream 0",
                             i, uname, uidx, (unsigned)e->stream);
        }
        if (e->method != TG_DECLMETHOD_DEFAULT) {
            if (!read)
                continue;
            return tg_reject(TG_ERR_STATE, why, len,
                             "element %zu (%s %u): method %s: texgen reads stored data (method "
                             "DEFAULT); the others are the tessellator's",
                             i, uname, uidx, declmethod_names[e->method]);
        }
        uint32_t n = 0;
        const size_t size = decl_element_size(role, e->type, &n);
        if (size == 0) {
            if (!read)
                continue; /* not the FVF's type: not described */
            return tg_reject(TG_ERR_STATE, why, len,
                             "element %zu (%s %u): type %s: texgen reads %s as %s", i, uname, uidx,
                             decltype_names[e->type], uname, decl_role_types(role));
        }
        if ((size_t)e->offset > stride || size > stride - e->offset)
            return tg_reject(TG_ERR_STRIDE, why, len,
                             "element %zu (%s %u): bytes %u..%zu end past the stride %zu", i, uname,
                             uidx, (unsigned)e->offset, (size_t)e->offset + size - 1, stride);
        const size_t off = e->offset;
        switch (role) {
        case ROLE_POSITION:
            v.position = TG_VF_POSITION_XYZ;
            v.position_offset = off;
            break;
        case ROLE_WEIGHTS:
            v.weight_count = n;
            v.weight_offset = off;
            break;
        case ROLE_INDICES:
            v.indices = n;
            v.indices_offset = off;
            break;
        case ROLE_NORMAL:
            v.normal_offset = off;
            break;
        case ROLE_PSIZE:
            v.psize_offset = off;
            break;
        case ROLE_DIFFUSE:
            v.diffuse_offset = off;
            break;
        case ROLE_SPECULAR:
            v.specular_offset = off;
            break;
        default: {
            const uint32_t k = (uint32_t)(role - ROLE_TEX0);
            v.tex_offset[k] = off;
            v.tex_components[k] = n;
            if (k + 1 > v.tex_count)
                v.tex_count = k + 1;
        }
        }
    }
    if (!seen[ROLE_POSITION])
        return tg_reject(
            TG_ERR_MISSING_STREAM, why, len,
            "no POSITION 0 element (FLOAT3): texgen transforms object-space positions");
    v.stride = stride;
    if (f)
        memcpy(f, &v, sizeof v);
    return TG_OK;
}

tg_status tg_decl_decode(const tg_vertex_element *elems, size_t count, size_t stride,
                         tg_vertex_format *out)
{
    if (!out)
        return TG_ERR_NULL;
    return decl_decode(elems, count, stride, out, NULL, 0);
}

tg_status tg_decl_check(const tg_vertex_element *elems, size_t count, size_t stride, char *why,
                        size_t len)
{
    return decl_decode(elems, count, stride, NULL, why, len);
}

/* ---- streams of a vertex buffer described by a format ---- */

static tg_aos_stream vf_stream(const void *base, size_t offset, size_t stride)
{
    tg_aos_stream s = {NULL, 0, 0};
    if (offset != TG_VF_ABSENT)
        s.base = base, s.offset = offset, s.stride = stride;
    return s;
}

tg_status tg_aos_in_from_format(const tg_vertex_format *vf, const void *base, tg_aos_in *in)
{
    if (!vf || !base || !in)
        return TG_ERR_NULL;
    if (vf->tex_count > TG_VF_MAX_TEX || vf->weight_count > 5)
        return TG_ERR_COMPONENTS;
    if (vf->position != TG_VF_POSITION_XYZ) /* XYZRHW: a destination layout, no input */
        return TG_ERR_MISSING_STREAM;
    tg_aos_in r;
    memset(&r, 0, sizeof r);
    r.position = vf_stream(base, vf->position_offset, vf->stride);
    r.normal = vf_stream(base, vf->normal_offset, vf->stride);
    r.weights = vf_stream(base, vf->weight_offset, vf->stride);
    r.weight_count = vf->weight_count;
    r.blend_indices = vf_stream(base, vf->indices_offset, vf->stride);
    r.blend_indices_type = vf->indices;
    for (uint32_t k = 0; k < vf->tex_count; k++) {
        if (vf->tex_offset[k] == TG_VF_ABSENT)
            continue;
        if (vf->tex_components[k] < 1 || vf->tex_components[k] > 4)
            return TG_ERR_COMPONENTS;
        r.texcoord[k] = vf_stream(base, vf->tex_offset[k], vf->stride);
        r.texcoord_size[k] = vf->tex_components[k];
    }
    *in = r;
    return TG_OK;
}

tg_status tg_aos_out_from_format(const tg_vertex_format *vf, void *base, uint32_t flags,
                                 tg_aos_out out[TG_MAX_STAGES], uint32_t *count)
{
    if (!vf || !base || !out || !count)
        return TG_ERR_NULL;
    if (vf->tex_count > TG_VF_MAX_TEX)
        return TG_ERR_COMPONENTS;
    tg_aos_out r[TG_MAX_STAGES];
    memset(r, 0, sizeof r);
    for (uint32_t k = 0; k < vf->tex_count; k++) {
        if (vf->tex_offset[k] == TG_VF_ABSENT) /* a declaration that skips a set */
            return TG_ERR_MISSING_STREAM;
        if (vf->tex_components[k] < 1 || vf->tex_components[k] > 4)
            return TG_ERR_COMPONENTS;
        r[k].base = base;
        r[k].offset = vf->tex_offset[k];
        r[k].stride = vf->stride;
        r[k].count = vf->tex_components[k];
        r[k].flags = flags;
    }
    memcpy(out, r, vf->tex_count * sizeof r[0]);
    *count = vf->tex_count;
    return TG_OK;
}
