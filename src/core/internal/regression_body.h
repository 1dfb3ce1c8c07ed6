/* regression_body.h — the window's sums of the normal equations of NFOR's
 * weighted first-order regression (denoise/regression.c has the maths and
 * the solve), included by denoise/kernels.c for the baseline instruction set
 * and by denoise/kernels_avx2.c for AVX2 (internal/denoise.h says why both
 * give the same sums). */
#ifndef RT_REGRESSION_BODY_H
#define RT_REGRESSION_BODY_H

#include <stdbool.h>
#include <string.h>

#include "denoise.h"

#define WEIGHT_CUTOFF 1e-4f /* below this a pixel changes the fit by less than float rounding of its sums */

/* One window pixel's terms of the normal equations, before its weight: the
 * lower triangle of x xᵀ, packed row by row (what every fit adds), then
 * x yᵀ for one colour y (what the fits of that colour add), padded so that
 * each fit's update is one vector loop over FIT_TERMS floats. */
enum {
    TRIANGLE = DENOISE_DIM * (DENOISE_DIM + 1) / 2,
    FIT_TERMS = (TRIANGLE + DENOISE_BETA + 7) / 8 * 8
};

static void triangle_terms(const float *row, float *terms)
{
    for (int i = 0, k = 0; i < DENOISE_DIM; i++)
        for (int j = 0; j <= i; j++)
            terms[k++] = row[i] * row[j];
}

static void colour_terms(const float *row, const float *y, float *terms)
{
    for (int i = 0; i < DENOISE_DIM; i++)
        for (int c = 0; c < 3; c++)
            terms[TRIANGLE + i * 3 + c] = row[i] * y[c];
}

/* denoise_fit (internal/denoise.h) for the instruction set this is compiled for. */
static void fit_window(const float *features, int width, int height, int cx, int cy, int fits,
                       const float *const *color, const float (*weight)[DENOISE_WINDOW], float *beta)
{
    enum { N = DENOISE_DIM };
    /* Sums in float; a window's at most DENOISE_WINDOW terms of one sign keep
     * float's rounding near 1e-5 of the sums, far below the ridge. The solve
     * is in double. Fits of the same colour (one half at several
     * bandwidths) share its terms, each adds them with its own weight. */
    float sums[DENOISE_MAX_FITS][FIT_TERMS];
    memset(sums, 0, sizeof sums);
    for (int wy = 0; wy < DENOISE_SIDE; wy++) {
        int y = cy + wy - DENOISE_RADIUS;
        if (y < 0 || y >= height)
            continue;
        for (int wx = 0; wx < DENOISE_SIDE; wx++) {
            int x = cx + wx - DENOISE_RADIUS;
            if (x < 0 || x >= width)
                continue;
            float row[N], terms[FIT_TERMS];
            bool rowed = false; /* the row and its triangle, made when a fit first needs them */
            size_t p = 3 * ((size_t)y * (size_t)width + (size_t)x);
            const float *terms_of = NULL;
            for (int f = 0; f < fits; f++) {
                float wgt = weight[f][wy * DENOISE_SIDE + wx];
                if (!(wgt > WEIGHT_CUTOFF))
                    continue;
                if (!rowed) {
                    memset(&terms[TRIANGLE + DENOISE_BETA], 0,
                           (FIT_TERMS - TRIANGLE - DENOISE_BETA) * sizeof(float));
                    denoise_design_row(features, width, x, y, cx, cy, row);
                    triangle_terms(row, terms);
                    rowed = true;
                }
                if (terms_of != color[f]) {
                    colour_terms(row, &color[f][p], terms);
                    terms_of = color[f];
                }
                for (int k = 0; k < FIT_TERMS; k++)
                    sums[f][k] += wgt * terms[k];
            }
        }
    }
    for (int f = 0; f < fits; f++) {
        double ad[N * N], bd[N * 3];
        for (int i = 0, k = 0; i < N; i++)
            for (int j = 0; j <= i; j++)
                ad[i * N + j] = sums[f][k++];
        for (int i = 0; i < N * 3; i++)
            bd[i] = sums[f][TRIANGLE + i];
        denoise_solve_fit(ad, bd, &beta[f * DENOISE_BETA]);
    }
}

#endif
