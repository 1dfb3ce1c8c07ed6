/* test_aov.c — the feature buffers (rt_aov): albedo, normal and depth
 * exactly known on a plane seen directly and through a mirror, the even and
 * odd halves adding up to the image (splats included), bit-identical for
 * any thread count and pass split, parity by absolute sample index across a
 * sample_base split, a render without them unchanged, and the EXR and
 * PFM files they are written to. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <OpenEXR/openexr.h>

#include "core/rt.h"
#include "reference/scene_setup.h"
#include "frontend/aov_output.h"
#include "reference/exr_decode.h"

#define W 24
#define H 16

static void load_string(rt_scene *scene, const char *json)
{
    rt_error err;
    rt_scene_init(scene);
    cr_assert_eq(rt_scene_load_string(scene, json, strlen(json), "aov.json", &err), RT_OK, "%s",
                 err.message);
}

static void load_file(rt_scene *scene, const char *path, int width, int height, int spp)
{
    test_scene_load(scene, path, width, height);
    scene->integrator.spp = spp;
}


static float *copy_aov(const rt_renderer *r, rt_aov aov, int pixels)
{
    float *out = malloc((size_t)pixels * rt_aov_channels(aov) * sizeof *out);
    cr_assert(rt_renderer_copy_aov(r, aov, out), "%s not requested", rt_aov_name(aov));
    return out;
}

/* The camera at the origin looking down −z (fov 60, W×H): pixel (i, j)'s
 * centre ray, as docs/scene-format.md defines it. */
static void centre_ray(int i, int j, double d[3])
{
    d[0] = i + 0.5 - W / 2.0;
    d[1] = H / 2.0 - j - 0.5;
    d[2] = -H / (2.0 * tan(60.0 * M_PI / 360.0));
}

/* A diffuse plane at z = −5 facing the camera, direct light: one centred
 * sample per pixel, so every buffer is known exactly. */
static const char *plane_scene =
    "{\"image\": {\"width\": 24, \"height\": 16},"
    " \"camera\": {\"fov\": 60},"
    " \"integrator\": {\"type\": \"direct\"},"
    " \"materials\": {\"wall\": {\"type\": \"diffuse\", \"albedo\": [0.25, 0.5, 0.75]}},"
    " \"lights\": [{\"type\": \"point\", \"position\": [0, 0, 0], \"power\": 100}],"
    " \"objects\": [{\"type\": \"plane\", \"point\": [0, 0, -5], \"normal\": [0, 0, 1],"
    "                \"material\": \"wall\"}]}";

static void expect_plane(const rt_renderer *r, const double albedo[3], double nz,
                         double plane_distance)
{
    float *a = copy_aov(r, RT_AOV_ALBEDO, W * H), *n = copy_aov(r, RT_AOV_NORMAL, W * H),
          *z = copy_aov(r, RT_AOV_DEPTH, W * H);
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            int p = j * W + i;
            double d[3];
            centre_ray(i, j, d);
            double depth = plane_distance * sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / fabs(d[2]);
            for (int c = 0; c < 3; c++)
                cr_assert_eq(a[3 * p + c], (float)albedo[c], "albedo %d,%d[%d] = %g", i, j, c,
                             a[3 * p + c]);
            cr_assert_eq(n[3 * p + 0], 0.0f);
            cr_assert_eq(n[3 * p + 1], 0.0f);
            cr_assert_eq(n[3 * p + 2], (float)nz);
            cr_assert_float_eq(z[p], depth, 4e-7 * depth, "depth %d,%d = %.9g, not %.9g", i, j,
                               z[p], depth);
        }
    free(a);
    free(n);
    free(z);
}

Test(aov, plane_albedo_normal_and_depth_are_exact)
{
    rt_scene scene;
    load_string(&scene, plane_scene);
    rt_renderer *r = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_render(r, 1), RT_OK);
    const uint32_t *counts = rt_renderer_aov_counts(r, RT_AOV_DEPTH);
    cr_assert_eq(counts[0], 1);
    expect_plane(r, (double[]){0.25, 0.5, 0.75}, 1.0, 5.0);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

/* A mirror at z = −5 facing the camera, the wall behind the camera at
 * z = +5 facing it: the features are the wall's (normal facing the
 * mirrored ray, +z → −z), the depth the mirror's. Both integrators. */
static void mirror_case(const char *integrator)
{
    char json[2048];
    snprintf(json, sizeof json,
             "{\"image\": {\"width\": 24, \"height\": 16}, \"camera\": {\"fov\": 60},"
             " \"integrator\": {\"type\": \"%s\", \"max_depth\": 4},"
             " \"materials\": {\"wall\": {\"type\": \"diffuse\", \"albedo\": [0.3, 0.6, 0.9]},"
             "                \"mirror\": {\"type\": \"mirror\", \"albedo\": [0.5, 0.5, 0.5]}},"
             " \"lights\": [{\"type\": \"point\", \"position\": [0, 0, 0], \"power\": 100}],"
             " \"objects\": [{\"type\": \"plane\", \"point\": [0, 0, -5], \"normal\": [0, 0, 1],"
             "                \"material\": \"mirror\"},"
             "               {\"type\": \"plane\", \"point\": [0, 0, 5], \"normal\": [0, 0, -1],"
             "                \"material\": \"wall\"}]}",
             integrator);
    rt_scene scene;
    load_string(&scene, json);
    rt_renderer *r = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_render(r, 1), RT_OK);
    if (strcmp(integrator, "direct") == 0) {
        expect_plane(r, (double[]){0.3, 0.6, 0.9}, -1.0, 5.0);
    } else {
        /* The path tracer jitters in the pixel: albedo and normal are
         * constant; the depth lies between the pixel's corners'. */
        float *a = copy_aov(r, RT_AOV_ALBEDO, W * H), *n = copy_aov(r, RT_AOV_NORMAL, W * H);
        for (int p = 0; p < W * H; p++) {
            cr_assert_eq(a[3 * p + 1], 0.6f);
            cr_assert_eq(n[3 * p + 2], -1.0f);
        }
        free(a);
        free(n);
    }
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

Test(aov, through_a_mirror_the_features_are_the_mirrored_wall) { mirror_case("direct"); }
Test(aov, path_tracer_follows_the_mirror_too) { mirror_case("path"); }

/* Smooth glass at z = −3 before the wall at z = −5: the direct
 * integrator's features follow the heavier branch, the refraction (R is
 * about 4 %), to the wall; the depth is the glass's. */
Test(aov, through_glass_the_features_are_the_refracted_wall)
{
    rt_scene scene;
    load_string(&scene,
                "{\"image\": {\"width\": 24, \"height\": 16}, \"camera\": {\"fov\": 60},"
                " \"integrator\": {\"type\": \"direct\", \"max_depth\": 4},"
                " \"materials\": {\"wall\": {\"type\": \"diffuse\", \"albedo\": [0.25, 0.5, 0.75]},"
                "                \"glass\": {\"type\": \"dielectric\", \"ior\": 1.5}},"
                " \"lights\": [{\"type\": \"point\", \"position\": [0, 0, 0], \"power\": 100}],"
                " \"objects\": [{\"type\": \"plane\", \"point\": [0, 0, -3], \"normal\": [0, 0, 1],"
                "                \"material\": \"glass\"},"
                "               {\"type\": \"plane\", \"point\": [0, 0, -5], \"normal\": [0, 0, 1],"
                "                \"material\": \"wall\"}]}");
    rt_renderer *r = test_renderer_make_aovs(&scene, 1, RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_render(r, 1), RT_OK);
    expect_plane(r, (double[]){0.25, 0.5, 0.75}, 1.0, 3.0);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

Test(aov, escaped_camera_rays_have_zero_features)
{
    rt_scene scene;
    load_string(&scene, "{\"image\": {\"width\": 4, \"height\": 4}, \"background\": [0.5, 0.5, 0.5],"
                        " \"integrator\": {\"type\": \"path\"}}");
    rt_renderer *r = test_renderer_make_aovs(&scene, 1, RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_render(r, 2), RT_OK);
    float *a = copy_aov(r, RT_AOV_ALBEDO, 16), *z = copy_aov(r, RT_AOV_DEPTH, 16);
    for (int p = 0; p < 16; p++)
        cr_assert(a[3 * p] == 0.0f && z[p] == 0.0f);
    free(a);
    free(z);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

/* (even sums + odd sums) against the image's sums, and the two means'
 * average against the image (even spp: equal counts). */
static void expect_halves_add_up(const rt_renderer *r, int pixels)
{
    const double *sums = rt_renderer_sums(r), *even = rt_renderer_aov_sums(r, RT_AOV_HALF_EVEN),
                 *odd = rt_renderer_aov_sums(r, RT_AOV_HALF_ODD);
    const uint32_t *counts = rt_renderer_counts(r), *ce = rt_renderer_aov_counts(r, RT_AOV_HALF_EVEN),
                   *co = rt_renderer_aov_counts(r, RT_AOV_HALF_ODD);
    float *rgb = malloc((size_t)pixels * 3 * sizeof *rgb);
    rt_renderer_copy_radiance(r, rgb);
    float *me = copy_aov(r, RT_AOV_HALF_EVEN, pixels), *mo = copy_aov(r, RT_AOV_HALF_ODD, pixels);
    double nonzero = 0.0;
    for (int p = 0; p < pixels; p++) {
        cr_assert_eq(ce[p] + co[p], counts[p]);
        cr_assert_eq(ce[p], co[p]);
        for (int c = 0; c < 3; c++) {
            double s = sums[3 * p + c], h = even[3 * p + c] + odd[3 * p + c];
            cr_assert_float_eq(h, s, 1e-12 * fabs(s) + 1e-300, "pixel %d: %.17g vs %.17g", p, h, s);
            double mean = 0.5 * ((double)me[3 * p + c] + mo[3 * p + c]);
            cr_assert_float_eq(mean, rgb[3 * p + c], 2e-7 * fabs(rgb[3 * p + c]) + 1e-30,
                               "pixel %d: %.9g vs %.9g", p, mean, rgb[3 * p + c]);
            nonzero += fabs(even[3 * p + c] - odd[3 * p + c]);
        }
    }
    cr_assert_gt(nonzero, 0.0, "the halves are independent estimates: they differ");
    free(rgb);
    free(me);
    free(mo);
}

Test(aov, halves_add_up_to_the_image_with_splats, .timeout = 60)
{
    rt_scene scene;
    load_file(&scene, "scenes/cornell.json", 32, 24, 8);
    rt_renderer *r = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    rt_render_plan plan;
    rt_renderer_plan_get(r, &plan);
    cr_assert(plan.caustic_splats, "cornell splats: the test covers the halves' splats");
    cr_assert_eq(rt_renderer_render(r, 8), RT_OK);
    expect_halves_add_up(r, 32 * 24);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

static bool same_doubles(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

static void expect_identical_aovs(const rt_renderer *a, const rt_renderer *b, int pixels)
{
    for (int aov = 0; aov < RT_AOV_COUNT; aov++) {
        size_t n = (size_t)pixels * rt_aov_channels(aov);
        cr_assert(same_doubles(rt_renderer_aov_sums(a, aov), rt_renderer_aov_sums(b, aov), n),
                  "%s differs", rt_aov_name(aov));
        cr_assert(memcmp(rt_renderer_aov_counts(a, aov), rt_renderer_aov_counts(b, aov),
                         (size_t)pixels * sizeof(uint32_t)) == 0);
    }
}

Test(aov, bit_identical_for_threads_and_pass_splits, .timeout = 60)
{
    rt_scene scene;
    load_file(&scene, "scenes/cornell.json", 32, 24, 8);
    rt_renderer *one = test_renderer_make_aovs(&scene, 1, RT_DENOISE_AOVS);
    rt_renderer *two = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_render(one, 8), RT_OK);
    for (int k = 0; k < 3; k++) /* 3 + 3 + 2 */
        cr_assert_eq(rt_renderer_render(two, k < 2 ? 3 : 2), RT_OK);
    expect_identical_aovs(one, two, 32 * 24);
    rt_renderer_free(one);
    rt_renderer_free(two);
    rt_scene_free(&scene);
}

Test(aov, parity_is_the_absolute_sample_index, .timeout = 60)
{
    /* Cornell (with splats): renders of indices [0, 4) and [4, 8) add up
     * to the one of [0, 8), and a render starting at index 1 puts its
     * sample and its splats in the odd half (even: nothing). */
    rt_scene scene;
    load_file(&scene, "scenes/cornell.json", 16, 16, 8);
    int n = 16 * 16;
    rt_renderer *full = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    rt_renderer *first = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    rt_renderer *second = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    rt_renderer_set_sample_base(second, 4);
    cr_assert_eq(rt_renderer_render(full, 8), RT_OK);
    cr_assert_eq(rt_renderer_render(first, 4), RT_OK);
    cr_assert_eq(rt_renderer_render(second, 4), RT_OK);
    for (int aov = 0; aov < RT_AOV_COUNT; aov++) {
        const double *f = rt_renderer_aov_sums(full, aov), *a = rt_renderer_aov_sums(first, aov),
                     *b = rt_renderer_aov_sums(second, aov);
        const uint32_t *cf = rt_renderer_aov_counts(full, aov), *ca = rt_renderer_aov_counts(first, aov),
                       *cb = rt_renderer_aov_counts(second, aov);
        for (int p = 0; p < n; p++) {
            cr_assert_eq(ca[p] + cb[p], cf[p]);
            for (int c = 0; c < rt_aov_channels(aov); c++) {
                size_t i = (size_t)p * rt_aov_channels(aov) + c;
                cr_assert_float_eq(a[i] + b[i], f[i], 1e-12 * fabs(f[i]) + 1e-300, "%s",
                                   rt_aov_name(aov));
            }
        }
    }
    rt_renderer *odd = test_renderer_make_aovs(&scene, 1, RT_DENOISE_AOVS);
    rt_renderer_set_sample_base(odd, 1);
    cr_assert_eq(rt_renderer_render(odd, 1), RT_OK);
    const double *sums = rt_renderer_sums(odd), *odd_sums = rt_renderer_aov_sums(odd, RT_AOV_HALF_ODD);
    cr_assert(same_doubles(sums, odd_sums, 3 * (size_t)n), "sample 1 and its splats are odd");
    const double *even_sums = rt_renderer_aov_sums(odd, RT_AOV_HALF_EVEN);
    for (int i = 0; i < 3 * n; i++)
        cr_assert_eq(even_sums[i], 0.0);
    cr_assert_eq(rt_renderer_aov_counts(odd, RT_AOV_HALF_EVEN)[0], 0);
    rt_renderer_free(odd);
    rt_renderer_free(full);
    rt_renderer_free(first);
    rt_renderer_free(second);
    rt_scene_free(&scene);
}

Test(aov, adaptive_halves_are_the_films_two_halves, .timeout = 60)
{
    rt_scene scene;
    load_file(&scene, "scenes/cornell.json", 16, 16, 64);
    scene.integrator.caustics = false;
    scene.integrator.target_error = 0.05;
    scene.integrator.min_spp = 16;
    rt_renderer *r = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    while (!rt_renderer_done(r))
        cr_assert_eq(rt_renderer_render(r, 16), RT_OK);
    int n = 16 * 16;
    float *rgb = malloc((size_t)n * 3 * sizeof *rgb);
    rt_renderer_copy_radiance(r, rgb);
    float *me = copy_aov(r, RT_AOV_HALF_EVEN, n), *mo = copy_aov(r, RT_AOV_HALF_ODD, n);
    for (int i = 0; i < 3 * n; i++) {
        double mean = 0.5 * ((double)me[i] + mo[i]);
        cr_assert_float_eq(mean, rgb[i], 2e-7 * fabs(rgb[i]) + 1e-30, "%d: %.9g vs %.9g", i, mean, rgb[i]);
    }
    free(rgb);
    free(me);
    free(mo);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

Test(aov, a_render_without_aovs_is_unchanged_and_reset_keeps_the_request, .timeout = 60)
{
    rt_scene scene;
    load_file(&scene, "scenes/cornell.json", 16, 16, 4);
    rt_renderer *plain = test_renderer_make_aovs(&scene, 2, 0);
    rt_renderer *with = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    cr_assert_null(rt_renderer_aov_sums(plain, RT_AOV_ALBEDO));
    float dummy[3];
    cr_assert_not(rt_renderer_copy_aov(plain, RT_AOV_ALBEDO, dummy));
    cr_assert_eq(rt_renderer_render(plain, 4), RT_OK);
    cr_assert_eq(rt_renderer_render(with, 4), RT_OK);
    cr_assert(same_doubles(rt_renderer_sums(plain), rt_renderer_sums(with), 3 * 16 * 16));
    rt_error err;
    cr_assert_eq(rt_renderer_reset(with, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_aovs(with), RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_aov_counts(with, RT_AOV_ALBEDO)[0], 0);
    rt_renderer_clear(with);
    cr_assert_eq(rt_renderer_aovs(with), RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_set_aovs(with, RT_AOV_BIT(RT_AOV_DEPTH), &err), RT_OK);
    cr_assert_null(rt_renderer_aov_sums(with, RT_AOV_ALBEDO));
    cr_assert_not_null(rt_renderer_aov_sums(with, RT_AOV_DEPTH));
    rt_renderer_free(plain);
    rt_renderer_free(with);
    rt_scene_free(&scene);
}

Test(aov, names_and_channels)
{
    const char *names[] = {"albedo", "normal", "depth", "even", "odd"};
    for (int aov = 0; aov < RT_AOV_COUNT; aov++) {
        cr_assert_str_eq(rt_aov_name(aov), names[aov]);
        cr_assert_eq(rt_aov_channels(aov), aov == RT_AOV_DEPTH ? 1 : 3);
    }
    cr_assert_null(rt_aov_name(RT_AOV_COUNT));
}

/* ---------------------------------------------------------------- files */

/* Where read_exr_channel decodes to: the wanted channel's width×height
 * floats, the others into scratch (16 rows of up to 32 channels). */
typedef struct channel_target {
    const char *name;
    int width;
    float *out, *scratch;
} channel_target;

static void place_channel(exr_coding_channel_info_t *ch, int c, int y, void *context)
{
    const channel_target *t = context;
    bool wanted = strcmp(ch->channel_name, t->name) == 0;
    ch->decode_to_ptr = wanted ? (uint8_t *)&t->out[(size_t)y * t->width]
                               : (uint8_t *)&t->scratch[(size_t)(c % 32) * t->width * 16];
    ch->user_pixel_stride = sizeof(float);
    ch->user_line_stride = t->width * (int32_t)sizeof(float);
}

/* Channel `name` of a float scanline EXR, read with the OpenEXR Core API
 * (width×height floats), or NULL if the file has no such channel; *count
 * gets the file's channel count. */
static float *read_exr_channel(const char *path, const char *name, int width, int height,
                               int *count)
{
    exr_context_t ctx;
    cr_assert_eq(exr_start_read(&ctx, path, NULL), EXR_ERR_SUCCESS, "%s", path);
    const exr_attr_chlist_t *channels;
    cr_assert_eq(exr_get_channels(ctx, 0, &channels), EXR_ERR_SUCCESS);
    *count = channels->num_channels;
    bool present = false;
    for (int c = 0; c < channels->num_channels; c++)
        present = present || strcmp(channels->entries[c].name.str, name) == 0;
    if (!present) {
        exr_finish(&ctx);
        return NULL;
    }
    float *out = calloc((size_t)width * height, sizeof *out);
    float *scratch = calloc((size_t)width * 16 * 32, sizeof *scratch); /* other channels */
    int lines = 0;
    cr_assert_eq(exr_get_scanlines_per_chunk(ctx, 0, &lines), EXR_ERR_SUCCESS);
    cr_assert_leq(lines, 16);
    channel_target target = {name, width, out, scratch};
    exr_decode_floats(ctx, height, place_channel, &target);
    exr_finish(&ctx);
    free(scratch);
    return out;
}

Test(aov, exr_holds_every_buffer_as_a_layer, .timeout = 60)
{
    rt_scene scene;
    load_file(&scene, "scenes/cornell.json", 40, 30, 4);
    int w = 40, h = 30, n = w * h;
    rt_renderer *r = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    cr_assert_eq(rt_renderer_render(r, 4), RT_OK);
    float *rgb = malloc((size_t)n * 3 * sizeof *rgb), *owned;
    rt_renderer_copy_radiance(r, rgb);
    aov_buffers buffers;
    cr_assert(aov_output_copy(r, RT_DENOISE_AOVS, w, h, &buffers, &owned));
    char dir[] = "/tmp/rt-test-aov-XXXXXX", path[128];
    cr_assert_not_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/out.exr", dir);
    rt_error err;
    cr_assert_eq(aov_output_write(path, RT_IMAGE_EXR, rgb, w, h, 1.0f, &buffers, NULL, NULL, &err),
                 RT_OK, "%s", err.message);
    /* Each channel: its name, its buffer (−1: the colour) and channel. */
    static const struct {
        const char *name;
        int aov, channel;
    } expected[] = {{"R", -1, 0}, {"G", -1, 1}, {"B", -1, 2},
                    {"albedo.R", RT_AOV_ALBEDO, 0}, {"albedo.G", RT_AOV_ALBEDO, 1},
                    {"albedo.B", RT_AOV_ALBEDO, 2}, {"normal.X", RT_AOV_NORMAL, 0},
                    {"normal.Y", RT_AOV_NORMAL, 1}, {"normal.Z", RT_AOV_NORMAL, 2},
                    {"depth.Z", RT_AOV_DEPTH, 0}, {"even.R", RT_AOV_HALF_EVEN, 0},
                    {"even.G", RT_AOV_HALF_EVEN, 1}, {"even.B", RT_AOV_HALF_EVEN, 2},
                    {"odd.R", RT_AOV_HALF_ODD, 0}, {"odd.G", RT_AOV_HALF_ODD, 1},
                    {"odd.B", RT_AOV_HALF_ODD, 2}};
    for (size_t i = 0; i < sizeof expected / sizeof *expected; i++) {
        int count, aov = expected[i].aov;
        float *got = read_exr_channel(path, expected[i].name, w, h, &count);
        cr_assert_eq(count, 16);
        cr_assert_not_null(got, "no channel %s", expected[i].name);
        const float *want = aov < 0 ? rgb : buffers.data[aov];
        int stride = aov < 0 ? 3 : rt_aov_channels(aov);
        for (int p = 0; p < n; p++)
            cr_assert_eq(got[p], want[(size_t)p * stride + expected[i].channel], "%s pixel %d",
                         expected[i].name, p);
        free(got);
    }
    unlink(path);
    rmdir(dir);
    free(owned);
    free(rgb);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

Test(aov, list_names_parse_and_bad_ones_are_named)
{
    unsigned mask = 0;
    char why[256];
    cr_assert(aov_output_parse("albedo,normal,depth,halves", &mask, why, sizeof why));
    cr_assert_eq(mask, RT_DENOISE_AOVS);
    cr_assert(aov_output_parse("odd", &mask, why, sizeof why));
    cr_assert_eq(mask, RT_AOV_BIT(RT_AOV_HALF_ODD));
    cr_assert_not(aov_output_parse("albedo,colour", &mask, why, sizeof why));
    cr_assert_not_null(strstr(why, "\"colour\""), "%s", why);
    cr_assert_not_null(strstr(why, AOV_OUTPUT_NAMES), "%s", why);
    cr_assert_not(aov_output_parse("albedo,", &mask, why, sizeof why));
    cr_assert_not(aov_output_parse("", &mask, why, sizeof why));
    char side[128];
    aov_output_side_path("dir.x/out.png", RT_AOV_ALBEDO, side, sizeof side);
    cr_assert_str_eq(side, "dir.x/out.albedo.pfm");
    aov_output_side_path("dir.x/out", RT_AOV_DEPTH, side, sizeof side);
    cr_assert_str_eq(side, "dir.x/out.depth.pfm");
}

/* A reset keeps the buffers when the mask and the splat layout are the
 * same (film_set_aovs clears them in place): what they hold after a reset
 * and a render must equal a fresh renderer's, buffer for buffer, so nothing
 * of the samples before the reset survives. Cornell has caustic splats, so
 * the halves' splat buffers are reused too. */
Test(aov, a_reset_clears_the_buffers_it_keeps)
{
    rt_scene scene;
    load_file(&scene, "scenes/cornell.json", W, H, 4);
    rt_renderer *kept = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    rt_renderer_render(kept, 4);
    rt_error err;
    scene.camera.fov *= 0.8;
    cr_assert_eq(rt_renderer_reset_view(kept, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_aovs(kept), RT_DENOISE_AOVS);
    rt_renderer_render(kept, 2);
    rt_renderer *fresh = test_renderer_make_aovs(&scene, 2, RT_DENOISE_AOVS);
    rt_renderer_render(fresh, 2);
    float *a = malloc(sizeof *a * 3 * W * H), *b = malloc(sizeof *b * 3 * W * H);
    for (int aov = 0; aov < RT_AOV_COUNT; aov++) {
        cr_assert(rt_renderer_copy_aov(kept, aov, a));
        cr_assert(rt_renderer_copy_aov(fresh, aov, b));
        size_t n = (size_t)W * H * rt_aov_channels(aov), wrong = 0;
        for (size_t i = 0; i < n; i++)
            wrong += a[i] != b[i];
        cr_expect_eq(wrong, 0u, "%s: %zu values differ from a fresh render", rt_aov_name(aov),
                     wrong);
    }
    free(a);
    free(b);
    rt_renderer_free(kept);
    rt_renderer_free(fresh);
    rt_scene_free(&scene);
}
