/* test_film.c — the film's adaptive sampling: unbiased (its image and its
 * regions agree with the uniform render within their noise, where the old
 * self-decided rule measurably does not), still adaptive (smooth pixels
 * stop early), and bit-identical for any thread count and pass split.
 *
 * The noise: the adaptive and the uniform render share their seed, so a
 * pixel's estimating samples are the uniform render's first N; the
 * per-pixel differences δ (of luminance) are independent across pixels
 * and have mean 0 when the estimator is unbiased. The image's mean δ is
 * compared with 4 standard errors, sd(δ)/√(pixels), measured on the same
 * render, each of the 16 regions' with 5.5: smallpt's regions are
 * heavy-tailed (caustic fireflies), far from the Gaussian's 6e-5 per region
 * beyond 4 se: the worst of the 16 regions in each of 54 unbiased runs (9
 * seeds × 3 targets × two sub-pixel orders of smallpt's filter,
 * 2026-12-17) was 1.2–3.8 se, and twice 4.23 and 5.12; the image mean of
 * the self-decided rule is 5.1 se too dark. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rt.h"

#define REGIONS_X 4
#define REGIONS_Y 4
#define TOLERANCE_SE 4.0
#define REGION_TOLERANCE_SE 5.5

static void load(rt_scene *scene, const char *path, int width, int height, int spp)
{
    rt_error err;
    cr_assert_eq(rt_scene_load_file(scene, path, &err), RT_OK, "%s", err.message);
    scene->width = width;
    scene->height = height;
    scene->integrator.spp = spp;
    scene->integrator.min_spp = 16;
}

static rt_renderer *make_renderer(const rt_scene *scene, int threads)
{
    rt_renderer *r;
    rt_error err;
    cr_assert_eq(rt_renderer_create(scene, threads, &r, &err), RT_OK, "%s", err.message);
    return r;
}

static double luminance(const double *rgb) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

/* Each pixel's mean luminance. */
static double *pixel_means(const rt_renderer *r, size_t n)
{
    double *out = malloc(n * sizeof *out);
    const double *sums = rt_renderer_sums(r);
    const uint32_t *counts = rt_renderer_counts(r);
    for (size_t p = 0; p < n; p++)
        out[p] = counts[p] ? luminance(&sums[3 * p]) / counts[p] : 0.0;
    return out;
}

/* The scene rendered to the end (adaptive when target_error > 0). */
static double *render_means(const rt_scene *scene, rt_render_stats *st, bool *splats)
{
    rt_renderer *r = make_renderer(scene, 2);
    rt_render_plan plan;
    rt_renderer_plan_get(r, &plan);
    *splats = plan.caustic_splats;
    rt_renderer_render(r, scene->integrator.spp);
    cr_assert(rt_renderer_done(r));
    rt_renderer_stats_get(r, st);
    double *means = pixel_means(r, (size_t)scene->width * scene->height);
    rt_renderer_free(r);
    return means;
}

typedef struct agreement {
    double image_mean;      /* of the uniform render */
    double difference, se;  /* whole image: mean δ and its standard error */
    int regions_outside;    /* regions with |mean δ| > REGION_TOLERANCE_SE · se */
    double worst_ratio;     /* max over regions of |mean δ| / se */
} agreement;

/* Mean and standard error of δ over pixels [x0, x1) × [y0, y1). */
static void region_difference(const double *a, const double *u, int width, int x0, int y0, int x1,
                              int y1, double *mean, double *se)
{
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            double d = a[(size_t)y * width + x] - u[(size_t)y * width + x];
            sum += d;
            sum2 += d * d;
            n++;
        }
    *mean = sum / n;
    double variance = fmax(0.0, (sum2 - n * *mean * *mean) / (n - 1));
    *se = sqrt(variance / n);
}

static agreement compare(const double *adaptive, const double *uniform, int width, int height)
{
    agreement g = {0};
    size_t n = (size_t)width * height;
    for (size_t p = 0; p < n; p++)
        g.image_mean += uniform[p] / n;
    region_difference(adaptive, uniform, width, 0, 0, width, height, &g.difference, &g.se);
    for (int ry = 0; ry < REGIONS_Y; ry++)
        for (int rx = 0; rx < REGIONS_X; rx++) {
            double d, se;
            region_difference(adaptive, uniform, width, rx * width / REGIONS_X,
                              ry * height / REGIONS_Y, (rx + 1) * width / REGIONS_X,
                              (ry + 1) * height / REGIONS_Y, &d, &se);
            double ratio = se > 0.0 ? fabs(d) / se : (d == 0.0 ? 0.0 : INFINITY);
            g.worst_ratio = fmax(g.worst_ratio, ratio);
            g.regions_outside += ratio > REGION_TOLERANCE_SE;
        }
    return g;
}

static bool agrees(const agreement *g)
{
    return fabs(g->difference) <= TOLERANCE_SE * g->se && g->regions_outside == 0;
}

/* The rule film.c replaced, built here on the uniform render's own
 * samples: a pixel stops at the first multiple of 8 samples n ≥ 16 at which
 * the standard error of its own mean luminance is below target × its mean
 * (floor 1e-3), and its value is that mean. Each sample's value is read as
 * the difference of the pixel's sums before and after a 1-sample pass. */
static double *self_decided_means(const rt_scene *scene, double target)
{
    size_t n = (size_t)scene->width * scene->height;
    rt_renderer *r = make_renderer(scene, 2);
    double *before = calloc(n, sizeof *before), *sum2 = calloc(n, sizeof *sum2);
    double *out = calloc(n, sizeof *out);
    bool *stopped = calloc(n, sizeof *stopped);
    for (int k = 1; k <= scene->integrator.spp; k++) {
        rt_renderer_render(r, 1);
        const double *sums = rt_renderer_sums(r);
        for (size_t p = 0; p < n; p++) {
            double total = luminance(&sums[3 * p]), sample = total - before[p];
            before[p] = total;
            sum2[p] += sample * sample;
            if (stopped[p])
                continue;
            double mean = total / k;
            out[p] = mean;
            if (k >= 16 && k % 8 == 0) {
                double variance = fmax(0.0, sum2[p] / k - mean * mean) / (k - 1);
                stopped[p] = sqrt(variance) <= target * fmax(mean, 1e-3);
            }
        }
    }
    rt_renderer_free(r);
    free(before);
    free(sum2);
    free(stopped);
    return out;
}

static void expect_unbiased(const char *path, int width, int height, int spp,
                            const double *targets, int target_count)
{
    rt_scene scene;
    load(&scene, path, width, height, spp);
    rt_render_stats uniform_stats, st;
    bool splats;
    double *uniform = render_means(&scene, &uniform_stats, &splats);
    for (int i = 0; i < target_count; i++) {
        scene.integrator.target_error = targets[i];
        double *adaptive = render_means(&scene, &st, &splats);
        agreement g = compare(adaptive, uniform, width, height);
        cr_log_info("%s %dx%d%s, target %.2f: %.2f of uniform's samples traced, mean δ %+.3f %% "
                    "± %.3f %%, worst region %.2f se",
                    path, width, height, splats ? " (light paths splatted)" : "", targets[i],
                    (double)(st.samples_total + st.deciding_samples) / uniform_stats.samples_total,
                    100 * g.difference / g.image_mean, 100 * g.se / g.image_mean, g.worst_ratio);
        cr_expect(agrees(&g),
                  "%s target %.2f: mean δ %g (se %g), %d of 16 regions beyond %g se (worst %.2f)",
                  path, targets[i], g.difference, g.se, g.regions_outside, REGION_TOLERANCE_SE,
                  g.worst_ratio);
        cr_expect_lt(st.spp_min, spp, "%s target %.2f: adaptive stopped no pixel", path,
                     targets[i]);
        free(adaptive);
    }
    free(uniform);
    rt_scene_free(&scene);
}

Test(film, adaptive_smallpt_agrees_with_uniform_in_mean_and_regions, .timeout = 300)
{
    const double targets[] = {0.2, 0.1, 0.05};
    expect_unbiased("scenes/smallpt.json", 64, 48, 128, targets, 3);
}

Test(film, adaptive_cornell_agrees_with_uniform_in_mean_and_regions, .timeout = 300)
{
    const double targets[] = {0.2, 0.1, 0.05};
    /* cornell splats its light paths: this checks their scale under
     * adaptive sampling too (film.c's total_store). */
    expect_unbiased("scenes/cornell.json", 48, 48, 128, targets, 3);
}

Test(film, the_self_decided_rule_fails_the_same_check, .timeout = 300)
{
    /* Proves the check above can fail: the old rule (stopping on the
     * pixel's own samples) is too dark by more than the tolerance. */
    rt_scene scene;
    load(&scene, "scenes/smallpt.json", 64, 48, 128);
    /* Without its light paths: the old rule's bias comes from rare bright
     * samples (a pixel that has not met one yet looks converged), which
     * smallpt's light paths have made rare (with them the old rule reads
     * within its error bars; without, −2.6 % ± 0.38 %). */
    scene.integrator.caustics = false;
    rt_render_stats st;
    bool splats;
    double *uniform = render_means(&scene, &st, &splats);
    double *old = self_decided_means(&scene, 0.2);
    agreement g = compare(old, uniform, scene.width, scene.height);
    cr_log_info("self-decided, target 0.20: mean δ %+.3f %% ± %.3f %%", 100 * g.difference / g.image_mean,
                100 * g.se / g.image_mean);
    cr_expect(!agrees(&g), "the old rule passed: mean δ %g, se %g", g.difference, g.se);
    cr_expect_lt(g.difference, -TOLERANCE_SE * g.se, "too dark, as measured on main");
    free(old);
    free(uniform);
    rt_scene_free(&scene);
}

Test(film, adaptive_is_bit_identical_for_threads_and_pass_splits)
{
    /* The stopping decisions and the deciding samples are per pixel, in
     * sample order: one thread in one pass and two threads in three give
     * the same sums, counts and splats. */
    const char *paths[] = {"scenes/cornell.json", "scenes/smallpt.json"};
    for (int s = 0; s < 2; s++) {
        rt_scene scene;
        load(&scene, paths[s], 24, 18, 64);
        scene.integrator.target_error = 0.1;
        rt_renderer *one = make_renderer(&scene, 1), *two = make_renderer(&scene, 2);
        rt_renderer_render(one, 64);
        rt_renderer_render(two, 8);
        rt_renderer_render(two, 13);
        while (!rt_renderer_done(two))
            rt_renderer_render(two, 5);
        size_t n = (size_t)scene.width * scene.height;
        cr_expect(memcmp(rt_renderer_counts(one), rt_renderer_counts(two), n * sizeof(uint32_t)) == 0,
                  "%s: counts differ", paths[s]);
        cr_expect(memcmp(rt_renderer_sums(one), rt_renderer_sums(two), n * 3 * sizeof(double)) == 0,
                  "%s: sums differ", paths[s]);
        rt_render_stats a, b;
        rt_renderer_stats_get(one, &a);
        rt_renderer_stats_get(two, &b);
        cr_expect_eq(a.deciding_samples, b.deciding_samples);
        cr_expect(a.spp_min < a.spp_max, "%s: some pixels stopped before others", paths[s]);
        rt_renderer_free(one);
        rt_renderer_free(two);
        rt_scene_free(&scene);
    }
}

Test(film, adaptive_stops_smooth_pixels_at_min_spp_and_spends_on_noisy_ones)
{
    /* cornell: the pixels that see the light's constant radiance have no
     * variance and stop at min_spp; the diffusely lit ones go on. */
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 32, 32, 256);
    scene.integrator.target_error = 0.05;
    rt_renderer *r = make_renderer(&scene, 2);
    rt_renderer_render(r, 256);
    size_t n = 32 * 32, at_min = 0, past_min = 0;
    const uint32_t *counts = rt_renderer_counts(r);
    for (size_t p = 0; p < n; p++) {
        at_min += counts[p] == 16;
        past_min += counts[p] > 64;
    }
    rt_render_stats st;
    rt_renderer_stats_get(r, &st);
    cr_expect_gt(at_min, 0, "no pixel stopped at min_spp");
    cr_expect_gt(past_min, n / 4, "only %zu pixels took more than 64 samples", past_min);
    uint64_t taken = 0;
    for (size_t p = 0; p < n; p++)
        taken += counts[p];
    cr_expect_lt(taken, 256u * n * 3 / 4, "adaptive took %llu samples",
                 (unsigned long long)taken);
    cr_expect_lt(st.deciding_samples, st.samples_total, "most samples enter the image");
    rt_renderer_free(r);
    rt_scene_free(&scene);
}
