/* error_estimate.c — the image's relMSE estimated from its two independent
 * halves (the even and the odd samples, RT_AOV_HALF_EVEN/_ODD), with no
 * reference: what `rt render` shows while it converges and what
 * `--target-relmse` stops on (README "Error estimate").
 *
 * For a pixel whose halves a and b are independent unbiased means of n_a
 * and n_b samples of variance σ², E[(a−b)²] = σ²(1/n_a + 1/n_b), and the
 * pixel's value m = (n_a·a + n_b·b)/(n_a + n_b) has Var(m) = σ²/(n_a + n_b),
 * so Var(m) is estimated without bias by (a−b)²·n_a·n_b/(n_a + n_b)²
 * ((a−b)²/4 for equal halves). relMSE divides it by y² + 1e-2, y the
 * pixel's true value, as bench/bench_error.c does (REL_EPSILON there: keep
 * both the same so estimated and measured values compare).
 *
 * The true y is unknown, and the stand-in decides the estimate at low
 * sample counts (bench/bench_estimate.c measured them on cornell, 128²,
 * even/odd halves, 4–64 spp, estimate/true; with the reference's own value
 * as y the estimate reads 0.99–1.01, so the numerator is unbiased):
 *   m², the pixel's own value: E[m²] = y² + Var(m), and a firefly divides
 *     its own noise by itself: 0.20–0.43;
 *   a·b = m² − (a−b)²/4, unbiased for y² but near 0 where one half caught
 *     the firefly and the other did not: 0.31–0.57 (40–100× high on
 *     synthetic sparse pixels);
 *   the 3×3 mean of m, the pixel included: 0.37–0.90;
 *   the mean of the 8 neighbours, the pixel excluded: 1.13–1.51;
 *   the smaller of the halves' 3×3 means: 1.16–1.62;
 *   wider rings of neighbours (24, 48): no better (1.16–1.36);
 *   the 8 neighbours of an outlier-cut image, rescaled to keep each 33×33
 *     box's energy: no better (1.12–1.51);
 *   the denoised image D (rt_renderer_denoise): 1.03–1.29, and 0.90–1.01
 *     on smallpt and bunny, but 4.2 → 1.6 on materials (4–128 spp);
 *   max(8 neighbours' mean, D): 0.93–1.04 here, 0.78–0.88 on smallpt and
 *     bunny, 2.9 → 1.08 on materials: the one taken when D is given.
 * The neighbours' mean is independent of the pixel's own samples, so a
 * firefly cannot hide itself; it errs low where the neighbours are darker
 * than the pixel (the edge of a light) or miss the rare paths that carry
 * its mean (caustics, highlights), and the estimate then reads high. The
 * denoiser keeps edges that its features show and returns cut fireflies'
 * energy to their region, but cuts a pixel's own rare bright paths (a
 * highlight smaller than a pixel); each stand-in errs low where the other
 * does not, so their larger is taken. It reads a little low where both are
 * right (the max of two noisy values is biased up). D may come from an
 * earlier, smaller sample count of the same render: it is a stand-in for
 * y, which does not change as samples are added.
 * bench/README.md "Error estimate" has the numbers on cornell, smallpt,
 * bunny and materials from 4 to 1024 spp. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "../rt.h"

/* relMSE's denominator: y² + this (bench/bench_error.c REL_EPSILON). */
#define RELMSE_EPSILON 1e-2

/* The two halves of an image, as floats (rt_estimate_relmse) or as the
 * renderer's sums and counts. */
typedef struct halves {
    int width, height;
    const float *mean[2];
    const double *sums[2];
    const uint32_t *counts[2];
} halves;

static double half_value(const halves *h, int k, size_t p, int c)
{
    if (h->mean[k])
        return h->mean[k][3 * p + c];
    return h->sums[k][3 * p + c] / h->counts[k][p];
}

/* The pixel's value, the mean of all its samples: (n_a·a + n_b·b)/(n_a+n_b). */
static double pixel_value(const halves *h, size_t p, int c)
{
    if (h->mean[0])
        return 0.5 * (h->mean[0][3 * p + c] + h->mean[1][3 * p + c]);
    return (h->sums[0][3 * p + c] + h->sums[1][3 * p + c]) /
           ((double)h->counts[0][p] + h->counts[1][p]);
}

/* n_a·n_b/(n_a+n_b)²: 1/4 for equal halves. */
static double variance_weight(const halves *h, size_t p)
{
    if (h->mean[0])
        return 0.25;
    double na = h->counts[0][p], nb = h->counts[1][p];
    return na * nb / ((na + nb) * (na + nb));
}

/* The mean value of the pixel's 8 neighbours inside the image, without the
 * pixel itself: a stand-in for y that is independent of the pixel's own
 * samples (see the top). */
static double neighbours_value(const halves *h, int x, int y, int c)
{
    double sum = 0.0;
    int count = 0;
    for (int yy = y > 0 ? y - 1 : 0; yy <= y + 1 && yy < h->height; yy++)
        for (int xx = x > 0 ? x - 1 : 0; xx <= x + 1 && xx < h->width; xx++)
            if (xx != x || yy != y) {
                sum += pixel_value(h, (size_t)yy * h->width + xx, c);
                count++;
            }
    /* A 1×1 image has no neighbours: its own value it is. */
    return count ? sum / count : pixel_value(h, (size_t)y * h->width + x, c);
}

/* y's stand-in: the neighbours' mean, or the larger of it and the
 * denoised value (see the top). */
static double standin(const halves *h, const float *denoised, int x, int y, int c)
{
    double s = neighbours_value(h, x, y, c);
    if (denoised) {
        double d = denoised[3 * ((size_t)y * h->width + x) + c];
        if (d > s)
            s = d;
    }
    return s;
}

static double estimate(const halves *h, const float *denoised, float *per_pixel)
{
    double total = 0.0;
    for (int y = 0; y < h->height; y++)
        for (int x = 0; x < h->width; x++) {
            size_t p = (size_t)y * h->width + x;
            double weight = variance_weight(h, p), pixel = 0.0;
            for (int c = 0; c < 3; c++) {
                double d = half_value(h, 0, p, c) - half_value(h, 1, p, c);
                double s = standin(h, denoised, x, y, c);
                pixel += weight * d * d / (s * s + RELMSE_EPSILON);
            }
            total += pixel;
            if (per_pixel)
                per_pixel[p] = (float)(pixel / 3.0);
        }
    return total / (3.0 * (double)h->width * h->height);
}

double rt_estimate_relmse(const float *half_a, const float *half_b, const float *denoised,
                          int width, int height, float *per_pixel)
{
    if (!half_a || !half_b || width <= 0 || height <= 0)
        return -1.0;
    halves h = {width, height, {half_a, half_b}, {NULL, NULL}, {NULL, NULL}};
    return estimate(&h, denoised, per_pixel);
}

double rt_renderer_estimate_relmse(const rt_renderer *renderer, const float *denoised)
{
    halves h = {0, 0, {NULL, NULL},
                {rt_renderer_aov_sums(renderer, RT_AOV_HALF_EVEN),
                 rt_renderer_aov_sums(renderer, RT_AOV_HALF_ODD)},
                {rt_renderer_aov_counts(renderer, RT_AOV_HALF_EVEN),
                 rt_renderer_aov_counts(renderer, RT_AOV_HALF_ODD)}};
    if (!h.sums[0] || !h.sums[1] || !h.counts[0] || !h.counts[1])
        return -1.0;
    rt_renderer_size(renderer, &h.width, &h.height);
    /* A pixel with an empty half has no estimate: the image has none
     * until every pixel has a sample in each. */
    for (size_t p = 0, n = (size_t)h.width * h.height; p < n; p++)
        if (h.counts[0][p] == 0 || h.counts[1][p] == 0)
            return -1.0;
    return estimate(&h, denoised, NULL);
}
