/* oracle_ld.c - the long-double build of the oracle (tests/oracle.c): the same code, every
 * internal computation in long double (x86-64: the x87 80-bit format, a 64-bit significand),
 * inputs and outputs as in oracle.h (double), each output rounded to double once. For the
 * precise tier (TG_TIER_PRECISE), whose own arithmetic is double: against this oracle its
 * error is the library's, not the oracle's. On a target where long double is double this is
 * just a second copy of the double oracle; tests/test_precise.c checks and reports which. */
#define ORACLE_LONG_DOUBLE 1
/* Here double constants and the vertex's doubles widen to long double on purpose; clang's
 * -Wdouble-promotion flags that too (gcc's only float -> double). Implicit float promotions are
 * still caught where the same code is compiled as the double oracle. */
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#endif
#define oracle_eval oracle_eval_ld
#define oracle_set_jitter oracle_set_jitter_ld
#include "oracle.c"
