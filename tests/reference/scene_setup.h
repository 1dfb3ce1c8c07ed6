/* scene_setup.h — loading a scene at a given size and making its renderer,
 * with the loader's or renderer's message on failure, shared by the tests
 * that render shipped scenes. */
#ifndef RT_TEST_SCENE_SETUP_H
#define RT_TEST_SCENE_SETUP_H

#include "core/rt.h"

/* Loads the scene file at path into scene and sets its size; asserts. */
void test_scene_load(rt_scene *scene, const char *path, int width, int height);

/* A renderer of scene on `threads` threads; asserts. */
rt_renderer *test_renderer_make(const rt_scene *scene, int threads);

/* The same with the feature buffers `aovs` (RT_AOV_BIT mask) requested; asserts. */
rt_renderer *test_renderer_make_aovs(const rt_scene *scene, int threads, unsigned aovs);

#endif
