/* denoise.h — the denoiser's pieces (src/core/denoise/): NL-means patch
 * distances on a half buffer's colour (internal/nlmeans_body.h), the
 * weighted first-order regression at a centre (internal/regression_body.h,
 * solved by regression.c), both compiled per instruction set (kernels.c,
 * kernels_avx2.c), and the row-parallel driver that runs the pipeline of
 * rt_denoise (denoise.c). */
#ifndef RT_DENOISE_H
#define RT_DENOISE_H

#include <stdbool.h>

#include "../rt.h"

/* The regression's window: a centre every DENOISE_STRIDE pixels fits the
 * (2R+1)² pixels around it (R = DENOISE_RADIUS), and every pixel averages
 * the fits of the centres whose window holds it (collaborative filtering,
 * NFOR Sec. 4.3). DENOISE_PATCH is the NL-means patch radius.
 * Every 4 pixels with 11² windows (was every 8 with 13²): each pixel
 * averages about 9 fits instead of 2.6. Denoised relMSE, two seeds each:
 * smallpt 256×192 −2.5 %, −9 %, −17 %, −23 % at 4, 16, 128, 256 spp;
 * cornell 256² +0.6 %, −3 %, −7 %, −19 % at 4, 16, 64, 256. Stride 3 was
 * 4–6 % better again at twice the cost; radius 4 at stride 4 a little
 * worse (bench/README.md "Denoising"). */
#define DENOISE_RADIUS 5
#define DENOISE_SIDE (2 * DENOISE_RADIUS + 1)
#define DENOISE_WINDOW (DENOISE_SIDE * DENOISE_SIDE)
#define DENOISE_STRIDE 4
#define DENOISE_PATCH 1

/* Per pixel, the prefiltered features the regression fits on: albedo (3),
 * normal (3), depth (1). With the constant and the screen position (2) the
 * design matrix has DENOISE_DIM columns. */
#define DENOISE_FEATURES 7
#define DENOISE_DIM (1 + DENOISE_FEATURES + 2)
/* β of one fit: DENOISE_DIM rows, RGB columns. */
#define DENOISE_BETA (DENOISE_DIM * 3)

/* A colour buffer and the variance of its pixels' values (both RGB,
 * width×height), what NL-means compares patches of. */
typedef struct denoise_plane {
    int width, height;
    const float *color;
    const float *variance;
} denoise_plane;

/* NL-means distances (Rousselle et al. 2012, Eq. 7–8, with α = 1 and the
 * bandwidth k taken out: the weight at bandwidth k is exp(−max(0, d)/k²))
 * from the pixel (cx, cy) to every pixel of its DENOISE_SIDE² window, row
 * by row; pixels outside the image get +∞. */
void denoise_nlmeans_window(const denoise_plane *plane, int cx, int cy, float *distance);

/* The design-matrix row of pixel (x, y) for the fit at (cx, cy): 1, the
 * features' differences to the centre's, and the pixel offset. */
static inline void denoise_design_row(const float *features, int width, int x, int y, int cx,
                                      int cy, float *row)
{
    const float *f = &features[DENOISE_FEATURES * ((size_t)y * (size_t)width + (size_t)x)];
    const float *fc = &features[DENOISE_FEATURES * ((size_t)cy * (size_t)width + (size_t)cx)];
    row[0] = 1.0f;
    for (int j = 0; j < DENOISE_FEATURES; j++)
        row[1 + j] = f[j] - fc[j];
    row[1 + DENOISE_FEATURES] = (float)(x - cx);
    row[2 + DENOISE_FEATURES] = (float)(y - cy);
}

/* The weighted least-squares fits at centre (cx, cy) of `fits` colour
 * buffers (RGB) on the features, fit f with weights weight[f] over the
 * window (0 outside the image): β of DENOISE_BETA floats each (row-major,
 * DIM×3) such that row·β predicts a window pixel's colour. One pass over
 * the window serves every fit. Ridge-regularised so that collinear or
 * constant features leave their coefficients at 0. */
#define DENOISE_MAX_FITS 6
void denoise_fit(const float *features, int width, int height, int cx, int cy, int fits,
                 const float *const *color, const float (*weight)[DENOISE_WINDOW], float *beta);

/* The Cholesky solve of one fit's normal equations (a: DIM×DIM, lower
 * triangle, b: DIM×3, both overwritten) into beta (regression.c). */
void denoise_solve_fit(double *a, double *b, float *beta);

/* The two loops above, compiled for the baseline instruction set
 * (denoise/kernels.c, SSE2 on x86-64) and for AVX2 (denoise/kernels_avx2.c,
 * -mavx2 alone, or NULL where the build has no AVX2); denoise_fit and
 * denoise_nlmeans_window take AVX2's where the CPU runs it, as the
 * eight-wide BVH traversal does. Their loops run lane by lane, each lane
 * the baseline's IEEE operations in its order, without FMA, so both give
 * the same bits (tests/test_denoise.c checks it). */
typedef struct denoise_kernels {
    void (*fit)(const float *features, int width, int height, int cx, int cy, int fits,
                const float *const *color, const float (*weight)[DENOISE_WINDOW], float *beta);
    void (*nlmeans_window)(const denoise_plane *plane, int cx, int cy, float *distance);
} denoise_kernels;
const denoise_kernels *denoise_kernels_baseline(void);
const denoise_kernels *denoise_kernels_avx2(void);

/* Runs body(job, item) for item in [0, count) on `threads` threads (items
 * handed out through an atomic counter: any item's result must depend on
 * the item alone). Stops early when `cancelled` says so; returns false
 * then, or when a thread could not start and the work is left undone. */
typedef void (*denoise_item_fn)(void *job, int item);
bool denoise_parallel(int threads, int count, denoise_item_fn body, void *job,
                      rt_write_cancelled_fn cancelled, void *context);

#endif
