/*
 * texgen_tools.h - texgen's interface for tools, tests and benchmarks.
 *
 * texgen.h holds what an application calls; this header adds what looks inside a plan or
 * pins it down: a plan forced onto one ISA, per-stage profiling, the general (unoptimized)
 * plan that the minimal one is tested against, and the plan's description and explanation.
 * Installed beside texgen.h; the same library.
 */
#ifndef TEXGEN_TOOLS_H
#define TEXGEN_TOOLS_H

#include "texgen.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The same state as one general pipeline: every stage of the fixed-function pipeline computed,
 * nothing omitted and nothing fused (position and normal transforms, eye and reflection
 * vectors whatever the mode reads, the texture matrix even where it is the identity). The
 * reference that tg_plan_create's minimal plan is tested against: the same bits in the exact
 * tier, except where tg_plan_create skips an identity texture matrix (GL, and D3D with COUNT4)
 * and the multiply by it would change a value: a -0 component becomes +0 (-0*1 + 0), and an
 * infinite one makes the others NaN (inf*0). The minimal plan keeps such values as they are,
 * which is what an identity matrix means (and what Mesa, which skips it too, gives). Slower,
 * and it needs the position and normal streams for every mode. */
TG_API tg_status tg_plan_create_general(const tg_state *st, tg_plan **plan);

/* A short human-readable list of the plan's stages, e.g. "transform-normal normalize reflect
 * spheremap-lh store"; with several stages the shared ones first, then each stage's own:
 * "shared: transform-normal normalize | stage 0: camera-normal store | stage 1: ...". Static
 * storage owned by the plan. */
TG_API const char *tg_plan_describe(const tg_plan *plan);
/* Why the plan looks as it does: one line per fixed-function stage the plan omits or replaces,
 * "name: reason" (e.g. "eye-vector: non-local viewer: the eye vector is the constant (0,0,1)"),
 * and the fused kernel if one runs. "" for a general plan. Static storage owned by the plan. */
TG_API const char *tg_plan_explain(const tg_plan *plan);

/* Make a plan run on exactly `isa`, whatever the cap (for tests and benchmarks). Refused with
 * TG_ERR_UNSUPPORTED, the plan unchanged, where the CPU lacks it; TG_ERR_ENUM for unknown
 * values. Call it before the plan is shared between threads. */
TG_API tg_status tg_plan_set_isa(tg_plan *plan, tg_isa isa);
/* The ISA a plan runs on now (its forced ISA, else tg_isa_active()). */
TG_API tg_isa tg_plan_isa(const tg_plan *plan);
/* Profiling. tg_run_soa_profile computes what tg_run_soa computes (same validation, same
 * results), but always through the stage-by-stage block path (never a fused kernel) and adds
 * the time spent in each step, in nanoseconds, to stage_ns[0 .. tg_plan_stage_count - 1]:
 * step 0 loads the inputs into the block, the last stores the outputs, the others are the
 * plan's stages in order (tg_plan_stage_name). For finding where time goes; the clock reads
 * cost about 20 ns per step and block of 128 vertices. A plan of several stages is not
 * profiled: TG_ERR_UNSUPPORTED. */
TG_API size_t tg_plan_stage_count(const tg_plan *plan);
TG_API const char *tg_plan_stage_name(const tg_plan *plan, size_t i);
TG_API tg_status tg_run_soa_profile(const tg_plan *plan, const tg_soa_in *in,
                                    const tg_soa_out *out, size_t n, double *stage_ns);

/* The plan's tier (from tg_state.tier). */
TG_API tg_tier tg_plan_tier(const tg_plan *plan);

#ifdef __cplusplus
}
#endif

#endif /* TEXGEN_TOOLS_H */
