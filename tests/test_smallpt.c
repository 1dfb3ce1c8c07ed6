/* test_smallpt.c — scenes/smallpt.json rendered by rt's path integrator
 * converges to the image smallpt itself computes, estimated by an
 * independent re-implementation of smallpt (tests/reference/
 * smallpt_reference.c, after Kevin Beason's smallpt). Compared: the camera
 * rays exactly (they start on the sphere of radius 140 around the camera,
 * as GCC-compiled smallpt's do), the top row, and block means within their
 * combined statistical error. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdlib.h>

#include "reference/smallpt_reference.h"
#include "reference/stats.h"

static void load_smallpt(rt_scene *scene, int width, int height)
{
    rt_error err;
    cr_assert_eq(rt_scene_load_file(scene, "scenes/smallpt.json", &err), RT_OK, "%s", err.message);
    scene->width = width;
    scene->height = height;
}

Test(smallpt, camera_rays_are_smallpts)
{
    /* rt's camera (look-at frame, vertical fov, near plane) must trace the
     * rays smallpt builds from cx, cy and cam.d: same origin on the near
     * plane, same direction, across the image and past its edges (the
     * sub-pixel tents reach ¼ pixel outside). */
    rt_scene scene;
    load_smallpt(&scene, 1024, 768);
    for (double py = -0.25; py <= 768.25; py += 31.75)
        for (double px = -0.25; px <= 1024.25; px += 64.5) {
            rt_ray ray = rt_camera_ray(&scene.camera, 1024, 768, px, py, 0.5, 0.5);
            double o[3], d[3];
            smallpt_camera_ray(1024, 768, px, 768.0 - py, o, d);
            cr_assert(fabs(ray.origin.x - o[0]) < 1e-9 && fabs(ray.origin.y - o[1]) < 1e-9 &&
                          fabs(ray.origin.z - o[2]) < 1e-9,
                      "(%g, %g): origin (%.12g, %.12g, %.12g), smallpt (%.12g, %.12g, %.12g)", px,
                      py, ray.origin.x, ray.origin.y, ray.origin.z, o[0], o[1], o[2]);
            cr_assert(fabs(ray.direction.x - d[0]) < 1e-12 &&
                          fabs(ray.direction.y - d[1]) < 1e-12 &&
                          fabs(ray.direction.z - d[2]) < 1e-12,
                      "(%g, %g): direction (%.15g, %.15g, %.15g), smallpt (%.15g, %.15g, %.15g)",
                      px, py, ray.direction.x, ray.direction.y, ray.direction.z, d[0], d[1], d[2]);
        }
    rt_scene_free(&scene);
}

Test(smallpt, top_rows_start_inside_the_room_and_see_the_ceiling)
{
    /* smallpt's rays start on the sphere of radius 140 around the camera
     * (camera_rays_are_smallpts): at 768, 192 and 48 rows every sub-pixel
     * offset of the top row (up to ¼ pixel past the edge) starts below the
     * ceiling y = 81.6, inside the room. (On a plane 140 along the view axis
     * they would start above it, outside the light sphere, and see its
     * radiance 12.) */
    const int heights[3] = {768, 192, 48};
    for (int k = 0; k < 3; k++)
        for (double dy = -0.25; dy <= 1.25; dy += 0.125) {
            double o[3], d[3];
            int h = heights[k], w = h * 4 / 3;
            smallpt_camera_ray(w, h, 0.5 * w, h - dy, o, d);
            cr_assert_lt(o[1], 81.6, "%d rows: row 0 + %g starts at y = %.6g", h, dy, o[1]);
        }
}

/* Row 0 at 256×192, where rays from a near plane would see the light
 * (row mean 10.6) and smallpt's see the ceiling beside the light's cap.
 * There smallpt's estimate rests on rare paths that hit the cap, so one
 * render's sample variance understates its error (two 1024-spp reference
 * rows with different seeds differ by 6 of their own σ): the reference's
 * standard error comes from the spread of REF_BATCHES independent rows.
 * rt's (next-event estimation) from its pixels' sample variances. The row
 * mean over the three channels must agree within K_ROW combined standard
 * errors, and be the ceiling's, far below the light's. */
#define K_ROW 4.0
Test(smallpt, top_row_at_256x192_is_smallpts)
{
    enum { W = 256, H = 192, RT_SAMPLES = 4, REF_BATCHES = 8, REF_SUBSAMPLES = 8 };
    rt_scene scene;
    load_smallpt(&scene, W, H);
    pixel_stats rt;
    rt_error err;
    cr_assert(pixel_stats_render(&scene, RT_SAMPLES, 2, &rt, &err), "%s", err.message);
    double mean[3], se[3];
    pixel_stats_region(&rt, 0, 0, W, 1, mean, se);
    /* The standard deviation of a mean of three is at most the mean of
     * their standard deviations. */
    double rt_mean = (mean[0] + mean[1] + mean[2]) / 3.0, rt_se = (se[0] + se[1] + se[2]) / 3.0;
    double batch[REF_BATCHES], ref_mean = 0.0;
    for (int b = 0; b < REF_BATCHES; b++) {
        batch[b] = 0.0;
        for (int x = 0; x < W; x++) {
            double m[3], v[3];
            smallpt_pixel(W, H, x, 0, REF_SUBSAMPLES, 100 + (uint64_t)b, m, v);
            batch[b] += (m[0] + m[1] + m[2]) / (3.0 * W);
        }
        ref_mean += batch[b] / REF_BATCHES;
    }
    double spread = 0.0;
    for (int b = 0; b < REF_BATCHES; b++)
        spread += (batch[b] - ref_mean) * (batch[b] - ref_mean);
    double ref_se = sqrt(spread / (REF_BATCHES - 1) / REF_BATCHES);
    double z = fabs(rt_mean - ref_mean) / sqrt(rt_se * rt_se + ref_se * ref_se);
    cr_expect_lt(z, K_ROW, "row 0: rt %.4f ± %.4f, smallpt %.4f ± %.4f (%.1fσ)", rt_mean, rt_se,
                 ref_mean, ref_se, z);
    cr_expect_lt(rt_mean, 1.0, "row 0 sees the ceiling, not the light: %g", rt_mean);
    cr_log_info("smallpt row 0 at 256x192: rt %.4f ± %.4f, smallpt %.4f ± %.4f (%.1fσ)", rt_mean,
                rt_se, ref_mean, ref_se, z);
    pixel_stats_free(&rt);
    rt_scene_free(&scene);
}

/* Tolerance: |rt − smallpt| < K·√(σ²_rt + σ²_smallpt) for each block and
 * channel, σ the standard errors of the two block means estimated from the
 * pixels' own sample variances. 48 blocks × 3 channels = 144 comparisons:
 * at K = 5 a correct renderer fails one with probability < 1e-4; a bias of
 * a few percent in a block fails. */
#define K_SIGMA 5.0
#define WIDTH 64
#define HEIGHT 48
#define BLOCK 8
#define RT_SPP 128
#define SMALLPT_SUBSAMPLES 64 /* per sub-pixel: 256 per pixel */

typedef struct reference_image {
    double *mean, *variance; /* 3 per pixel; variance of the pixel's mean */
} reference_image;

/* Compares one region; returns the largest deviation in σ of its channels. */
static double compare_region(const pixel_stats *rt, const reference_image *ref, int x0, int y0,
                             int x1, int y1, const char *what)
{
    double mean[3], se[3], worst = 0.0, count = (double)(x1 - x0) * (y1 - y0);
    pixel_stats_region(rt, x0, y0, x1, y1, mean, se);
    for (int c = 0; c < 3; c++) {
        double sum = 0.0, variance = 0.0;
        for (int y = y0; y < y1; y++)
            for (int x = x0; x < x1; x++) {
                sum += ref->mean[3 * (y * WIDTH + x) + c];
                variance += ref->variance[3 * (y * WIDTH + x) + c];
            }
        double ref_mean = sum / count, ref_se = sqrt(variance) / count;
        double z = fabs(mean[c] - ref_mean) / sqrt(se[c] * se[c] + ref_se * ref_se);
        worst = fmax(worst, z);
        cr_expect_lt(z, K_SIGMA, "%s [%d,%d)×[%d,%d) channel %d: rt %.5f ± %.5f, smallpt %.5f ± %.5f (%.1fσ)",
                     what, x0, x1, y0, y1, c, mean[c], se[c], ref_mean, ref_se, z);
    }
    return worst;
}

Test(smallpt, converges_to_smallpts_image, .timeout = 120)
{
    rt_scene scene;
    load_smallpt(&scene, WIDTH, HEIGHT);
    pixel_stats rt;
    rt_error err;
    cr_assert(pixel_stats_render(&scene, RT_SPP, 1, &rt, &err), "%s", err.message);

    reference_image ref = {malloc(sizeof(double) * 3 * WIDTH * HEIGHT),
                           malloc(sizeof(double) * 3 * WIDTH * HEIGHT)};
    for (int y = 0; y < HEIGHT; y++)
        for (int x = 0; x < WIDTH; x++)
            smallpt_pixel(WIDTH, HEIGHT, x, y, SMALLPT_SUBSAMPLES, 7,
                          &ref.mean[3 * (y * WIDTH + x)], &ref.variance[3 * (y * WIDTH + x)]);

    double worst = compare_region(&rt, &ref, 0, 0, WIDTH, HEIGHT, "whole image");
    for (int by = 0; by < HEIGHT / BLOCK; by++)
        for (int bx = 0; bx < WIDTH / BLOCK; bx++)
            worst = fmax(worst, compare_region(&rt, &ref, bx * BLOCK, by * BLOCK,
                                               (bx + 1) * BLOCK, (by + 1) * BLOCK, "block"));
    /* Row 0, the ceiling next to the light's cap, as a row: one pixel's
     * smallpt estimate there rests on a few lucky paths that hit the cap,
     * and its sample variance cannot be trusted (rt 0.097 ± 0.015 against
     * smallpt 0.0085 ± 0.0083 at the corner). */
    worst = fmax(worst, compare_region(&rt, &ref, 0, 0, WIDTH, 1, "top row"));
    cr_log_info("smallpt: worst region %.2fσ", worst);
    free(ref.mean);
    free(ref.variance);
    pixel_stats_free(&rt);
    rt_scene_free(&scene);
}
