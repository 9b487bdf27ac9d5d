/* testutil.c - helpers shared by the cmocka tests: seeded RNG, random matrices, error measures
 * and guard-page buffers. Nothing here uses the library's code. */
/* MAP_ANONYMOUS is not in POSIX 2008; glibc exposes it with _DEFAULT_SOURCE. */
#ifndef _DEFAULT_SOURCE
#define _DEFAULT_SOURCE
#endif
#include "testutil.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#if !defined(MAP_ANONYMOUS) && defined(MAP_ANON)
#define MAP_ANONYMOUS MAP_ANON
#endif

#define TU_DEFAULT_SEED UINT64_C(0x7E57C0DE2024)

uint64_t tu_seed(void)
{
    static atomic_int done;
    static uint64_t seed;
    if (atomic_load(&done))
        return seed;
    uint64_t s = TU_DEFAULT_SEED;
    const char *e = getenv("TEXGEN_SEED");
    if (e && *e) {
        char *end = NULL;
        if (e[0] == '0' && (e[1] == 'x' || e[1] == 'X'))
            s = strtoull(e + 2, &end, 16);
        else
            s = strtoull(e, &end, 10);
        if (!end || *end != '\0') {
            fprintf(stderr, "TEXGEN_SEED=\"%s\" is not a decimal or 0x hex number; using default\n",
                    e);
            s = TU_DEFAULT_SEED;
        }
    }
    seed = s;
    if (!atomic_exchange(&done, 1))
        fprintf(stderr, "seed: %llu (set TEXGEN_SEED to override)\n", (unsigned long long)s);
    return seed;
}

void tu_rng_init(tu_rng *r, uint64_t seed)
{
    r->s = seed;
    /* warm up so that nearby seeds diverge at once */
    (void)tu_next(r);
}

/* splitmix64 */
uint64_t tu_next(tu_rng *r)
{
    uint64_t z = (r->s += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

double tu_uniform(tu_rng *r, double lo, double hi)
{
    double u = (double)(tu_next(r) >> 11) * 0x1p-53; /* [0,1) */
    return lo + (hi - lo) * u;
}

void tu_unit_vector(tu_rng *r, double v[3])
{
    for (;;) {
        double x = tu_uniform(r, -1.0, 1.0);
        double y = tu_uniform(r, -1.0, 1.0);
        double z = tu_uniform(r, -1.0, 1.0);
        double l2 = x * x + y * y + z * z;
        if (l2 > 1e-4 && l2 <= 1.0) {
            double l = sqrt(l2);
            v[0] = x / l;
            v[1] = y / l;
            v[2] = z / l;
            return;
        }
    }
}

void tu_identity(float m[16])
{
    for (int i = 0; i < 16; i++)
        m[i] = (i % 5 == 0) ? 1.0f : 0.0f;
}

/* M = S * Rot (row vectors: scale in object space first, then rotate), translation in row 4. */
void tu_random_affine(tu_rng *r, float m[16], double smin, double smax, double t, int aniso)
{
    double a[3];
    tu_unit_vector(r, a);
    double ang = tu_uniform(r, -3.14159265358979323846, 3.14159265358979323846);
    double c = cos(ang), s = sin(ang), k = 1.0 - c;
    /* Rodrigues, as a row-vector matrix (p' = p * R): R[r][c] = column-vector matrix transposed */
    double rot[3][3] = {
        {c + a[0] * a[0] * k, a[0] * a[1] * k + a[2] * s, a[0] * a[2] * k - a[1] * s},
        {a[1] * a[0] * k - a[2] * s, c + a[1] * a[1] * k, a[1] * a[2] * k + a[0] * s},
        {a[2] * a[0] * k + a[1] * s, a[2] * a[1] * k - a[0] * s, c + a[2] * a[2] * k},
    };
    double sc[3];
    sc[0] = tu_uniform(r, smin, smax);
    sc[1] = aniso ? tu_uniform(r, smin, smax) : sc[0];
    sc[2] = aniso ? tu_uniform(r, smin, smax) : sc[0];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            m[4 * i + j] = (float)(sc[i] * rot[i][j]);
        m[4 * i + 3] = 0.0f;
    }
    for (int j = 0; j < 3; j++)
        m[12 + j] = (float)tu_uniform(r, -t, t);
    m[15] = 1.0f;
}

void tu_mat_mul(const float a[16], const float b[16], float c[16])
{
    float tmp[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double acc = 0.0;
            for (int k = 0; k < 4; k++)
                acc += (double)a[4 * i + k] * (double)b[4 * k + j];
            tmp[4 * i + j] = (float)acc;
        }
    memcpy(c, tmp, sizeof tmp);
}

double tu_abs_err(double got, double want)
{
    int gn = isnan(got), wn = isnan(want);
    if (gn && wn)
        return 0.0;
    if (gn || wn)
        return (double)INFINITY;
    if (got == want) /* also equal infinities */
        return 0.0;
    return fabs(got - want);
}

int tu_same_bits(float a, float b)
{
    uint32_t ua, ub;
    memcpy(&ua, &a, sizeof ua);
    memcpy(&ub, &b, sizeof ub);
    return ua == ub;
}

/* ---- guard pages ------------------------------------------------------------------------- */

/* A small registry of live guarded mappings (tu_guard_free gets only the user pointer). */
typedef struct tu_guard_rec {
    float *user;
    void *base;
    size_t len;
    struct tu_guard_rec *next;
} tu_guard_rec;

static tu_guard_rec *g_guards;
static atomic_flag g_guard_lock = ATOMIC_FLAG_INIT;

static void guard_lock(void)
{
    while (atomic_flag_test_and_set_explicit(&g_guard_lock, memory_order_acquire))
        ;
}

static void guard_unlock(void)
{
    atomic_flag_clear_explicit(&g_guard_lock, memory_order_release);
}

static size_t page_size(void)
{
    long p = sysconf(_SC_PAGESIZE);
    return p > 0 ? (size_t)p : 4096u;
}

static float *guard_alloc(size_t n, int at_end)
{
    size_t pg = page_size();
    if (n > (SIZE_MAX - 2 * pg) / sizeof(float))
        return NULL;
    size_t bytes = n * sizeof(float);
    size_t data = (bytes + pg - 1) / pg * pg;
    size_t len = data + pg;
    unsigned char *base =
        mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (base == MAP_FAILED)
        return NULL;
    unsigned char *guard, *user;
    if (at_end) {
        guard = base + data;
        user = guard - bytes;
    } else {
        guard = base;
        user = base + pg;
    }
    if (mprotect(guard, pg, PROT_NONE) != 0) {
        munmap(base, len);
        return NULL;
    }
    tu_guard_rec *rec = malloc(sizeof *rec);
    if (!rec) {
        munmap(base, len);
        return NULL;
    }
    rec->user = (float *)(void *)user;
    rec->base = base;
    rec->len = len;
    guard_lock();
    rec->next = g_guards;
    g_guards = rec;
    guard_unlock();
    return rec->user;
}

float *tu_guard_alloc_end(size_t n)
{
    return guard_alloc(n, 1);
}

float *tu_guard_alloc_start(size_t n)
{
    return guard_alloc(n, 0);
}

void tu_guard_free(float *p)
{
    if (!p)
        return;
    guard_lock();
    tu_guard_rec **pp = &g_guards;
    while (*pp && (*pp)->user != p)
        pp = &(*pp)->next;
    tu_guard_rec *rec = *pp;
    if (rec)
        *pp = rec->next;
    guard_unlock();
    if (!rec) {
        fprintf(stderr, "tu_guard_free: %p was not allocated by tu_guard_alloc_*\n", (void *)p);
        abort();
    }
    munmap(rec->base, rec->len);
    free(rec);
}

int tu_make_tmpdir(char *buf, size_t len, const char *tag)
{
    const char *base = getenv("TMPDIR");
    int n = snprintf(buf, len, "%s/tg_%s_XXXXXX", base && *base ? base : "/tmp", tag);
    if (n < 0 || (size_t)n >= len)
        return -1;
    return mkdtemp(buf) ? 0 : -1;
}

void tu_remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return;
    if (!S_ISDIR(st.st_mode)) {
        unlink(path);
        return;
    }
    DIR *d = opendir(path);
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", path, e->d_name);
        tu_remove_tree(p);
    }
    if (d)
        closedir(d);
    rmdir(path);
}
