/* stages_isa.c - one ISA's stages and fused kernels, three float tiers, from stages_body.h, and
 * the precise tier's kernel from ../precise_body.h (the same body as every other ISA's, over
 * this vector layer's doubles).
 * Compiled once per ISA (meson.build), each time in its own static library with its own ISA
 * flags and -DTG_VEC_HEADER naming that ISA's vector layer; no ISA flag reaches shared code.
 * Defines tg_kernels_<isa>[4], indexed by tier. */
#include <float.h>
#include <string.h>

#include "internal.h"
#include TG_VEC_HEADER

#define TG_TIER 0
#include "stages_body.h"
#undef TG_TIER
#define TG_TIER 1
#include "stages_body.h"
#undef TG_TIER
#define TG_TIER 2
#include "stages_body.h"
#undef TG_TIER
#include "precise_body.h"

const tg_kernels TG_CAT(tg_kernels, TG_ISA_SUFFIX)[4] = {
#define TG_TIER 0
    TG_KERNELS_INIT,
#undef TG_TIER
#define TG_TIER 1
    TG_KERNELS_INIT,
#undef TG_TIER
#define TG_TIER 2
    TG_KERNELS_INIT,
#undef TG_TIER
#define TG_TIER 0
    {TG_KERNELS_STAGES, .whole = TG_CAT(TG_CAT(tg_precise, TG_ISA_SUFFIX), precise),
     .fused = {[TG_FUSED_PIPE] = TG_CAT(TG_CAT(tg_precise_soa, TG_ISA_SUFFIX), precise)}},
#undef TG_TIER
};
