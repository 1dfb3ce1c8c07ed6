/* scene_setup.c — scene loading and renderer set-up for tests (scene_setup.h). */
#include "scene_setup.h"

#include <criterion/criterion.h>

void test_scene_load(rt_scene *scene, const char *path, int width, int height)
{
    rt_error err;
    cr_assert_eq(rt_scene_load_file(scene, path, &err), RT_OK, "%s", err.message);
    scene->width = width;
    scene->height = height;
}

rt_renderer *test_renderer_make(const rt_scene *scene, int threads)
{
    rt_renderer *r;
    rt_error err;
    cr_assert_eq(rt_renderer_create(scene, threads, &r, &err), RT_OK, "%s", err.message);
    return r;
}

rt_renderer *test_renderer_make_aovs(const rt_scene *scene, int threads, unsigned aovs)
{
    rt_renderer *r = test_renderer_make(scene, threads);
    rt_error err;
    cr_assert_eq(rt_renderer_set_aovs(r, aovs, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_aovs(r), aovs);
    return r;
}
