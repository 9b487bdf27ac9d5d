/* fuzz_scene.c - libFuzzer target: the scene parser (sc_scene_load, src/scene/scenefile.c) and,
 * for a scene it accepts, the planner (sc_plan_scene) at the first and the last frame.
 *
 * Properties: no crash or sanitizer report; a rejected file leaves *out all zeros and a message
 * "path:line: reason" starting with the path; an accepted scene has at least one object, counts
 * within the SC_MAX_* limits and can be planned (every object's state is one tg_plan_create
 * accepts: the loader's checks must be at least as strict as the library's). */
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "scene.h"
#include "scenefile.h"

static int all_zero(const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        if (b[i])
            return 0;
    return 1;
}

/* A rejected scene's message starts with "PATH:LINE: " (LINE 0 for the file as a whole), or,
 * for an error inside a file the scene @includes, with that file's name as written and its own
 * line ("cam.cfg:3: "). */
static int located(const char *err, const char *path)
{
    size_t pl = strlen(path);
    const char *p = strncmp(err, path, pl) == 0 && err[pl] == ':' ? err + pl : strchr(err, ':');
    if (!p || p == err || *p != ':' || !(p[1] >= '0' && p[1] <= '9'))
        return 0;
    p++;
    while (*p >= '0' && *p <= '9')
        p++;
    return p[0] == ':' && p[1] == ' ';
}

int fuzz_scene_one(const uint8_t *data, size_t size)
{
    if (size > 256 * 1024)
        return 0;
    const char *path = fuzz_file_path(0, data, size);
    if (!path)
        return 0;

    sc_scene *s = calloc(1, sizeof *s); /* about 3 KiB; on the heap so ASan sees overruns */
    char err[1024];
    if (!s)
        return 0;
    memset(err, 0x5a, sizeof err);
    if (sc_scene_load(path, s, err, sizeof err) != 0) {
        FUZZ_CHECK(memchr(err, '\0', sizeof err) != NULL, "error message not terminated");
        FUZZ_CHECK(located(err, path), "error message does not start with 'FILE:LINE:': %s",
                   err);
        FUZZ_CHECK(all_zero(s, sizeof *s), "rejected scene not zeroed: %s", err);
        free(s);
        return 0;
    }
    FUZZ_CHECK(s->nobjects >= 1 && s->nobjects <= SC_MAX_OBJECTS, "nobjects %u", s->nobjects);
    FUZZ_CHECK(s->nmeshes <= SC_MAX_MESHES && s->npictures <= SC_MAX_PICTURES, "counts %u %u",
               s->nmeshes, s->npictures);
    FUZZ_CHECK(s->camera.frames >= 1, "frames %u", s->camera.frames);

    sc_objplan *plans = calloc(s->nobjects, sizeof *plans);
    if (plans) {
        uint32_t frames[2] = {0, s->camera.frames - 1};
        for (int k = 0; k < 2; k++) {
            char perr[1024];
            perr[0] = '\0';
            int rc = sc_plan_scene(s, frames[k], plans, perr, sizeof perr);
            FUZZ_CHECK(rc == 0, "a scene the loader accepts cannot be planned at frame %u: %s",
                       frames[k], perr);
        }
        free(plans);
    }
    sc_scene_free(s);
    FUZZ_CHECK(all_zero(s, sizeof *s), "sc_scene_free did not zero the scene");
    free(s);
    return 0;
}

FUZZ_ENTRY(fuzz_scene_one)
