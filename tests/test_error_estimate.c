/* test_error_estimate.c — src/core/film/error_estimate.c: the relMSE
 * estimated from two independent halves. A noise-free image (and a
 * noise-free render) gives exactly 0; halves drawn with a known variance
 * give the known relMSE within the stated statistical tolerance; a real
 * render's estimate agrees with the spread of independent seeds, and
 * matches it within −20 %/+25 % where the denominator's stand-in is good
 * (which fails with the halves of one Sobol net, or with smallpt's filter
 * splitting the sub-pixels between the halves); the estimate does not
 * depend on the thread count. The CLI's --target-relmse and --denoise are in the tests below
 * that run $RT_BIN. */
#include <criterion/criterion.h>
#include <fcntl.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/rt.h"

/* A small deterministic generator for the synthetic halves (splitmix64). */
static uint64_t next_u64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double uniform01(uint64_t *state)
{
    return (double)(next_u64(state) >> 11) * 0x1p-53;
}

/* Box–Muller: one standard normal number. */
static double normal(uint64_t *state)
{
    double u = uniform01(state), v = uniform01(state);
    return sqrt(-2.0 * log(1.0 - u)) * cos(6.283185307179586 * v);
}

Test(error_estimate, noise_free_image_is_exactly_zero)
{
    enum { W = 17, H = 9 };
    float a[W * H * 3], per_pixel[W * H];
    for (int i = 0; i < W * H * 3; i++)
        a[i] = (float)(i % 7) * 0.37f + (i % 3 == 0 ? 1e4f : 0.0f);
    cr_assert_eq(rt_estimate_relmse(a, a, NULL, W, H, per_pixel), 0.0);
    for (int p = 0; p < W * H; p++)
        cr_assert_eq(per_pixel[p], 0.0f, "pixel %d", p);
}

Test(error_estimate, bad_arguments_give_minus_one)
{
    float a[3] = {1, 2, 3};
    cr_assert_eq(rt_estimate_relmse(NULL, a, NULL, 1, 1, NULL), -1.0);
    cr_assert_eq(rt_estimate_relmse(a, a, NULL, 0, 1, NULL), -1.0);
}

/* The images of a synthetic test, n floats each: the two halves and the
 * `denoised` stand-in (unused by some). */
typedef struct synthetic {
    float *a, *b, *standin;
} synthetic;

static synthetic synthetic_alloc(size_t n)
{
    synthetic s = {malloc(n * sizeof(float)), malloc(n * sizeof(float)), malloc(n * sizeof(float))};
    cr_assert(s.a && s.b && s.standin);
    return s;
}

static void synthetic_free(synthetic *s)
{
    free(s->a);
    free(s->b);
    free(s->standin);
}

/* One channel of a synthetic pixel: its two halves, its stand-in and its
 * term of the true relMSE. */
typedef struct synthetic_channel {
    double half[2], standin, truth;
} synthetic_channel;

typedef synthetic_channel (*synthetic_pixel)(int px, int py, uint64_t *state);

/* Fills width×height RGB images channel by channel from `pixel`, drawing
 * from one random state seeded with `seed`; returns the image's true
 * relMSE, the mean of the channels' terms. */
static double synthetic_fill(synthetic *im, int width, int height, uint64_t seed,
                             synthetic_pixel pixel)
{
    uint64_t state = seed;
    double truth = 0.0;
    for (int py = 0; py < height; py++)
        for (int px = 0; px < width; px++)
            for (int c = 0; c < 3; c++) {
                size_t i = 3 * ((size_t)py * width + px) + c;
                synthetic_channel ch = pixel(px, py, &state);
                im->a[i] = (float)ch.half[0];
                im->b[i] = (float)ch.half[1];
                im->standin[i] = (float)ch.standin;
                truth += ch.truth;
            }
    return truth / (3.0 * width * height);
}

/* Halves a = y + e_a, b = y + e_b with e ~ N(0, s²) independent: the pixel
 * value m = (a+b)/2 has Var(m) = s²/2, so the true relMSE is
 * (s²/2)/(y² + 1e-2). With s ≪ y the estimator's denominator a·b is y² to
 * O(s), and (a−b)²/4 averages to s²/2 with a relative standard deviation
 * of sqrt(2/N) over N independent channels: N = 3·256² gives 0.3 %; the
 * test allows 2 % (over six standard deviations). */
Test(error_estimate, known_variance_is_recovered)
{
    enum { W = 256, H = 256 };
    const size_t n = (size_t)W * H * 3;
    synthetic im = synthetic_alloc(n);
    float *a = im.a, *b = im.b;
    uint64_t state = 12345;
    const double y = 0.8, s = 0.01;
    for (size_t i = 0; i < n; i++) {
        a[i] = (float)(y + s * normal(&state));
        b[i] = (float)(y + s * normal(&state));
    }
    double expected = 0.5 * s * s / (y * y + 1e-2);
    double got = rt_estimate_relmse(a, b, NULL, W, H, NULL);
    cr_assert(fabs(got / expected - 1.0) < 0.02, "estimated %g, expected %g", got, expected);
    synthetic_free(&im);
}

/* At low counts, pixels are dominated by fireflies: each half is the mean
 * of k samples that are 0 with probability 1−q and 1/q with probability q
 * (a pixel that sees a small bright light now and then; its value y = 1).
 * The true relMSE of m (2k samples) is (1−q)/(q·2k)/(1 + ε). Every pixel
 * has the same y. The estimate must not hide the noise (never below 0.7 of
 * the truth), and is within ±30 % once a pixel's neighbours have seen a
 * few hits (q·16k ≥ 8). Measured with the other stand-ins for y (error_estimate.c):
 * the pixel's own value² gives 0.04–1.37 of the truth here, the halves'
 * product 40–100×, the 3×3 mean including the pixel 0.95–1.18 here but
 * 0.42 on cornell at 4 spp. */
static void firefly_halves(float *a, float *b, size_t n, double q, int k, uint64_t seed)
{
    uint64_t state = seed;
    for (size_t i = 0; i < n; i++) {
        double sa = 0.0, sb = 0.0;
        for (int j = 0; j < k; j++) {
            sa += uniform01(&state) < q ? 1.0 / q : 0.0;
            sb += uniform01(&state) < q ? 1.0 / q : 0.0;
        }
        a[i] = (float)(sa / k);
        b[i] = (float)(sb / k);
    }
}

/* The true relMSE of such a pixel's m, 2k samples. */
static double firefly_truth(double q, int k)
{
    return (1.0 - q) / (q * 2.0 * k) / (1.0 + 1e-2);
}

static double firefly_ratio(double q, int k, uint64_t seed)
{
    enum { W = 256, H = 256 };
    const size_t n = (size_t)W * H * 3;
    synthetic im = synthetic_alloc(n);
    float *a = im.a, *b = im.b;
    firefly_halves(a, b, n, q, k, seed);
    double expected = firefly_truth(q, k);
    double got = rt_estimate_relmse(a, b, NULL, W, H, NULL);
    synthetic_free(&im);
    return got / expected;
}

Test(error_estimate, fireflies_do_not_hide_their_noise)
{
    static const struct {
        double q;
        int k;
        double hi;
    } cases[] = {{0.05, 2, 40.0}, {0.05, 8, 3.0}, {0.25, 8, 1.3}, {0.5, 32, 1.3}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        double ratio = firefly_ratio(cases[i].q, cases[i].k, 777 + i);
        cr_expect(ratio > 0.7 && ratio < cases[i].hi,
                  "q %.2f, %d samples per half: estimate/true %.3f (allowed 0.7..%g)",
                  cases[i].q, cases[i].k, ratio, cases[i].hi);
    }
}

/* Blocks of 8×8 pixels, bright (y = 10, a light) and dark (y = 0.05) in a
 * checkerboard; each half is y + e with e ~ N(0, (0.1·y)²). A bright pixel
 * on a block's edge has dark neighbours, so the neighbours' mean reads it
 * too dark and the estimate high (measured 1.48× the truth over the
 * image), and a dark one next to bright blocks too bright. With the true
 * image as the `denoised` stand-in, the stand-in is the true value except
 * where a pixel's own value is over twice it (none here), plus the
 * neighbours' residual m − y where positive, which is noise here and tops
 * up the dark pixels beside the bright blocks: measured 0.950 (0.985
 * without the residual; taking the larger of the two everywhere, an
 * earlier rule: 0.906). Bounds:
 * above 1.3, and [0.94, 1.01] (the noise of the mean over 64²×3 channels is
 * 0.3 %). */
static synthetic_channel checkerboard_pixel(int px, int py, uint64_t *state)
{
    enum { B = 8 };
    double y = ((px / B + py / B) & 1) ? 10.0 : 0.05, s = 0.1 * y;
    synthetic_channel ch = {.standin = y, .truth = 0.5 * s * s / (y * y + 1e-2)};
    for (int h = 0; h < 2; h++)
        ch.half[h] = y + s * normal(state);
    return ch;
}

Test(error_estimate, denoised_standin_keeps_the_edges_of_lights)
{
    enum { W = 64, H = 64 };
    synthetic im = synthetic_alloc((size_t)W * H * 3);
    double truth = synthetic_fill(&im, W, H, 4242, checkerboard_pixel);
    double neighbours = rt_estimate_relmse(im.a, im.b, NULL, W, H, NULL) / truth;
    double standin = rt_estimate_relmse(im.a, im.b, im.standin, W, H, NULL) / truth;
    cr_log_info("estimate/true: neighbours alone %.3f, with the true image %.3f", neighbours,
                standin);
    cr_expect_gt(neighbours, 1.3);
    cr_expect(standin > 0.94 && standin < 1.01, "with the true image as stand-in: %.3f", standin);
    synthetic_free(&im);
}

/* Every pixel sees a small bright light now and then (y = 1, each sample
 * 0 or 1/q with probability q = 1/4, 8 samples per half, as in
 * firefly_ratio), and the `denoised` stand-in has cut the light's paths:
 * 0.1 everywhere, the rest moved away. D alone would read
 * (1 + ε)/(0.1² + ε) = 50× the truth. What the denoiser took from the 24
 * neighbours within 2 pixels, m − D = 0.9 on average (±0.09), tops the
 * stand-in up to y without the pixel's own samples (the second-order term
 * of 1/s² over that ±9 % is +2.5 %); where the pixel was cut (m > 2D) and
 * its 8 neighbours are brighter than D by more than one of their standard
 * deviations, their mean is the stand-in: measured 1.068 (1.016 while
 * that took neighbours brighter by at most 3 of them). Bounds [0.9, 1.15];
 * the noise of the mean over 64²×3 channels is under 1 %. */
Test(error_estimate, denoised_standin_gets_back_what_was_cut_from_the_neighbours)
{
    enum { W = 64, H = 64, K = 8 };
    const size_t n = (size_t)W * H * 3;
    const double q = 0.25;
    synthetic im = synthetic_alloc(n);
    float *a = im.a, *b = im.b, *cut = im.standin;
    firefly_halves(a, b, n, q, K, 31337);
    for (size_t i = 0; i < n; i++)
        cut[i] = 0.1f;
    double ratio = rt_estimate_relmse(a, b, cut, W, H, NULL) / firefly_truth(q, K);
    cr_log_info("estimate/true with a stand-in that cut 90 %% of each pixel: %.3f", ratio);
    cr_expect(ratio > 0.9 && ratio < 1.15, "estimate/true %.3f (allowed 0.9..1.15)", ratio);
    synthetic_free(&im);
}

/* A channel of the rims test's image: the light's cell is RIM_GRID pixels,
 * the light at 4..7 in x and y, its rim at 3 and 8. */
enum { RIM_GRID = 12, RIM_LIGHT = 4, RIM_SAMPLES = 8 };
#define RIM_RADIANCE 10.0
#define RIM_FLOOR 0.05

static synthetic_channel rim_pixel(int px, int py, uint64_t *state)
{
    int cx = px % RIM_GRID, cy = py % RIM_GRID;
    bool in_x = cx >= 4 && cx < 4 + RIM_LIGHT, in_y = cy >= 4 && cy < 4 + RIM_LIGHT;
    bool rim_x = cx == 3 || cx == 4 + RIM_LIGHT, rim_y = cy == 3 || cy == 4 + RIM_LIGHT;
    double p = in_x && in_y                         ? 1.0
               : (in_x && rim_y) || (rim_x && in_y) ? 0.5
               : rim_x && rim_y                     ? 0.25
                                                    : 0.0;
    synthetic_channel ch = {.standin = p == 1.0 ? RIM_RADIANCE : RIM_FLOOR};
    if (p == 0.0) {
        double y = RIM_FLOOR;
        for (int h = 0; h < 2; h++)
            ch.half[h] = y * (1.0 + 0.1 * normal(state));
        ch.truth = 0.5 * (0.1 * y) * (0.1 * y) / (y * y + 1e-2);
        return ch;
    }
    double y = p * RIM_RADIANCE;
    for (int h = 0; h < 2; h++) {
        int hits = 0;
        for (int k = 0; k < RIM_SAMPLES; k++)
            hits += uniform01(state) < p;
        ch.half[h] = RIM_RADIANCE * hits / RIM_SAMPLES;
    }
    ch.truth = p * (1.0 - p) * RIM_RADIANCE * RIM_RADIANCE / (2.0 * RIM_SAMPLES) / (y * y + 1e-2);
    return ch;
}

/* Lights of radiance L = 10, 4×4 pixels each on a 12-pixel grid over a
 * dark floor (y = 0.05, 10 % noise), each with a rim one pixel wide that
 * it covers in part: a rim sample is L with probability 1/2 (1/4 at the
 * rim's corners), else 0, 8 samples per half. The `denoised` stand-in
 * has cut the rims to the floor's value, as the denoiser cuts a light's
 * edge that one half saw and the other hardly did (lights.json at 16 spp,
 * bench/README.md "Lights against a 32768-spp reference"). Such a pixel
 * was cut (m > 2D) and its 8 neighbours, part light, are above D by more
 * than one of their standard deviations, so the stand-in is their mean.
 * D alone would read the rims 2000× (their y² = 25 against 0.05² + ε);
 * the rule before 2026-12-18 16:30 UTC, which took D plus the neighbours'
 * residual where the neighbours were above D by more than 3 standard
 * deviations, read 16.1×. Measured 1.138: a rim pixel beside a corner has
 * the corner among its neighbours and its stand-in 6 % low. Bounds
 * [1.0, 1.3]: the noise of the rims' (a − b)² over their 1500 channels
 * is about 4 %. */
Test(error_estimate, denoised_standin_reads_the_rims_of_lights_it_cut)
{
    enum { W = 60, H = 60 };
    synthetic im = synthetic_alloc((size_t)W * H * 3);
    double truth = synthetic_fill(&im, W, H, 2718, rim_pixel);
    double ratio = rt_estimate_relmse(im.a, im.b, im.standin, W, H, NULL) / truth;
    cr_log_info("estimate/true with the rims cut: %.3f", ratio);
    cr_expect(ratio > 1.0 && ratio < 1.3, "estimate/true %.3f (allowed 1.0..1.3)", ratio);
    synthetic_free(&im);
}

/* ------------------------------------------------------------ real renders */

#define HALVES (RT_AOV_BIT(RT_AOV_HALF_EVEN) | RT_AOV_BIT(RT_AOV_HALF_ODD))

static void load(rt_scene *scene, const char *path, int width, int height)
{
    rt_error err;
    cr_assert_eq(rt_scene_load_file(scene, path, &err), RT_OK, "%s", err.message);
    scene->width = width;
    scene->height = height;
}

static rt_renderer *render_aovs(const rt_scene *scene, int threads, int spp, unsigned aovs)
{
    rt_renderer *r = NULL;
    rt_error err;
    cr_assert_eq(rt_renderer_create(scene, threads, &r, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_set_aovs(r, aovs, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_render(r, spp), RT_OK);
    return r;
}

static rt_renderer *render(const rt_scene *scene, int threads, int spp)
{
    return render_aovs(scene, threads, spp, HALVES);
}

/* The renderer's estimate with its own denoised image as the stand-in, as
 * `rt render` makes it (src/cli/progress.c). */
static double estimate_with_denoised(const rt_renderer *r)
{
    int width, height;
    rt_renderer_size(r, &width, &height);
    float *denoised = malloc(3 * (size_t)width * height * sizeof *denoised);
    rt_error err;
    cr_assert_not_null(denoised);
    /* As `rt render` makes its stand-in (src/cli/progress.c). */
    float *image = malloc(3 * (size_t)width * height * sizeof *image);
    cr_assert_not_null(image);
    rt_denoise_options standin = {.standin = denoised};
    cr_assert_eq(rt_renderer_denoise(r, &standin, image, &err), RT_OK, "%s", err.message);
    double estimate = rt_renderer_estimate_relmse(r, denoised);
    free(image);
    free(denoised);
    return estimate;
}

Test(error_estimate, needs_the_halves)
{
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 8, 8);
    rt_renderer *r = NULL;
    rt_error err;
    cr_assert_eq(rt_renderer_create(&scene, 1, &r, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_render(r, 2), RT_OK);
    cr_expect_eq(rt_renderer_estimate_relmse(r, NULL), -1.0, "no halves asked for");
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

/* One sample per pixel leaves the odd half empty: no estimate yet. */
Test(error_estimate, one_sample_has_no_estimate)
{
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 8, 8);
    rt_renderer *r = render(&scene, 1, 1);
    cr_expect_eq(rt_renderer_estimate_relmse(r, NULL), -1.0);
    cr_assert_eq(rt_renderer_render(r, 1), RT_OK);
    cr_expect_gt(rt_renderer_estimate_relmse(r, NULL), 0.0);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

/* A render with no noise has an estimate of exactly 0: every camera ray
 * of an empty scene sees the background, whichever sub-pixel it aims at. */
Test(error_estimate, noise_free_render_is_exactly_zero)
{
    static const char json[] = "{\"integrator\": {\"type\": \"path\", \"spp\": 16},"
                               " \"background\": [0.7, 0.2, 0.05], \"objects\": []}";
    rt_scene scene;
    rt_error err;
    cr_assert_eq(rt_scene_load_string(&scene, json, strlen(json), "empty.json", &err), RT_OK,
                 "%s", err.message);
    scene.width = 12;
    scene.height = 8;
    rt_renderer *r = render(&scene, 2, 16);
    cr_expect_eq(rt_renderer_estimate_relmse(r, NULL), 0.0);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}

/* The estimate is a function of the samples only: any thread count gives
 * the same bits. */
Test(error_estimate, deterministic_for_any_thread_count)
{
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 24, 16);
    rt_renderer *one = render(&scene, 1, 8), *two = render(&scene, 2, 8),
                *four = render(&scene, 4, 8);
    double e1 = rt_renderer_estimate_relmse(one, NULL);
    cr_assert_gt(e1, 0.0);
    cr_expect_eq(e1, rt_renderer_estimate_relmse(two, NULL));
    cr_expect_eq(e1, rt_renderer_estimate_relmse(four, NULL));
    rt_renderer_free(one);
    rt_renderer_free(two);
    rt_renderer_free(four);
    rt_scene_free(&scene);
}

/* The estimate of one render against the spread of SEEDS renders that
 * differ only in their seed (independent Owen scrambles): per pixel and
 * channel the seeds' sample variance s² is the true variance of a render,
 * divided by the seeds' mean² + 1e-2 (the mean of SEEDS renders: nearly
 * the true value). The estimates are averaged over the same SEEDS renders.
 * Returns estimate / truth. */
static double estimate_over_seeds(const char *path, int width, int height, int spp,
                                  bool denoised)
{
    enum { SEEDS = 16 };
    const size_t n = (size_t)width * height * 3;
    rt_scene scene;
    load(&scene, path, width, height);
    double *sum = calloc(n, sizeof *sum), *sum2 = calloc(n, sizeof *sum2);
    float *rgb = malloc(n * sizeof *rgb);
    cr_assert(sum && sum2 && rgb);
    double estimate = 0.0;
    for (int k = 0; k < SEEDS; k++) {
        scene.integrator.seed = 1000u + (uint32_t)k;
        rt_renderer *r = render_aovs(&scene, 0, spp, denoised ? RT_DENOISE_AOVS : HALVES);
        estimate += (denoised ? estimate_with_denoised(r) : rt_renderer_estimate_relmse(r, NULL)) / SEEDS;
        rt_renderer_copy_radiance(r, rgb);
        for (size_t i = 0; i < n; i++) {
            sum[i] += rgb[i];
            sum2[i] += (double)rgb[i] * rgb[i];
        }
        rt_renderer_free(r);
    }
    double spread = 0.0;
    for (size_t i = 0; i < n; i++) {
        double mean = sum[i] / SEEDS;
        double variance = fmax(sum2[i] - SEEDS * mean * mean, 0.0) / (SEEDS - 1);
        spread += variance / (mean * mean + 1e-2);
    }
    spread /= (double)n;
    cr_log_info("%s %d×%d at %d spp%s: estimated relMSE %.4e, the seeds' spread %.4e (ratio %.3f)",
                path, width, height, spp, denoised ? " (denoised stand-in)" : "", estimate,
                spread, estimate / spread);
    free(sum);
    free(sum2);
    free(rgb);
    rt_scene_free(&scene);
    return estimate / spread;
}

static void expect_estimate_matches_seeds(const char *path, int width, int height, int spp,
                                          double lo, double hi)
{
    double ratio = estimate_over_seeds(path, width, height, spp, false);
    cr_expect(ratio > lo && ratio < hi, "%s at %d spp: estimate / true relMSE %.3f (allowed %g..%g)",
              path, spp, ratio, lo, hi);
}

static void expect_denoised_standin_matches_seeds(const char *path, int width, int height,
                                                  int spp, double lo, double hi)
{
    double ratio = estimate_over_seeds(path, width, height, spp, true);
    cr_expect(ratio > lo && ratio < hi,
              "%s at %d spp, denoised stand-in: estimate / true relMSE %.3f (allowed %g..%g)",
              path, spp, ratio, lo, hi);
}

/* At 8 spp the estimate is high: its stand-in for the true value, the 8
 * neighbours' mean, is usually below the mean where the neighbours are
 * themselves heavy-tailed (the light's image in cornell's glass ball,
 * README "Error estimate"), and the seeds' spread, a sample variance of
 * heavy-tailed renders, is usually below its expectation: measured 2.20
 * (cornell) and 1.46 (smallpt) here, where bench_estimate against
 * references reads 1.26 and 1.04; the test bounds it to [0.7, 2.5]. At 64
 * spp the issue's ±30 % holds (1.10, 1.00). Fireflies make both sides
 * heavy-tailed: with 16 seeds of 96×72×3 channels the measured ratio moves
 * by ±10 % between seed sets. */
Test(error_estimate, agrees_with_the_spread_of_seeds, .timeout = 300)
{
    expect_estimate_matches_seeds("scenes/cornell.json", 96, 72, 8, 0.7, 2.5);
    expect_estimate_matches_seeds("scenes/cornell.json", 96, 72, 64, 0.7, 1.3);
    expect_estimate_matches_seeds("scenes/smallpt.json", 96, 72, 8, 0.7, 2.5);
    expect_estimate_matches_seeds("scenes/smallpt.json", 96, 72, 64, 0.7, 1.3);
}

/* With the render denoised as the stand-in for the true value (what `rt
 * render` shows: error_estimate.c standin), the estimate matches the
 * seeds' spread within ±30 % at 64 spp: measured 1.066 on cornell and
 * 0.961 on smallpt (1.104 and 0.985 before the neighbours' residual; the
 * neighbours alone 1.078, 0.964). At 8 spp the
 * seeds' spread itself reads low (see above): cornell 1.99 with the
 * stand-in, 2.20 without, too close to test. What the stand-in corrects is
 * tested exactly on synthetic halves (denoised_standin_keeps_the_edges_of_lights)
 * and against references by bench_estimate (bench/README.md "Error estimate"). */
Test(error_estimate, denoised_standin_agrees_with_the_spread_of_seeds, .timeout = 300)
{
    expect_denoised_standin_matches_seeds("scenes/cornell.json", 96, 72, 64, 0.7, 1.3);
    expect_denoised_standin_matches_seeds("scenes/smallpt.json", 96, 72, 64, 0.7, 1.3);
}

/* Where the stand-in for the true value is good (smooth diffuse shading,
 * no lights in view: the bunny), the estimate is the true relMSE within
 * −20 %/+25 % at 64 and 256 spp (measured 0.96 and 0.97), because the even
 * and the odd halves are independent estimates of the pixel (sampler.c).
 * With halves taken from one Sobol net (the sampler before 9708d1e) they
 * are anti-correlated: 1.64 and 1.70 here. Smallpt's filter picks its 2×2
 * sub-pixel from each half's own filter numbers (render.c); when the even
 * samples took the left column and the odd the right, each half estimated
 * its own column and the estimate read 10.5× the truth at 24×18 (large
 * pixels), 256 spp. */
Test(error_estimate, matches_the_true_relmse_with_independent_halves, .timeout = 300)
{
    expect_estimate_matches_seeds("scenes/bunny.json", 48, 48, 64, 0.8, 1.25);
    expect_estimate_matches_seeds("scenes/bunny.json", 32, 32, 256, 0.8, 1.25);
    expect_estimate_matches_seeds("scenes/smallpt.json", 24, 18, 256, 0.8, 1.25);
}

/* ------------------------------------------------------------ rt render */

static const char *rt_bin(void)
{
    const char *bin = getenv("RT_BIN");
    if (!bin || !*bin)
        cr_skip_test("RT_BIN is not set (run through `make test-unit`)");
    return bin;
}

/* Runs $RT_BIN with args; its stderr into err (NUL-terminated). */
static int run_rt(const char *const *args, char *err, size_t size)
{
    char log[] = "/tmp/rt-test-estimate-XXXXXX";
    int fd = mkstemp(log);
    cr_assert_geq(fd, 0);
    const char *argv[24] = {rt_bin()};
    for (int i = 0; args[i] && i < 22; i++)
        argv[i + 1] = args[i];
    fflush(NULL);
    pid_t pid = fork();
    cr_assert_neq(pid, -1);
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        if (dup2(fd, 2) < 0 || devnull < 0 || dup2(devnull, 1) < 0)
            _exit(127);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    int wstatus;
    cr_assert_eq(waitpid(pid, &wstatus, 0), pid);
    ssize_t got = pread(fd, err, size - 1, 0);
    err[got > 0 ? got : 0] = '\0';
    close(fd);
    unlink(log);
    return WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
}

Test(error_estimate_cli, bad_target_relmse_exits_2)
{
    static const char *const bad[] = {"0", "-1", "nan", "inf", "lots", "2", "1e-3x", ""};
    char out[] = "/tmp/rt-test-estimate-out-XXXXXX.png";
    int fd = mkstemps(out, 4);
    cr_assert_geq(fd, 0);
    close(fd);
    unlink(out);
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        char err[4096];
        int status = run_rt((const char *const[]){"render", "scenes/cornell.json", "-o", out,
                                                  "--width", "8", "--height", "8",
                                                  "--target-relmse", bad[i], NULL},
                            err, sizeof err);
        cr_expect_eq(status, 2, "--target-relmse '%s': exit %d", bad[i], status);
        cr_expect_not_null(strstr(err, "--target-relmse"), "'%s': %s", bad[i], err);
        cr_expect_eq(strchr(err, '\n'), err + strlen(err) - 1, "not one line: %s", err);
        cr_expect_neq(access(out, F_OK), 0, "'%s' wrote an image", bad[i]);
    }
    char err[4096];
    int status = run_rt((const char *const[]){"render", "scenes/cornell.json", "-o", out,
                                              "--denoise=yes", NULL},
                        err, sizeof err);
    cr_expect_eq(status, 2, "--denoise=yes: exit %d", status);
    cr_expect_neq(access(out, F_OK), 0);
}

/* Renders scenes/cornell.json with `options` (NULL-ended) into a scratch
 * PFM, removed afterwards; rt's stderr into err. */
static int render_cornell(const char *const *options, char *err, size_t size)
{
    char out[] = "/tmp/rt-test-estimate-out-XXXXXX.pfm";
    int fd = mkstemps(out, 4);
    cr_assert_geq(fd, 0);
    close(fd);
    const char *args[24] = {"render", "scenes/cornell.json", "-o", out};
    for (int i = 0; options[i] && i < 19; i++)
        args[4 + i] = options[i];
    int status = run_rt(args, err, size);
    unlink(out);
    return status;
}

/* A loose target stops the render long before its cap, and --stats says
 * the estimate it stopped at is below the target. */
Test(error_estimate_cli, target_relmse_stops_early, .timeout = 120)
{
    char err[4096];
    int status = render_cornell((const char *const[]){"--width", "32", "--height", "24", "--spp",
                                                      "4096", "--target-relmse", "0.02",
                                                      "--stats", NULL},
                                err, sizeof err);
    cr_assert_eq(status, 0, "%s", err);
    const char *stats = strstr(err, "stats: 32×24, ");
    const char *line = strstr(err, "estimated relMSE: ");
    cr_assert(stats && line, "%s", err);
    int lo = 0, hi = 0;
    double estimate = 0.0;
    cr_assert_eq(sscanf(stats, "stats: 32×24, %d..%d spp", &lo, &hi), 2, "%s", stats);
    cr_assert_eq(sscanf(line, "estimated relMSE: %lf raw", &estimate), 1, "%s", line);
    cr_expect_lt(hi, 4096, "stopped at %d spp", hi);
    cr_expect_gt(estimate, 0.0);
    cr_expect_lt(estimate, 0.02, "%s", line);
    cr_expect_not_null(strstr(line, "reached"), "%s", line);
    cr_expect_null(strstr(line, "not reached"), "%s", line);
}

/* The estimate --stats prints is the core's with the render denoised as
 * its stand-in: at --spp 7 the passes are 1, 2 and 4 samples, the stand-in
 * is made at 7 (the first count ≥ 4), and the same render made here in one
 * call (the same samples) gives the same number to the 5 digits printed;
 * the neighbours alone give another (seed 4: 0.109 against 0.0416; with
 * seed 5, the test's seed before the neighbours' residual, the two came
 * within 0.7 % of each other). */
Test(error_estimate_cli, stats_estimate_uses_the_denoised_standin, .timeout = 120)
{
    char err[4096];
    int status = render_cornell((const char *const[]){"--width", "48", "--height", "36", "--spp",
                                                      "7", "--seed", "4", "--stats", "-q", NULL},
                                err, sizeof err);
    cr_assert_eq(status, 0, "%s", err);
    const char *line = strstr(err, "estimated relMSE: ");
    double printed = 0.0;
    cr_assert(line && sscanf(line, "estimated relMSE: %lf raw", &printed) == 1, "%s", err);

    rt_scene scene;
    load(&scene, "scenes/cornell.json", 48, 36);
    scene.integrator.seed = 4;
    rt_renderer *r = render_aovs(&scene, 0, 7, RT_DENOISE_AOVS);
    double expected = estimate_with_denoised(r), neighbours = rt_renderer_estimate_relmse(r, NULL);
    cr_expect(fabs(printed / expected - 1.0) < 1e-4, "printed %.6g, the core's %.6g", printed,
              expected);
    cr_expect(fabs(neighbours / expected - 1.0) > 1e-2, "the neighbours alone: %.6g", neighbours);
    rt_renderer_free(r);
    rt_scene_free(&scene);
}
