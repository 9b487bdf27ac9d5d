/* precise_scalar.c - the precise tier's scalar kernel: precise_body.h over one double lane
 * (vec_scalar_d.h), in portable C. Compiled without auto-vectorization (meson.build), so that
 * the scalar ISA is the scalar code it says; the SIMD ISAs compile the same body over their
 * own doubles (src/x86/stages_isa.c) and give the same bits. */
#include <float.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "internal.h"
#include "vec_scalar_d.h"

#define TG_PRECISE_STORAGE /* external: ref.c's table */
#include "precise_body.h"
