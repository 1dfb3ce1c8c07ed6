/* nlmeans_body.h — NL-means patch distances on a noisy colour buffer with a
 * per-pixel variance (Rousselle, Knaus and Zwicker 2012, "Adaptive
 * rendering with non-local means filtering", Eq. 7–8): per pixel pair and
 * channel,
 *     d = ((u_p − u_q)² − α (Var_p + min(Var_p, Var_q))) / (ε + k² (Var_p + Var_q)),
 * averaged over the channels and over a (2f+1)² patch around each pixel;
 * the weight is exp(−max(0, d)). The variance terms cancel the expected
 * squared difference of two noisy pixels of equal means, so the distance
 * measures the difference of the means in units of their noise. Here α = 1,
 * and k is taken out of the sum (ε → ε/k², a change below float rounding
 * wherever the variance is not 0): the distance is computed once and each
 * bandwidth divides it by k².
 *
 * The patch leaves out the pair of its central pixels, (cx, cy) and q: the
 * distance that weighs q in the filter of half a is computed on half b
 * (cross-filtering), and with q's own b in it, a pixel whose b is high by
 * chance prefers brighter neighbours, so its F_a rises with b's noise and
 * the error estimate's E[(F_a − b)²] = MSE(F_a) + Var(b) reads low by twice
 * that covariance (denoise.c report_term). Without the pair, on the
 * synthetic image whose error is bias (tests/test_denoise.c) the estimate
 * read 0.86, 0.77, 0.92, 1.05 of the truth at σ = 1, 0.5, 0.25, 0.1
 * (with it 0.84, 0.70, …), and the denoised relMSE changed by −1 % … +0.3 %
 * on smallpt and cornell at 4–256 spp.
 *
 * Included by denoise/kernels.c for the baseline instruction set and by
 * denoise/kernels_avx2.c for AVX2 (internal/denoise.h says why both give
 * the same distances). */
#ifndef RT_NLMEANS_BODY_H
#define RT_NLMEANS_BODY_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>

#include "denoise.h"

#define NLMEANS_EPSILON 1e-10f

static int clamp_index(int v, int n) { return v < 0 ? 0 : v >= n ? n - 1 : v; }

enum {
    PATCH = DENOISE_PATCH,
    /* Window columns rounded up to whole vectors of 8 (AVX2; 4 SSE2 ones):
     * the extra lanes compute distances that are thrown away. */
    LANES = (DENOISE_SIDE + 7) / 8 * 8,
    REGION_ROWS = DENOISE_SIDE + 2 * PATCH,
    REGION_COLUMNS = LANES + 2 * PATCH
};

/* The pixels every patch of the window reads, with the image's border
 * clamped as the patches are, one plane per channel: [c][row][column],
 * (0, 0) at (cx − R − f, cy − R − f). Planar, so that neighbouring window
 * positions are neighbouring floats. */
typedef struct window_region {
    float color[3][REGION_ROWS][REGION_COLUMNS];
    float variance[3][REGION_ROWS][REGION_COLUMNS];
} window_region;

static void region_load(const denoise_plane *plane, int cx, int cy, window_region *r)
{
    const int w = plane->width, h = plane->height;
    for (int ry = 0; ry < REGION_ROWS; ry++) {
        size_t row = (size_t)clamp_index(cy - DENOISE_RADIUS - PATCH + ry, h) * (size_t)w;
        for (int rx = 0; rx < REGION_COLUMNS; rx++) {
            size_t q = 3 * (row + (size_t)clamp_index(cx - DENOISE_RADIUS - PATCH + rx, w));
            for (int c = 0; c < 3; c++) {
                r->color[c][ry][rx] = plane->color[q + c];
                r->variance[c][ry][rx] = plane->variance[q + c];
            }
        }
    }
}

/* denoise_nlmeans_window (internal/denoise.h) for the instruction set this
 * is compiled for: the lanes are the window's columns, each summing its
 * terms in the patch's order. */
static void nlmeans_window(const denoise_plane *plane, int cx, int cy, float *distance)
{
    enum { P = 2 * PATCH + 1 };
    const int w = plane->width, h = plane->height;
    const float norm = 1.0f / (3.0f * (float)(P * P - 1));
    window_region r;
    region_load(plane, cx, cy, &r);
    for (int wy = 0; wy < DENOISE_SIDE; wy++) {
        float sum[LANES] = {0};
        for (int oy = 0; oy < P; oy++)
            for (int ox = 0; ox < P; ox++)
                for (int c = 0; c < 3; c++) {
                    if (oy == PATCH && ox == PATCH)
                        continue;
                    /* The centre's patch pixel (cx + ox − f, cy + oy − f) and,
                     * per lane, the same pixel of the patch at the lane. */
                    float up = r.color[c][DENOISE_RADIUS + oy][DENOISE_RADIUS + ox];
                    float vp = r.variance[c][DENOISE_RADIUS + oy][DENOISE_RADIUS + ox];
                    const float *uq = &r.color[c][wy + oy][ox], *vq = &r.variance[c][wy + oy][ox];
                    /* Kept a loop, so that it becomes a vector loop. */
#pragma GCC unroll 1
                    for (int lane = 0; lane < LANES; lane++) {
                        float diff = up - uq[lane];
                        float vmin = vp < vq[lane] ? vp : vq[lane];
                        sum[lane] += (diff * diff - (vp + vmin)) / (NLMEANS_EPSILON + vp + vq[lane]);
                    }
                }
        int qy = cy + wy - DENOISE_RADIUS;
        for (int wx = 0; wx < DENOISE_SIDE; wx++) {
            int qx = cx + wx - DENOISE_RADIUS;
            bool outside = qx < 0 || qy < 0 || qx >= w || qy >= h;
            distance[wy * DENOISE_SIDE + wx] = outside ? INFINITY : sum[wx] * norm;
        }
    }
}

#endif
