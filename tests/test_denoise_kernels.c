/* test_denoise_kernels.c — the denoiser's inner loops compiled for AVX2
 * (denoise/kernels_avx2.c) against the baseline's (denoise/kernels.c), bit
 * for bit: the NL-means distances of whole windows, at the image's corners
 * and edges too (clamped patches, pixels outside), on colours with zero and
 * unequal variances; and the fits' coefficients for six fits of two
 * colours, with weights of 0, below the cut-off and up to 1. A difference
 * means a lane rounds otherwise than the baseline (an FMA, another order),
 * and the denoised image would depend on the CPU. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal/denoise.h"

enum { W = 37, H = 29 };

static uint64_t rng_state = 0x2545F4914F6CDD1Du;

static float uniform01(void)
{
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (float)(rng_state >> 40) * 0x1p-24f;
}

/* The AVX2 kernels, or NULL (and the test skips) where the build or the
 * CPU has none. */
static const denoise_kernels *avx2_kernels(void)
{
    const denoise_kernels *k = denoise_kernels_avx2();
#if defined(__x86_64__) && defined(__GNUC__)
    return k && __builtin_cpu_supports("avx2") ? k : NULL;
#else
    return NULL;
#endif
}

/* Colours of a bright and a dark region with noise; variances of 0 on a
 * tenth of the pixels, else up to the value². */
static void random_plane(float *color, float *variance)
{
    for (int i = 0; i < 3 * W * H; i++) {
        float base = (i / 3) % W < W / 2 ? 4.0f : 0.1f;
        color[i] = base * (0.5f + uniform01());
        variance[i] = uniform01() < 0.1f ? 0.0f : color[i] * color[i] * uniform01();
    }
}

Test(denoise_kernels, nlmeans_distances_are_the_baselines)
{
    const denoise_kernels *avx2 = avx2_kernels();
    if (!avx2)
        cr_skip_test("no AVX2 in this build or on this CPU (the baseline runs)");
    float *color = malloc(sizeof(float) * 3 * W * H), *variance = malloc(sizeof(float) * 3 * W * H);
    cr_assert(color && variance);
    random_plane(color, variance);
    denoise_plane plane = {W, H, color, variance};
    const int xs[] = {0, 1, 5, W / 2, W - 2, W - 1}, ys[] = {0, 2, H / 2, H - 1};
    int finite = 0;
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++)
        for (size_t j = 0; j < sizeof ys / sizeof ys[0]; j++) {
            float a[DENOISE_WINDOW], b[DENOISE_WINDOW];
            denoise_kernels_baseline()->nlmeans_window(&plane, xs[i], ys[j], a);
            avx2->nlmeans_window(&plane, xs[i], ys[j], b);
            cr_assert(memcmp(a, b, sizeof a) == 0, "centre (%d, %d): the distances differ", xs[i], ys[j]);
            for (int k = 0; k < DENOISE_WINDOW; k++)
                finite += isfinite(a[k]);
        }
    cr_assert_gt(finite, 0);
    free(color);
    free(variance);
}

Test(denoise_kernels, fits_are_the_baselines)
{
    const denoise_kernels *avx2 = avx2_kernels();
    if (!avx2)
        cr_skip_test("no AVX2 in this build or on this CPU (the baseline runs)");
    float *features = malloc(sizeof(float) * DENOISE_FEATURES * W * H);
    float *half[2] = {malloc(sizeof(float) * 3 * W * H), malloc(sizeof(float) * 3 * W * H)};
    cr_assert(features && half[0] && half[1]);
    for (int i = 0; i < DENOISE_FEATURES * W * H; i++)
        features[i] = uniform01();
    for (int h = 0; h < 2; h++)
        for (int i = 0; i < 3 * W * H; i++)
            half[h][i] = 10.0f * uniform01();
    /* Six fits as the first pass makes them: two colours, three weights each. */
    const float *color[DENOISE_MAX_FITS];
    static float weight[DENOISE_MAX_FITS][DENOISE_WINDOW];
    for (int f = 0; f < DENOISE_MAX_FITS; f++) {
        color[f] = half[f / 3];
        for (int k = 0; k < DENOISE_WINDOW; k++) {
            float u = uniform01();
            weight[f][k] = u < 0.1f ? 0.0f : u < 0.2f ? 1e-5f : u;
        }
        weight[f][DENOISE_WINDOW / 2] = 1.0f; /* the centre's own weight */
    }
    const int xs[] = {0, 3, W / 2, W - 1}, ys[] = {0, H / 2, H - 1};
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++)
        for (size_t j = 0; j < sizeof ys / sizeof ys[0]; j++) {
            float a[DENOISE_MAX_FITS * DENOISE_BETA], b[DENOISE_MAX_FITS * DENOISE_BETA];
            denoise_kernels_baseline()->fit(features, W, H, xs[i], ys[j], DENOISE_MAX_FITS, color,
                                            (const float(*)[DENOISE_WINDOW])weight, a);
            avx2->fit(features, W, H, xs[i], ys[j], DENOISE_MAX_FITS, color,
                      (const float(*)[DENOISE_WINDOW])weight, b);
            cr_assert(memcmp(a, b, sizeof a) == 0, "centre (%d, %d): the fits differ", xs[i], ys[j]);
        }
    free(features);
    free(half[0]);
    free(half[1]);
}
