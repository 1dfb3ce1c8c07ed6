/* kernels_avx2.c — the denoiser's two inner loops compiled for AVX2 (the
 * text is internal/nlmeans_body.h's and internal/regression_body.h's, as
 * for the baseline's kernels.c). The Makefile compiles this file alone with
 * -mavx2, which enables no FMA, so every lane rounds as the baseline's;
 * kernels.c takes these only where the CPU has AVX2, and without the flag
 * the file compiles to denoise_kernels_avx2() = NULL. */
#include "../internal/denoise.h"

#ifdef __AVX2__
#include "../internal/nlmeans_body.h"
#include "../internal/regression_body.h"

static const denoise_kernels AVX2 = {fit_window, nlmeans_window};

const denoise_kernels *denoise_kernels_avx2(void) { return &AVX2; }

#else

const denoise_kernels *denoise_kernels_avx2(void) { return NULL; }

#endif
