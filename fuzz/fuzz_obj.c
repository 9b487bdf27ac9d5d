/* fuzz_obj.c - libFuzzer target: the Wavefront OBJ loader (sc_mesh_load_obj, src/scene/obj.cc,
 * tinyobjloader inside).
 *
 * Properties: no crash, sanitizer report or escaping C++ exception; a rejected file leaves the
 * mesh all zeros and a message starting with the path; an accepted mesh honours mesh.h: at least
 * one triangle, at most SC_MESH_MAX_VERTS vertices, every index below nverts, finite positions,
 * finite unit-length normals (|len - 1| <= 1e-5), no blend weights. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "mesh.h"

int fuzz_obj_one(const uint8_t *data, size_t size)
{
    if (size > 256 * 1024)
        return 0;
    const char *path = fuzz_file_path(1, data, size);
    if (!path)
        return 0;

    sc_mesh m;
    char err[1024];
    memset(&m, 0x5a, sizeof m);
    memset(err, 0x5a, sizeof err);
    if (sc_mesh_load_obj(&m, path, err, sizeof err) != 0) {
        sc_mesh zero;
        memset(&zero, 0, sizeof zero);
        FUZZ_CHECK(memchr(err, '\0', sizeof err) != NULL, "error message not terminated");
        FUZZ_CHECK(strncmp(err, path, strlen(path)) == 0 && err[strlen(path)] == ':',
                   "error message does not start with 'path:': %s", err);
        FUZZ_CHECK(memcmp(&m, &zero, sizeof m) == 0, "rejected mesh not zeroed: %s", err);
        return 0;
    }
    FUZZ_CHECK(m.ntris >= 1 && m.nverts >= 1 && m.nverts <= SC_MESH_MAX_VERTS, "counts %u %u",
               m.nverts, m.ntris);
    FUZZ_CHECK(m.nweights == 0, "nweights %u", m.nweights);
    for (uint64_t i = 0; i < 3ull * m.ntris; i++)
        FUZZ_CHECK(m.idx[i] < m.nverts, "index %u of %u", m.idx[i], m.nverts);
    for (uint32_t v = 0; v < m.nverts; v++) {
        FUZZ_CHECK(isfinite(m.x[v]) && isfinite(m.y[v]) && isfinite(m.z[v]),
                   "vertex %u position not finite", v);
        double nx = (double)m.nx[v], ny = (double)m.ny[v], nz = (double)m.nz[v];
        double l = sqrt(nx * nx + ny * ny + nz * nz);
        FUZZ_CHECK(fabs(l - 1.0) <= 1e-5, "vertex %u normal (%g %g %g) length %g", v,
                   (double)m.nx[v], (double)m.ny[v], (double)m.nz[v], l);
    }
    sc_mesh_free(&m);
    return 0;
}

FUZZ_ENTRY(fuzz_obj_one)
