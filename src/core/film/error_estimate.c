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
 * sample counts (bench/bench_estimate.c measured them, estimate/true, on
 * cornell 128², even/odd halves, 4–1024 spp; with the reference's own
 * value as y the estimate reads 0.99–1.07, so the numerator is unbiased):
 *   m², the pixel's own value: E[m²] = y² + Var(m), and a firefly divides
 *     its own noise by itself: 0.20–0.91;
 *   a·b = m² − (a−b)²/4, unbiased for y² but near 0 where one half caught
 *     the firefly and the other did not: 0.31–0.95 (40–100× high on
 *     synthetic sparse pixels);
 *   the 3×3 mean of m, the pixel included: 0.37–1.05;
 *   the mean of the 8 neighbours, the pixel excluded: 1.02–1.51 (and
 *     4.9 → 1.22 on materials 96×72);
 *   the smaller of the halves' 3×3 means: 1.04–1.62;
 *   wider rings of neighbours (24, 48): no better (1.04–1.36);
 *   the 8 neighbours of an outlier-cut image, rescaled to keep each 33×33
 *     box's energy: no better (1.04–1.51, to 256 spp);
 *   the denoised image D (rt_renderer_denoise) alone: 0.98–1.29, 0.90–1.01
 *     on smallpt and bunny, but 4.2 → 1.1 on materials;
 *   the larger of the neighbours' mean and D: 0.93–1.04, but 0.78–0.90 on
 *     smallpt and bunny, and on materials at 660×560 1.02 at 4 spp falling
 *     to 0.77 at 128 (the larger of two noisy values is biased up);
 *   the same, but D where the neighbours are brighter than D by more than
 *     3 standard deviations of their mean: 0.97–1.08, smallpt 0.87–0.95,
 *     bunny 0.81–1.01, materials 96×72 3.0 → 0.96, 660×560 1.05 → 0.67 at
 *     512 spp (reading low: --target-relmse would stop early);
 *   D, but the neighbours' mean where the pixel's own value is over 2D and
 *     the neighbours are above D by one to three of their standard
 *     deviations: 1.03–1.17, smallpt 0.91–0.95, bunny 0.87–1.01, materials
 *     96×72 3.8 → 1.12 (4–256 spp), 660×560 1.19 → 0.89 (4–128) (against
 *     materials 660×560's later 4096-spp reference 1.36 → 0.89, and cornell
 *     1.29 at 16 spp);
 *   that, with D topped up by what the denoiser took from the 24
 *     neighbours within 2 pixels (m − D averaged over them, where
 *     positive): cornell 0.96–1.12, smallpt 0.89–1.01, bunny 0.83–1.01,
 *     materials 96×72 2.74 → 0.97, 660×560 1.10 → 0.86 (4–512 spp),
 *     lights 6.28 … 1.31 (4–256). Where the denoiser cut a pixel's rare
 *     bright paths, D is its value without them and reads it dark exactly
 *     when its halves differ most (materials 96×72 at 4 spp: where the
 *     reference's relative variance per sample is 1–100, 2.5 % of the
 *     channels, the estimate with D alone read 34× their true share);
 *     its neighbours' residuals are that share measured without its own
 *     samples. Wider (48 neighbours) or added to the neighbours' branch
 *     too: within 0.05 of it; s² + 3·Var(s), the second-order correction
 *     of 1/s² for the neighbours' noise, barely moved the neighbours' mean
 *     (4.9 → 4.7 on materials 96×72 at 4 spp: Var(s) is read from the same
 *     heavy-tailed halves); max(D, α·m) for a cut pixel fell to 0.1 there;
 *   that, with the neighbours' mean wherever the pixel was cut and they are
 *     above D by more than one standard deviation of their mean, with no
 *     upper limit: cornell 0.96–1.11, smallpt 0.83–1.00, bunny 0.81–1.01,
 *     materials 96×72 2.67 → 0.89, 660×560 0.85–1.08, sky 0.95–1.03,
 *     panel 0.77–1.00, lights 160×120 3.46, 1.89, 1.32 at 4–16 spp, then
 *     0.76–1.12 (6.28 … 1.31 to 256 spp with the limit of three): the one
 *     taken. A light's rim that one half saw and the other hardly did is
 *     cut by the denoiser (lights.json at 16 spp: references 2–10, D
 *     0.01–0.1) and its neighbours, the light itself, are far brighter than
 *     D; the limit took them for the surroundings of a dark pixel, but a
 *     pixel beside a light that does not see it is not cut.
 * The neighbours' mean is independent of the pixel's own samples, so a
 * firefly cannot hide itself; it errs low where the neighbours are darker
 * than the pixel (the edge of a light) or miss the rare paths that carry
 * its mean (caustics, highlights), and the estimate then reads high. The
 * denoiser keeps the edges its features show and returns cut fireflies'
 * energy to their region, so D is the better stand-in, except where it cut
 * a pixel's own rare bright paths (a highlight smaller than a pixel, a
 * light's rim): there the neighbours, when they are brighter (they saw such
 * paths too, or they are the light).
 * Taking the larger of the two everywhere reads low as samples grow (the
 * larger of two noisy values is biased up). D may come from an earlier,
 * smaller sample count of the same render: it stands in for y, which does
 * not change as samples are added. `rt render`, the viewer and the
 * benchmarks make D with the denoiser's energy returned within 16 pixels
 * (RT_DENOISE_STANDIN_RADIUS), not over the whole image as the image it
 * writes: the box keeps a rare path's energy near the pixels that found it
 * (with the whole-image D cornell 128² read 1.35× the truth at 4 spp,
 * materials 660×560 2.32×; with the neighbours' residual, the viewer's picture
 * as D read materials 660×560 1.80 at 4 spp against 1.08).
 * bench/README.md "Error estimate" has the numbers on cornell, smallpt,
 * bunny, materials, sky, panel and lights from 4 to 1024 spp. */
#include <math.h>
#include <stdbool.h>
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

/* What the estimate reads of one channel of a pixel, computed once for
 * each (the neighbourhoods below read each pixel up to 24 times). */
typedef struct channel_terms {
    double value;        /* m */
    double variance;     /* Var(m)'s estimate, (a−b)²·n_a·n_b/(n_a+n_b)² */
    double residual;     /* m − D: what the denoiser took (0 without D) */
    double residual_row; /* the residual summed along the row within RESIDUAL_RADIUS */
} channel_terms;

/* The neighbourhoods reach RESIDUAL_RADIUS rows up and down: the terms of
 * that many rows around the current one are kept, row y in slot y mod
 * RING_ROWS. */
#define RESIDUAL_RADIUS 2
#define RING_ROWS (2 * RESIDUAL_RADIUS + 1)

typedef struct rows {
    const halves *h;
    channel_terms *ring; /* RING_ROWS × width × 3 */
} rows;

static const channel_terms *terms_at(const rows *r, int x, int y, int c)
{
    return &r->ring[((size_t)(y % RING_ROWS) * r->h->width + x) * 3 + c];
}

static void fill_row(rows *r, const float *denoised, int y)
{
    const halves *h = r->h;
    channel_terms *row = &r->ring[(size_t)(y % RING_ROWS) * h->width * 3];
    for (int x = 0; x < h->width; x++) {
        size_t p = (size_t)y * h->width + x;
        double weight = variance_weight(h, p);
        for (int c = 0; c < 3; c++) {
            double d = half_value(h, 0, p, c) - half_value(h, 1, p, c);
            channel_terms *t = &row[3 * x + c];
            t->value = pixel_value(h, p, c);
            t->variance = weight * d * d;
            t->residual = denoised ? t->value - denoised[3 * p + c] : 0.0;
        }
    }
    /* A sliding sum: the window [x − R, x + R] inside the row. */
    for (int c = 0; c < 3; c++) {
        double sum = 0.0;
        for (int x = 0; x < RESIDUAL_RADIUS && x < h->width; x++)
            sum += row[3 * x + c].residual;
        for (int x = 0; x < h->width; x++) {
            if (x + RESIDUAL_RADIUS < h->width)
                sum += row[3 * (x + RESIDUAL_RADIUS) + c].residual;
            if (x - RESIDUAL_RADIUS - 1 >= 0)
                sum -= row[3 * (x - RESIDUAL_RADIUS - 1) + c].residual;
            row[3 * x + c].residual_row = sum;
        }
    }
}

/* The mean value of the pixel's 8 neighbours inside the image, without the
 * pixel itself: independent of the pixel's own samples (see the top);
 * *variance gets the variance of that mean, from each neighbour's halves. */
static double neighbours_value(const rows *r, int x, int y, int c, double *variance)
{
    const halves *h = r->h;
    double sum = 0.0, var = 0.0;
    int count = 0;
    for (int yy = y > 0 ? y - 1 : 0; yy <= y + 1 && yy < h->height; yy++)
        for (int xx = x > 0 ? x - 1 : 0; xx <= x + 1 && xx < h->width; xx++)
            if (xx != x || yy != y) {
                const channel_terms *t = terms_at(r, xx, yy, c);
                sum += t->value;
                var += t->variance;
                count++;
            }
    *variance = count ? var / ((double)count * count) : 0.0;
    /* A 1×1 image has no neighbours: its own value it is. */
    return count ? sum / count : terms_at(r, x, y, c)->value;
}

static int window_count(int at, int size)
{
    int lo = at > RESIDUAL_RADIUS ? at - RESIDUAL_RADIUS : 0;
    int hi = at + RESIDUAL_RADIUS < size ? at + RESIDUAL_RADIUS : size - 1;
    return hi - lo + 1;
}

/* The residual m − D averaged over the pixel's neighbours within
 * RESIDUAL_RADIUS inside the image, the pixel itself excluded, from the
 * rows' sliding sums; 0 for a 1×1 image. */
static double neighbours_residual(const rows *r, int x, int y, int c)
{
    const halves *h = r->h;
    double sum = -terms_at(r, x, y, c)->residual;
    for (int yy = y > RESIDUAL_RADIUS ? y - RESIDUAL_RADIUS : 0;
         yy <= y + RESIDUAL_RADIUS && yy < h->height; yy++)
        sum += terms_at(r, x, yy, c)->residual_row;
    int count = window_count(x, h->width) * window_count(y, h->height) - 1;
    return count ? sum / count : 0.0;
}

/* y's stand-in: the mean of the 8 neighbours without a denoised image;
 * with one, the denoised value D plus what the denoiser took from the 24
 * neighbours within 2 pixels, m − D averaged over them where positive
 * (their share of rare bright paths, which D lacks; see the top), unless
 * the denoiser took most of the pixel's own value away (m > 2D: it cut
 * rare bright paths there, perhaps a highlight smaller than a pixel or a
 * light's rim) and the 8 neighbours are brighter than D by more than one
 * standard deviation of their mean (they saw such paths too, or they are
 * the light); then the neighbours' mean. */
static double standin(const rows *r, const float *denoised, int x, int y, int c)
{
    double variance;
    double s = neighbours_value(r, x, y, c, &variance);
    if (!denoised)
        return s;
    double d = denoised[3 * ((size_t)y * r->h->width + x) + c], above = s - d;
    bool cut = terms_at(r, x, y, c)->value > 2.0 * d;
    bool brighter = above > 0.0 && above * above > variance;
    if (cut && brighter)
        return s;
    return d + fmax(0.0, neighbours_residual(r, x, y, c));
}

/* −1 when out of memory for the rows' terms. */
static double estimate(const halves *h, const float *denoised, float *per_pixel)
{
    rows r = {h, malloc((size_t)RING_ROWS * h->width * 3 * sizeof *r.ring)};
    if (!r.ring)
        return -1.0;
    for (int y = 0; y < RESIDUAL_RADIUS && y < h->height; y++)
        fill_row(&r, denoised, y);
    double total = 0.0;
    for (int y = 0; y < h->height; y++) {
        if (y + RESIDUAL_RADIUS < h->height)
            fill_row(&r, denoised, y + RESIDUAL_RADIUS);
        for (int x = 0; x < h->width; x++) {
            double pixel = 0.0;
            for (int c = 0; c < 3; c++) {
                double s = standin(&r, denoised, x, y, c);
                pixel += terms_at(&r, x, y, c)->variance / (s * s + RELMSE_EPSILON);
            }
            total += pixel;
            if (per_pixel)
                per_pixel[(size_t)y * h->width + x] = (float)(pixel / 3.0);
        }
    }
    free(r.ring);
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
