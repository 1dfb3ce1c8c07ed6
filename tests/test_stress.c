/* test_stress.c — numbers at rt's limits (rt.h, docs/scene-format.md):
 * scenes with extreme but valid values (radii of 1e-30 and 1e30, distances
 * of 1e30, emission and background at 1e20, powers of 1e30 W, point lights
 * on a surface, tiny lights far away, caustics through glass) rendered
 * small, every accumulated sum, radiance and display value finite; and the
 * value just past each limit refused with a message that names it. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rt.h"

#define SIDE 8

/* Renders `json` at SIDE×SIDE with `spp` samples and checks every double
 * sum, float radiance (what every output format writes) and float display
 * sum; returns the largest radiance, so that a test can also see light. */
static double render_finite(const char *name, const char *json, int spp)
{
    rt_scene scene;
    rt_error err;
    cr_assert_eq(rt_scene_load_string(&scene, json, strlen(json), name, &err), RT_OK, "%s",
                 err.message);
    scene.width = scene.height = SIDE;
    scene.integrator.spp = spp;
    rt_renderer *r;
    cr_assert_eq(rt_renderer_create(&scene, 1, &r, &err), RT_OK, "%s: %s", name, err.message);
    cr_assert_eq(rt_renderer_render(r, spp), RT_OK, "%s", name);
    const double *sums = rt_renderer_sums(r);
    float radiance[SIDE * SIDE * 3], display[SIDE * SIDE * 4];
    rt_renderer_copy_radiance(r, radiance);
    rt_renderer_copy_display(r, display);
    double brightest = 0.0;
    for (int i = 0; i < SIDE * SIDE * 3; i++) {
        cr_assert(isfinite(sums[i]) && sums[i] >= 0.0, "%s: sum %d is %g", name, i, sums[i]);
        cr_assert(isfinite(radiance[i]) && radiance[i] >= 0.0f, "%s: radiance %d is %g", name, i,
                  (double)radiance[i]);
        brightest = fmax(brightest, radiance[i]);
    }
    for (int i = 0; i < SIDE * SIDE * 4; i++)
        cr_assert(isfinite(display[i]), "%s: display %d is %g", name, i, (double)display[i]);
    rt_renderer_free(r);
    rt_scene_free(&scene);
    return brightest;
}

/* Both integrators (and the path integrator with caustics off) on one
 * scene body: `body` is the JSON after "integrator". */
static void render_all_ways(const char *name, const char *body)
{
    static const char *const integrators[] = {
        "{\"type\": \"direct\", \"shadows\": true}",
        "{\"type\": \"path\", \"max_depth\": 8}",
        "{\"type\": \"path\", \"max_depth\": 8, \"caustics\": false}",
        "{\"type\": \"path\", \"max_depth\": 8, \"light_sampling\": false}",
    };
    for (int i = 0; i < 4; i++) {
        char json[4096];
        snprintf(json, sizeof json, "{\"integrator\": %s, %s}", integrators[i], body);
        char label[128];
        snprintf(label, sizeof label, "%s (integrator %d)", name, i);
        render_finite(label, json, 4);
    }
}

#define MATERIALS                                                                                  \
    "\"materials\": {\"grey\": {\"type\": \"diffuse\", \"albedo\": 1}, \"glass\": {\"type\": "     \
    "\"dielectric\", \"ior\": 1.5}, \"mirror\": {\"type\": \"mirror\"}, \"lamp\": {\"type\": "     \
    "\"diffuse\", \"albedo\": 1, \"emission\": 1e20}}"

Test(stress, tiny_radii_near_the_camera)
{
    render_all_ways("tiny",
                    MATERIALS ", \"camera\": {\"position\": [0, 0, 1e-29], \"look_at\": [0, 0, 0], "
                              "\"fov\": 60}, \"background\": 1e20, "
                              "\"lights\": [{\"type\": \"sphere\", \"center\": [3e-30, 3e-30, 0], "
                              "\"radius\": 1e-30, \"radiance\": 1e20}, {\"type\": \"point\", "
                              "\"position\": [0, 2e-30, 0], \"power\": 1e30}], "
                              "\"objects\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], "
                              "\"radius\": 1e-30, \"material\": \"glass\"}, {\"type\": \"sphere\", "
                              "\"center\": [0, -3e-30, 0], \"radius\": 1.5e-30, \"material\": "
                              "\"grey\"}]");
}

Test(stress, huge_radii_and_distances)
{
    render_all_ways("huge",
                    MATERIALS ", \"camera\": {\"position\": [1e30, 1e30, 1e30], \"look_at\": "
                              "[-1e30, -1e30, -1e30], \"fov\": 90, \"aperture\": 1e30, "
                              "\"focus_distance\": 1e30}, \"background\": 1e20, "
                              "\"lights\": [{\"type\": \"sphere\", \"center\": [0, 1e30, 0], "
                              "\"radius\": 1e29, \"power\": 1e30}, {\"type\": \"point\", "
                              "\"position\": [-1e30, -1e30, -1e30], \"power\": 1e30}], "
                              "\"objects\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], "
                              "\"radius\": 1e30, \"material\": \"grey\"}, {\"type\": \"sphere\", "
                              "\"center\": [-1e30, 1e30, -1e30], \"radius\": 1e30, \"material\": "
                              "\"mirror\"}, {\"type\": \"plane\", \"point\": [0, -1e30, 0], "
                              "\"normal\": [0, 1e30, 0], \"material\": \"grey\"}, "
                              "{\"type\": \"triangle\", \"vertices\": [[1e30, -1e30, 0], "
                              "[-1e30, 1e30, 0], [0, 0, 1e30]], \"material\": \"lamp\"}]");
}

/* A sphere light of the smallest radius 1e30 away: (R/d)² ~ 1e-121, the
 * solid-angle pdf ~ 1e120 and its square in the power heuristic finite. */
Test(stress, a_tiny_light_far_away)
{
    render_all_ways("far", MATERIALS ", \"camera\": {\"position\": [0, 1, 3], \"look_at\": [0, 0, 0], "
                                     "\"fov\": 60}, \"lights\": [{\"type\": \"sphere\", \"center\": "
                                     "[0, 1e30, 0], \"radius\": 1e-30, \"radiance\": 1e20}], "
                                     "\"objects\": [{\"type\": \"plane\", \"point\": [0, 0, 0], "
                                     "\"normal\": [0, 1, 0], \"material\": \"grey\"}, {\"type\": "
                                     "\"sphere\", \"center\": [0, 0.5, 0], \"radius\": 0.5, "
                                     "\"material\": \"glass\"}]");
}

/* A point light of 1e30 W just above a plane the camera looks down on, and
 * one on the plane: P/(4πd²) is capped at RT_MAX_RADIANCE instead of
 * growing without bound as d → 0 (uncapped, the pixels near the foot
 * would be ~1e34; a light 1e-20 above would make them infinite). */
Test(stress, a_point_light_on_a_surface)
{
    const char *body =
        MATERIALS ", \"camera\": {\"position\": [0, 1, 0], \"look_at\": [0, 0, 0], \"up\": "
                  "[0, 0, 1], \"fov\": 1}, \"lights\": [{\"type\": \"point\", \"position\": "
                  "[0, 0.001, 0], \"power\": 1e30}, {\"type\": \"point\", \"position\": "
                  "[0.002, 0, 0], \"power\": 1e30}, {\"type\": \"point\", \"position\": "
                  "[0.003, 1e-20, 0], \"power\": 1e30}], \"objects\": [{\"type\": \"plane\", "
                  "\"point\": [0, 0, 0], \"normal\": [0, 1, 0], \"material\": \"grey\"}]";
    render_all_ways("on a surface", body);
    char json[2048];
    snprintf(json, sizeof json, "{\"integrator\": {\"type\": \"direct\"}, %s}", body);
    double brightest = render_finite("on a surface", json, 1);
    cr_expect_gt(brightest, 1e18, "the light's pixels are lit (brightest %g)", brightest);
    cr_expect_leq(brightest, 3 * RT_MAX_RADIANCE / M_PI, "capped (brightest %g)", brightest);
}

/* The brightest scene rt takes: emission, background and sphere lights at
 * the limit, many lights, every pixel at the largest spp the viewer's float
 * sums must hold, scaled: RT_MAX_SPP samples of a sample ≤ 4e20 per light. */
Test(stress, the_brightest_scene)
{
    char json[16384];
    int n = snprintf(json, sizeof json,
                     "{\"integrator\": {\"type\": \"path\", \"max_depth\": 16}, " MATERIALS
                     ", \"background\": 1e20, \"camera\": {\"position\": [0, 0, 10], "
                     "\"look_at\": [0, 0, 0], \"fov\": 60}, \"lights\": [");
    for (int i = 0; i < 64; i++)
        n += snprintf(json + n, sizeof json - (size_t)n,
                      "%s{\"type\": \"sphere\", \"center\": [%d, %d, -2], \"radius\": 0.3, "
                      "\"radiance\": 1e20}, {\"type\": \"point\", \"position\": [%d, %d, 3], "
                      "\"power\": 1e30}",
                      i ? ", " : "", i % 8 - 4, i / 8 - 4, i % 8 - 4, i / 8 - 4);
    snprintf(json + n, sizeof json - (size_t)n,
             "], \"objects\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 2, "
             "\"material\": \"lamp\"}, {\"type\": \"plane\", \"point\": [0, 0, -3], \"normal\": "
             "[0, 0, 1], \"material\": \"grey\"}, {\"type\": \"sphere\", \"center\": [2, 2, 2], "
             "\"radius\": 1, \"material\": \"glass\"}]}");
    double brightest = render_finite("brightest", json, 16);
    cr_expect_gt(brightest, 1e19);
    /* Far below FLT_MAX even after RT_MAX_SPP samples in a float sum. */
    cr_expect_lt(brightest * RT_MAX_SPP, 3.4e38);
}

Test(stress, tiny_emission_and_power)
{
    render_all_ways("dim", "\"materials\": {\"grey\": {\"type\": \"diffuse\"}, \"lamp\": {\"type\": "
                           "\"diffuse\", \"emission\": 5e-324}}, \"background\": 5e-324, "
                           "\"camera\": {\"position\": [0, 0, 5], \"look_at\": [0, 0, 0]}, "
                           "\"lights\": [{\"type\": \"point\", \"position\": [0, 3, 3], \"power\": "
                           "5e-324}, {\"type\": \"sphere\", \"center\": [0, 3, 0], \"radius\": 1e30, "
                           "\"power\": 5e-324}], \"objects\": [{\"type\": \"sphere\", \"center\": "
                           "[0, 0, 0], \"radius\": 1, \"material\": \"lamp\"}]");
}

/* ------------------------------------------------------------ just past */

typedef struct past_limit {
    const char *format; /* a scene with one %s for the value */
    double limit, beyond;
    const char *message_part;
} past_limit;

Test(stress, the_value_just_past_each_limit_is_refused)
{
    static const past_limit cases[] = {
        {"{\"camera\": {\"position\": [%s, 0, 0]}}", RT_MAX_COORDINATE, INFINITY,
         "the largest coordinate rt takes"},
        {"{\"camera\": {\"position\": [%s, 0, 0]}}", -RT_MAX_COORDINATE, -INFINITY,
         "the largest coordinate rt takes"},
        {"{\"camera\": {\"focus_distance\": %s}}", RT_MAX_COORDINATE, INFINITY,
         "the largest length rt takes"},
        {"{\"camera\": {\"aperture\": %s}}", RT_MAX_COORDINATE, INFINITY,
         "the largest length rt takes"},
        {"{\"camera\": {\"near\": %s}}", RT_MAX_COORDINATE, INFINITY, "the largest length rt takes"},
        {"{\"materials\": {\"g\": {\"type\": \"diffuse\"}}, \"objects\": [{\"type\": \"sphere\", "
         "\"center\": [0, 0, 0], \"radius\": %s, \"material\": \"g\"}]}",
         RT_MAX_COORDINATE, INFINITY, "the largest radius rt takes"},
        {"{\"materials\": {\"g\": {\"type\": \"diffuse\"}}, \"objects\": [{\"type\": \"sphere\", "
         "\"center\": [0, 0, 0], \"radius\": %s, \"material\": \"g\"}]}",
         RT_MIN_RADIUS, 0.0, "the smallest radius rt takes"},
        {"{\"lights\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], \"radius\": %s, "
         "\"radiance\": 1}]}",
         RT_MIN_RADIUS, 0.0, "the smallest radius rt takes"},
        {"{\"materials\": {\"g\": {\"type\": \"diffuse\", \"emission\": %s}}}", RT_MAX_RADIANCE,
         INFINITY, "the largest radiance rt takes"},
        {"{\"background\": [0, %s, 0]}", RT_MAX_RADIANCE, INFINITY, "the largest radiance rt takes"},
        {"{\"lights\": [{\"type\": \"point\", \"position\": [0, 0, 0], \"power\": %s}]}",
         RT_MAX_POWER, INFINITY, "the largest power rt takes"},
        {"{\"lights\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 1e30, "
         "\"power\": %s}]}",
         RT_MAX_POWER, INFINITY, "the largest power rt takes"},
        {"{\"lights\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 1e30, "
         "\"radiance\": %s}]}",
         RT_MAX_RADIANCE, INFINITY, "the largest radiance rt takes"},
        /* The derived radiance P/(4π²R²) of a sphere light given by power. */
        {"{\"lights\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], \"radius\": 1e-5, "
         "\"power\": %s}]}",
         RT_MAX_RADIANCE * 4.0 * M_PI * M_PI * 1e-10, INFINITY, "the largest radiance rt takes"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const past_limit *c = &cases[i];
        for (int past = 0; past < 2; past++) {
            /* At the limit (a hair inside for the derived radiance, whose
             * product rounds), then the next double beyond it. */
            bool derived = i + 1 == sizeof cases / sizeof cases[0];
            double v = derived ? c->limit * (past ? 1 + 1e-12 : 1 - 1e-12)
                               : past ? nextafter(c->limit, c->beyond) : c->limit;
            char value[40], json[512];
            snprintf(value, sizeof value, "%.17g", v);
            snprintf(json, sizeof json, c->format, value);
            rt_scene scene;
            rt_error err = {{0}};
            rt_status status = rt_scene_load_string(&scene, json, strlen(json), "limit.json", &err);
            if (!past) {
                cr_expect_eq(status, RT_OK, "%s at the limit: %s", json, err.message);
            } else {
                cr_expect_eq(status, RT_ERR_INVALID, "%s just past the limit", json);
                cr_expect(strstr(err.message, c->message_part) != NULL, "%s: \"%s\"", json,
                          err.message);
            }
            rt_scene_free(&scene);
        }
    }
}
