/* stages_avx512.c - texgen's avx512 stages and fused kernels, three tiers, from stages_body.h.
 * Compiled in its own static library with its own ISA flags (never reaching shared code). */
#include <string.h>

#include "internal.h"
#include "vec_avx512.h"

#define TG_TIER 0
#include "stages_body.h"
#undef TG_TIER
#define TG_TIER 1
#include "stages_body.h"
#undef TG_TIER
#define TG_TIER 2
#include "stages_body.h"
#undef TG_TIER

const tg_kernels tg_kernels_avx512[3] = {
#define TG_TIER 0
    TG_KERNELS_INIT,
#undef TG_TIER
#define TG_TIER 1
    TG_KERNELS_INIT,
#undef TG_TIER
#define TG_TIER 2
    TG_KERNELS_INIT,
#undef TG_TIER
};
