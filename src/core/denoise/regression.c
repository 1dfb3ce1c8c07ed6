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
 * feature's coefficient at 0 instead of undefined. The window's sums are
 * internal/regression_body.h's (compiled per instruction set); the solve,
 * here, is the same for all. */
#include <math.h>
#include <string.h>

#include "../internal/denoise.h"

#define RIDGE_RELATIVE 1e-2
#define RIDGE_FLOOR 1e-6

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

void denoise_solve_fit(double *a, double *b, float *beta)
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
