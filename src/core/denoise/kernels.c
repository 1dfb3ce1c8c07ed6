/* kernels.c — the denoiser's two inner loops, the NL-means window
 * (internal/nlmeans_body.h) and the regression's sums
 * (internal/regression_body.h), for the baseline instruction set, and the
 * choice between them and kernels_avx2.c's (internal/denoise.h). */
#include "../internal/nlmeans_body.h"
#include "../internal/regression_body.h"

static const denoise_kernels BASELINE = {fit_window, nlmeans_window};

const denoise_kernels *denoise_kernels_baseline(void) { return &BASELINE; }

/* AVX2's where this build has it and the CPU runs it, else the baseline. */
static const denoise_kernels *best_kernels(void)
{
#if defined(__x86_64__) && defined(__GNUC__)
    const denoise_kernels *avx2 = denoise_kernels_avx2();
    if (avx2 && __builtin_cpu_supports("avx2"))
        return avx2;
#endif
    return &BASELINE;
}

void denoise_nlmeans_window(const denoise_plane *plane, int cx, int cy, float *distance)
{
    best_kernels()->nlmeans_window(plane, cx, cy, distance);
}

void denoise_fit(const float *features, int width, int height, int cx, int cy, int fits,
                 const float *const *color, const float (*weight)[DENOISE_WINDOW], float *beta)
{
    best_kernels()->fit(features, width, height, cx, cy, fits, color, weight, beta);
}
