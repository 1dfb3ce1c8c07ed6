/* regression.c — the weighted first-order regression of NFOR (Bitterli et
 * al. 2016, "Nonlinearly weighted first-order regression for denoising
 * Monte Carlo renderings", Sec. 4): at a centre c, minimise over β
 *     Σ_i w_i ‖y_i − x_iᵀ β‖²,   x_i = (1, f_i − f_c, p_i − p_c),
 * where f are the prefiltered features (albedo, normal, depth), p the
 * screen position and w the NL-means weights from the colour alone (NFOR's
 * finding: features in the fit, not in the weights). The normal equations
 * (XᵀWX + Λ) β = XᵀWY are solved by Cholesky in double precision; Λ is a
 * small ridge relative to each column's own weighted energy (so that the
 * features' units do not matter), plus a floor that keeps a constant
 * feature's coefficient at 0 instead of undefined. */
#include <math.h>
#include <string.h>

#include "../internal/denoise.h"

#define RIDGE_RELATIVE 1e-2
#define RIDGE_FLOOR 1e-6
#define WEIGHT_CUTOFF 1e-4f /* below this a pixel changes the fit by less than float rounding of its sums */

/* Cholesky factorisation of the symmetric positive definite a (n×n,
 * row-major, lower triangle read) in place; false if it is not. */
static bool cholesky(double *a, int n)
{
    for (int j = 0; j < n; j++) {
        double d = a[j * n + j];
        for (int k = 0; k < j; k++)
            d -= a[j * n + k] * a[j * n + k];
        if (!(d > 0.0))
            return false;
        d = sqrt(d);
        a[j * n + j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = a[i * n + j];
            for (int k = 0; k < j; k++)
                s -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = s / d;
        }
    }
    return true;
}

/* Solves L Lᵀ x = b for the three columns of b (n×3) in place. */
static void cholesky_solve(const double *l, int n, double *b)
{
    for (int c = 0; c < 3; c++) {
        for (int i = 0; i < n; i++) {
            double s = b[i * 3 + c];
            for (int k = 0; k < i; k++)
                s -= l[i * n + k] * b[k * 3 + c];
            b[i * 3 + c] = s / l[i * n + i];
        }
        for (int i = n - 1; i >= 0; i--) {
            double s = b[i * 3 + c];
            for (int k = i + 1; k < n; k++)
                s -= l[k * n + i] * b[k * 3 + c];
            b[i * 3 + c] = s / l[i * n + i];
        }
    }
}

/* Solves the normal equations of one fit into beta (DIM×3 floats). */
static void solve_fit(double *a, double *b, float *beta)
{
    enum { N = DENOISE_DIM };
    /* The centre's own weight is 1, so a[0] ≥ 1 and the ridge is positive. */
    const double total = a[0];
    for (int i = 1; i < N; i++)
        a[i * N + i] += RIDGE_RELATIVE * a[i * N + i] + RIDGE_FLOOR * total;
    if (!cholesky(a, N)) {
        /* Not reached with the ridge; the weighted mean is the safe fit. */
        memset(beta, 0, sizeof(float) * DENOISE_BETA);
        for (int c = 0; c < 3; c++)
            beta[c] = (float)(b[c] / total);
        return;
    }
    cholesky_solve(a, N, b);
    for (int i = 0; i < DENOISE_BETA; i++)
        beta[i] = (float)b[i];
}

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

/* Compiled for AVX2 too, picked at load time: the sums are lane by lane,
 * the same operations in the same order (no FMA), so the fit is the same. */
__attribute__((target_clones("avx2", "default")))
void denoise_fit(const float *features, int width, int height, int cx, int cy, int fits,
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
            float row[N], terms[FIT_TERMS] = {0};
            denoise_design_row(features, width, x, y, cx, cy, row);
            triangle_terms(row, terms);
            size_t p = 3 * ((size_t)y * (size_t)width + (size_t)x);
            const float *terms_of = NULL;
            for (int f = 0; f < fits; f++) {
                float wgt = weight[f][wy * DENOISE_SIDE + wx];
                if (!(wgt > WEIGHT_CUTOFF))
                    continue;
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
        solve_fit(ad, bd, &beta[f * DENOISE_BETA]);
    }
}
