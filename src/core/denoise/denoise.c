/* denoise.c — rt_denoise: feature-guided first-order regression of the
 * NFOR class (Bitterli et al. 2016, "Nonlinearly weighted first-order
 * regression for denoising Monte Carlo renderings"), sized to run in
 * O(pixels × window):
 *  0. outliers (a firefly in one half) are cut down to a robust local
 *     level before anything else sees them; their excess comes back in
 *     step 6 (phase_outlier);
 *  1. the two half buffers a, b (even and odd samples) give each pixel's
 *     variance without bias: Var(half) ≈ (a−b)²/2, Var(mean) ≈ (a−b)²/4,
 *     box-filtered 3×3 (Rousselle et al. 2012, Sec. 4: a smoothed variance
 *     keeps NL-means weights from following the noise of the estimate);
 *  2. the features (albedo, normal, depth) are prefiltered by a 3×3
 *     edge-stopping filter (NFOR Sec. 5.1 prefilters them with NL-means on
 *     their own halves; rt keeps no feature halves, so the filter only
 *     stops at the features' own edges);
 *  3. cross-filtering (NFOR Sec. 5.2, after Rousselle et al. 2013, Sec.
 *     4.2): half a is regressed with NL-means weights computed on half b's
 *     colour and b with weights from a, so that a half's noise never
 *     chooses its own weights and the two filtered halves stay independent
 *     enough to estimate the result's variance;
 *  4. regression (regression.c, NFOR Sec. 4): a centre every
 *     DENOISE_STRIDE pixels fits colour ≈ xᵀβ over its window, x = (1,
 *     features − centre's, screen offset); every pixel averages the
 *     predictions of the centres whose window holds it, each with the
 *     weight it had in that fit (collaborative regression, NFOR Sec. 4.3);
 *  4b. a second pass (Rousselle et al. 2013; NFOR Sec. 5.2): the halves
 *     are fitted again with NL-means weights from the other half's
 *     first-pass result (phase_guide), one more candidate for step 5;
 *  5. bandwidth selection (NFOR Sec. 5.3, Rousselle et al. 2013 Sec. 5):
 *     candidates are the filtered images at NL-means bandwidths k = 0.5,
 *     1 and 2, the second pass's and the raw image; a candidate's squared error is estimated
 *     per pixel from each filtered half against the other raw half, which
 *     its values never saw (phase_error), on the luminance, box-filtered
 *     over a 5×5 window; each pixel takes the candidate of least estimated error, and
 *     the choice is box-filtered 5×5 so that the blend has no seams. The
 *     shares' mix of the chosen candidates' reported errors (report_term:
 *     against the uncut halves, the shared bias counted whole, per channel
 *     as the relMSE is measured), each bounded by the raw image's
 *     (candidate_error), is options->error.
 *  6. an energy correction gives what the filter moved or cut back to
 *     the image in proportion to the output, so that the image keeps its
 *     sum exactly (phase_energy_*).
 * Every step writes per-pixel (or per-centre) results that depend on
 * their inputs only, so the output is identical for any thread count. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../internal/denoise.h"
#include "../internal/text.h"

/* NFOR's two NL-means bandwidths (Sec. 5.3) and a wider one: k = 2 took cornell at 16 spp from 9.2× to 10.6× less relMSE than raw (k = 4 on top: 10.8×). */
static const float BANDWIDTHS[] = {0.5f, 1.0f, 2.0f};
#define BANDWIDTH_COUNT (int)(sizeof BANDWIDTHS / sizeof BANDWIDTHS[0])
/* Filters: half × bandwidth. Candidates: the bandwidths' results, then raw. */
#define FILTERS (2 * BANDWIDTH_COUNT)
/* The second pass (Rousselle et al. 2013, Sec. 4.3; NFOR Sec. 5.2): each
 * half is fitted again, at bandwidth PASS2_K, with NL-means weights from
 * the other half's first-pass result at k = BANDWIDTHS[GUIDE_BANDWIDTH]
 * (far less noisy than its raw colour, so the weights follow the image,
 * not the noise). Its two halves follow the first pass's in `filtered`.
 * At 16 spp raw/denoised smallpt 8.30× → 8.58×, cornell 11.8× → 12.1×,
 * bunny 4.41× → 5.22× (seed 1; PASS2_K 1: 8.62×, 11.8×, 4.77×; 4: 8.93×, 12.0×,
 * 5.46× but bunny at 256 spp 2.28× against 2.34×). */
#define GUIDE_BANDWIDTH 1
#define PASS2_K 2.0f
#define SECOND_PASS FILTERS
#define ALL_FILTERS (FILTERS + 2)
#define CANDIDATES (BANDWIDTH_COUNT + 2)
#define PASS2_CANDIDATE BANDWIDTH_COUNT
#define RAW_CANDIDATE (BANDWIDTH_COUNT + 1)
/* 5×5 (was 7×7): with the outliers cut the error estimate needs less smoothing; at 16 spp
 * raw/denoised smallpt 8.26× → 8.30×, cornell 11.5× → 11.8×, bunny 3.64× → 4.41×. */
#define ERROR_RADIUS 2
/* The choice is blended over 5×5 (was 3×3): raw/denoised at 4/16/64/256 spp smallpt 128×96
 * 18.0/8.26/5.65/3.21× → 18.1/8.76/6.11/3.37×, cornell 128² 29.2/12.2/8.68/4.47× →
 * 29.6/12.5/9.01/4.71×, bunny 96² 5.81/4.99/3.17/2.22× → 5.94/4.93/3.36/2.37×; smallpt 256×192
 * at 16/64 spp relMSE 8.64e-3/3.22e-3 → 8.37e-3/2.95e-3 (7×7: 6.6e-3 at 16 spp but 7.4e-3 at
 * 64, so not further). */
#define CHOICE_RADIUS 2
/* Per candidate, the selection's error term (phase_error, of the
 * luminance); then per candidate the three (RGB) that options->error
 * reports; then whether a half was cut (1) or not (0). */
#define ERROR_TERMS (4 * CANDIDATES + 1)
#define REPORT_TERM CANDIDATES
#define CUT_TERM (4 * CANDIDATES)
#define OUTLIER_RADIUS 2
/* 6 σ. Without the cut → 4 σ: smallpt 128×96 at 16 spp 5.7× → 8.3× less relMSE than raw
 * (3 σ: 8.5×, 6 σ: 7.6×). With the second pass, on smallpt 256×192 the cut costs at high
 * counts, where fireflies are most pixels' noise rather than outliers: relMSE at 16/64/128
 * spp 4 σ 8.53e-3/3.73e-3/1.91e-3, 6 σ 8.64e-3/3.22e-3/1.86e-3, 8 σ 8.66e-3/3.07e-3/1.80e-3,
 * no cut 9.57e-3/3.25e-3; 6 σ on the 128×96 scenes at 4–256 spp: smallpt, cornell and
 * materials within −4 % … +4 % of 4 σ, bunny 2–7 % worse. */
#define OUTLIER_SIGMAS 6.0f

typedef struct denoise_job {
    const rt_denoise_input *in;
    int w, h;
    float *raw_half[2]; /* per pixel RGB: the halves re-centred on the colour */
    float *lum;         /* per pixel: the raw halves' luminances and (a−b)²/2 of it */
    float *half[2];     /* per pixel RGB: the halves without their outliers */
    float *base;        /* per pixel RGB: their mean, the colour the filter sees */
    double *energy_rows;    /* per row: Σmax(output, 0) and Σ(colour − output), RGB each */
    double energy_total[6]; /* the same over the image */
    float *standin;         /* options->standin: the output with the energy returned in a box */
    float *box_energy;      /* then, per pixel: max(standin, 0) and colour − standin, RGB each */
    float *box_shares;      /* per pixel: the residual per unit of box output, and per pixel */
    float *box_rows;        /* per pixel: box_energy or box_shares summed along the row */
    float *difference; /* per pixel: (a−b)² per channel, then of the luminance */
    float *var_half;   /* per pixel RGB: smoothed variance of one half */
    float *var_lum;    /* per pixel: smoothed variance of the mean's luminance */
    float *features;   /* per pixel: DENOISE_FEATURES, prefiltered */
    int ncx, ncy;
    int *cx, *cy;
    float *distance[2]; /* per centre: DENOISE_WINDOW NL-means distances on half h */
    float *beta;        /* per centre: FILTERS × DENOISE_BETA */
    int pass;           /* 0, then 1 for the second pass's distances, fits, gather */
    float *guide[2];    /* per pixel RGB: half h's first-pass result, the second pass's guide */
    float *guide_var;   /* per pixel RGB: its variance, (a−b)²/2 box-filtered 3×3 */
    float *distance2[2]; /* per centre: the second pass's distances on guide h */
    float *beta2;       /* per centre: 2 × DENOISE_BETA */
    float *filtered;    /* per pixel: ALL_FILTERS × RGB */
    float *error_raw;   /* per pixel: ERROR_TERMS, two per candidate */
    float *error_rows;  /* per pixel: ERROR_TERMS summed along the row */
    float *error;       /* per pixel: ERROR_TERMS, box-filtered */
    uint8_t *choice;    /* per pixel: the least-error candidate */
    float *out, *out_error;
} denoise_job;

static float luminance(const float *rgb)
{
    return 0.2126f * rgb[0] + 0.7152f * rgb[1] + 0.0722f * rgb[2];
}

static size_t pixel_index(const denoise_job *j, int x, int y)
{
    return (size_t)y * (size_t)j->w + (size_t)x;
}

/* ------------------------------------------------------------ 1, 2: variance, features */

static void phase_difference(void *arg, int y)
{
    denoise_job *j = arg;
    for (int x = 0; x < j->w; x++) {
        size_t p = pixel_index(j, x, y);
        const float *a = &j->in->half[0][3 * p], *b = &j->in->half[1][3 * p];
        const float *col = &j->in->color[3 * p];
        float d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
        /* The halves re-centred on the colour: c ± (a − b)/2 keep the
         * difference (the noise estimate) and average to the colour exactly,
         * so that the output follows the image even where the halves' counts
         * differ or were not kept (a one-sample deterministic render). */
        float *r0 = &j->raw_half[0][3 * p], *r1 = &j->raw_half[1][3 * p];
        for (int ch = 0; ch < 3; ch++) {
            r0[ch] = col[ch] + 0.5f * d[ch];
            r1[ch] = col[ch] - 0.5f * d[ch];
        }
        float dl = luminance(d);
        float *l = &j->lum[3 * p];
        l[0] = luminance(r0);
        l[1] = luminance(r1);
        l[2] = 0.5f * dl * dl; /* one sample of Var(half luminance) */
    }
}

/* The median of v[0..n) (n odd), reordering v. */
static float median(float *v, int n)
{
    int lo = 0, hi = n - 1, k = n / 2;
    while (lo < hi) {
        float pivot = v[(lo + hi) / 2];
        int i = lo, e = hi;
        while (i <= e) {
            while (v[i] < pivot)
                i++;
            while (v[e] > pivot)
                e--;
            if (i <= e) {
                float t = v[i];
                v[i++] = v[e];
                v[e--] = t;
            }
        }
        if (k <= e)
            hi = e;
        else if (k >= i)
            lo = i;
        else
            break;
    }
    return v[k];
}

/* Outliers (fireflies): a half's pixel whose luminance exceeds both the
 * median of its half over the OUTLIER_RADIUS box and the other half's value
 * at the pixel by more than OUTLIER_SIGMAS robust standard deviations of a
 * half (σ² from the box's median of (a−b)²/2, ÷ 0.455, the median of χ²₁)
 * is scaled down to that level before filtering. A firefly seen by one half
 * only would otherwise survive the filter (the other half's weights keep it
 * as an own-pixel value) or, through its (a−b)² in the smoothed variance,
 * make its neighbours' NL-means distances small and spread it into a
 * blotch. Its excess is not lost: it is part of the residual colour −
 * output that the energy phase returns to the image. A rare event's
 * excess in a pixel falls as 1/N and σ as 1/√N, so fewer pixels are cut
 * as samples grow: the result stays consistent. A noise-free pixel (a = b)
 * is never cut. The kept halves give the variance (difference) and the
 * colour the filter sees (base). */
static void phase_outlier(void *arg, int y)
{
    denoise_job *j = arg;
    enum { SIDE = 2 * OUTLIER_RADIUS + 1 };
    int y0 = y - OUTLIER_RADIUS < 0 ? 0 : y - OUTLIER_RADIUS;
    int y1 = y + OUTLIER_RADIUS >= j->h ? j->h - 1 : y + OUTLIER_RADIUS;
    for (int x = 0; x < j->w; x++) {
        int x0 = x - OUTLIER_RADIUS < 0 ? 0 : x - OUTLIER_RADIUS;
        int x1 = x + OUTLIER_RADIUS >= j->w ? j->w - 1 : x + OUTLIER_RADIUS;
        float box[3][SIDE * SIDE];
        int n = 0;
        for (int qy = y0; qy <= y1; qy++)
            for (int qx = x0; qx <= x1; qx++, n++) {
                const float *l = &j->lum[3 * pixel_index(j, qx, qy)];
                for (int k = 0; k < 3; k++)
                    box[k][n] = l[k];
            }
        if (!(n & 1))
            n--; /* a clipped box of even count: drop its last pixel */
        float sigma = OUTLIER_SIGMAS * sqrtf(median(box[2], n) / 0.455f);
        size_t p = pixel_index(j, x, y);
        const float *l = &j->lum[3 * p];
        float *kept[2] = {&j->half[0][3 * p], &j->half[1][3 * p]};
        for (int h = 0; h < 2; h++) {
            const float *raw = &j->raw_half[h][3 * p];
            float other = l[1 - h], limit = other + sigma;
            if (l[h] > limit) { /* only then can the median matter */
                float level = median(box[h], n) + sigma;
                limit = level > limit ? level : limit;
            }
            float scale = l[h] > limit && l[h] > 0.0f ? limit / l[h] : 1.0f;
            for (int c = 0; c < 3; c++)
                kept[h][c] = raw[c] * scale;
        }
        float d[3];
        for (int c = 0; c < 3; c++) {
            d[c] = kept[0][c] - kept[1][c];
            j->base[3 * p + (size_t)c] = 0.5f * (kept[0][c] + kept[1][c]);
            j->difference[4 * p + (size_t)c] = d[c] * d[c];
        }
        float dl = luminance(d);
        j->difference[4 * p + 3] = dl * dl;
    }
}

static void input_features(const rt_denoise_input *in, size_t p, float *f)
{
    for (int c = 0; c < 3; c++) {
        f[c] = in->albedo[3 * p + c];
        f[3 + c] = in->normal[3 * p + c];
    }
    f[6] = in->depth[p];
}

/* The 3×3 edge-stopping weight of neighbour q for pixel p: scales relative
 * to p's albedo and depth, so a step of a few per cent stops it. */
static float feature_weight(const float *fp, const float *fq)
{
    float da = 0.0f, dn = 0.0f, amag = 0.0f;
    for (int c = 0; c < 3; c++) {
        da += (fq[c] - fp[c]) * (fq[c] - fp[c]);
        dn += (fq[3 + c] - fp[3 + c]) * (fq[3 + c] - fp[3 + c]);
        amag += fp[c] * fp[c];
    }
    float dd = fq[6] - fp[6];
    float sd = 0.02f * fp[6];
    return expf(-(da / (0.0025f * amag + 1e-6f) + dn / 0.01f + dd * dd / (sd * sd + 1e-8f)));
}

static void phase_prepare(void *arg, int y)
{
    denoise_job *j = arg;
    for (int x = 0; x < j->w; x++) {
        float sum[4] = {0}, fp[DENOISE_FEATURES], fsum[DENOISE_FEATURES] = {0}, wsum = 0.0f;
        int n = 0;
        input_features(j->in, pixel_index(j, x, y), fp);
        for (int dy = -1; dy <= 1; dy++) {
            int qy = y + dy;
            if (qy < 0 || qy >= j->h)
                continue;
            for (int dx = -1; dx <= 1; dx++) {
                int qx = x + dx;
                if (qx < 0 || qx >= j->w)
                    continue;
                size_t q = pixel_index(j, qx, qy);
                for (int c = 0; c < 4; c++)
                    sum[c] += j->difference[4 * q + c];
                n++;
                float fq[DENOISE_FEATURES];
                input_features(j->in, q, fq);
                float wq = feature_weight(fp, fq);
                for (int c = 0; c < DENOISE_FEATURES; c++)
                    fsum[c] += wq * fq[c];
                wsum += wq;
            }
        }
        size_t p = pixel_index(j, x, y);
        for (int c = 0; c < 3; c++)
            j->var_half[3 * p + c] = sum[c] / (2.0f * (float)n);
        j->var_lum[p] = sum[3] / (4.0f * (float)n);
        for (int c = 0; c < DENOISE_FEATURES; c++)
            j->features[DENOISE_FEATURES * p + c] = fsum[c] / wsum; /* wsum ≥ 1: p itself */
    }
}

/* ------------------------------------------------------------ 3, 4: distances, fits */

static void phase_distance(void *arg, int row)
{
    denoise_job *j = arg;
    for (int h = 0; h < 2; h++) {
        denoise_plane plane = j->pass ? (denoise_plane){j->w, j->h, j->guide[h], j->guide_var}
                                      : (denoise_plane){j->w, j->h, j->half[h], j->var_half};
        float *out = j->pass ? j->distance2[h] : j->distance[h];
        for (int col = 0; col < j->ncx; col++) {
            size_t c = (size_t)row * (size_t)j->ncx + (size_t)col;
            denoise_nlmeans_window(&plane, j->cx[col], j->cy[row], &out[c * DENOISE_WINDOW]);
        }
    }
}

/* exp(−d/k²) from w1 = exp(−d): k = 0.5 is w1⁴, k = 1 is w1, k = 2 is w1^¼. */
static float bandwidth_weight(float w1, int k)
{
    if (BANDWIDTHS[k] == 1.0f)
        return w1;
    if (BANDWIDTHS[k] == 0.5f) {
        float w2 = w1 * w1;
        return w2 * w2;
    }
    if (BANDWIDTHS[k] == 2.0f)
        return sqrtf(sqrtf(w1));
    return powf(w1, 1.0f / (BANDWIDTHS[k] * BANDWIDTHS[k]));
}

/* The NL-means weight of distance d: at k = 1 in the first pass, at
 * PASS2_K in the second. */
static float patch_weight(float d, int pass)
{
    return expf(-(d > 0.0f ? d : 0.0f) * (pass ? 1.0f / (PASS2_K * PASS2_K) : 1.0f));
}

static void phase_fit(void *arg, int row)
{
    denoise_job *j = arg;
    float weight[FILTERS][DENOISE_WINDOW];
    const float *color[FILTERS];
    for (int col = 0; col < j->ncx; col++) {
        size_t c = (size_t)row * (size_t)j->ncx + (size_t)col;
        int bands = j->pass ? 1 : BANDWIDTH_COUNT;
        for (int h = 0; h < 2; h++) {
            /* Cross-filtering: half h's weights come from the other half. */
            const float *d = &(j->pass ? j->distance2 : j->distance)[1 - h][c * DENOISE_WINDOW];
            for (int k = 0; k < bands; k++)
                color[h * bands + k] = j->half[h];
            for (int i = 0; i < DENOISE_WINDOW; i++) {
                /* exp(−∞) = 0 outside; the other bandwidths from k = 1's
                 * weight, as the gather computes them. */
                float w1 = patch_weight(d[i], j->pass);
                for (int k = 0; k < bands; k++)
                    weight[h * bands + k][i] = j->pass ? w1 : bandwidth_weight(w1, k);
            }
        }
        denoise_fit(j->features, j->w, j->h, j->cx[col], j->cy[row], 2 * bands, color,
                    (const float(*)[DENOISE_WINDOW])weight,
                    j->pass ? &j->beta2[c * 2 * DENOISE_BETA] : &j->beta[c * FILTERS * DENOISE_BETA]);
    }
}

/* ------------------------------------------------------------ 4: collaborative gather */

/* The centres (indices into cx, one axis) whose window holds coordinate v. */
static void centres_holding(const int *centre, int count, int v, int *first, int *last)
{
    int lo = (v - DENOISE_RADIUS) / DENOISE_STRIDE - 1, hi = (v + DENOISE_RADIUS) / DENOISE_STRIDE + 1;
    lo = lo < 0 ? 0 : lo;
    hi = hi >= count ? count - 1 : hi;
    while (lo <= hi && centre[lo] < v - DENOISE_RADIUS)
        lo++;
    while (hi >= lo && centre[hi] > v + DENOISE_RADIUS)
        hi--;
    *first = lo;
    *last = hi;
}

static void phase_gather(void *arg, int y)
{
    denoise_job *j = arg;
    int r0, r1;
    centres_holding(j->cy, j->ncy, y, &r0, &r1);
    const int bands = j->pass ? 1 : BANDWIDTH_COUNT, fits = 2 * bands;
    const int first = j->pass ? SECOND_PASS : 0;
    float *const *distance = j->pass ? j->distance2 : j->distance;
    const float *betas = j->pass ? j->beta2 : j->beta;
    for (int x = 0; x < j->w; x++) {
        int c0, c1;
        centres_holding(j->cx, j->ncx, x, &c0, &c1);
        double sum[FILTERS][3] = {{0}}, wsum[FILTERS] = {0};
        for (int row = r0; row <= r1; row++) {
            for (int col = c0; col <= c1; col++) {
                size_t c = (size_t)row * (size_t)j->ncx + (size_t)col;
                int idx = (y - j->cy[row] + DENOISE_RADIUS) * DENOISE_SIDE +
                          (x - j->cx[col] + DENOISE_RADIUS);
                float xrow[DENOISE_DIM];
                denoise_design_row(j->features, j->w, x, y, j->cx[col], j->cy[row], xrow);
                for (int h = 0; h < 2; h++) {
                    float w1 = patch_weight(distance[1 - h][c * DENOISE_WINDOW + (size_t)idx], j->pass);
                    for (int k = 0; k < bands; k++) {
                        int f = h * bands + k;
                        float w = j->pass ? w1 : bandwidth_weight(w1, k);
                        if (!(w > 0.0f))
                            continue;
                        const float *beta = &betas[(c * (size_t)fits + (size_t)f) * DENOISE_BETA];
                        float pred[3] = {0.0f, 0.0f, 0.0f};
                        for (int i = 0; i < DENOISE_DIM; i++)
                            for (int ch = 0; ch < 3; ch++)
                                pred[ch] += xrow[i] * beta[i * 3 + ch];
                        for (int ch = 0; ch < 3; ch++)
                            sum[f][ch] += (double)(w * pred[ch]);
                        wsum[f] += w;
                    }
                }
            }
        }
        size_t p = pixel_index(j, x, y);
        for (int f = 0; f < fits; f++)
            for (int ch = 0; ch < 3; ch++)
                /* wsum > 0: the nearest centre's window holds p, and a half's
                 * own patch distance to itself is ≤ 0 (weight 1) only at the
                 * centre; elsewhere a weight can underflow, so fall back to the
                 * half's own value. */
                j->filtered[(p * ALL_FILTERS + (size_t)(first + f)) * 3 + (size_t)ch] =
                    wsum[f] > 0.0 ? (float)(sum[f][ch] / wsum[f])
                                  : j->half[f / bands][3 * p + (size_t)ch];
    }
}

/* The guides of the second pass: each half's first-pass result at
 * k = GUIDE_BANDWIDTH, and from here on the distances, fits and gather
 * are the second pass's (a one-item phase: j->pass is read by later
 * phases only). */
static void phase_guide(void *arg, int item)
{
    denoise_job *j = arg;
    (void)item;
    size_t n = (size_t)j->w * (size_t)j->h;
    for (size_t p = 0; p < n; p++)
        for (int h = 0; h < 2; h++)
            memcpy(&j->guide[h][3 * p],
                   &j->filtered[(p * ALL_FILTERS + (size_t)(h * BANDWIDTH_COUNT + GUIDE_BANDWIDTH)) * 3],
                   3 * sizeof(float));
    j->pass = 1;
}

/* The guides' variance per channel: (a−b)²/2 box-filtered 3×3, as for the
 * raw halves (the two guides' noise is nearly independent: each saw the
 * other half only through its weights). */
static void phase_guide_variance(void *arg, int y)
{
    denoise_job *j = arg;
    for (int x = 0; x < j->w; x++) {
        double sum[3] = {0};
        int n = 0;
        for (int qy = y - 1; qy <= y + 1; qy++)
            for (int qx = x - 1; qx <= x + 1; qx++) {
                if (qx < 0 || qy < 0 || qx >= j->w || qy >= j->h)
                    continue;
                size_t q = pixel_index(j, qx, qy);
                for (int c = 0; c < 3; c++) {
                    double d = j->guide[0][3 * q + (size_t)c] - j->guide[1][3 * q + (size_t)c];
                    sum[c] += 0.5 * d * d;
                }
                n++;
            }
        for (int c = 0; c < 3; c++)
            j->guide_var[3 * pixel_index(j, x, y) + (size_t)c] = (float)(sum[c] / n);
    }
}

/* ------------------------------------------------------------ 5: selection */

/* The filtered halves of candidate k (not the raw one) in `filtered`. */
static const float *candidate_half(const denoise_job *j, size_t p, int k, int h)
{
    int f = k == PASS2_CANDIDATE ? SECOND_PASS + h : h * BANDWIDTH_COUNT + k;
    return &j->filtered[(p * ALL_FILTERS + (size_t)f) * 3];
}

static void candidate_color(const denoise_job *j, size_t p, int k, float *rgb)
{
    if (k == RAW_CANDIDATE) {
        memcpy(rgb, &j->base[3 * p], 3 * sizeof(float));
        return;
    }
    const float *a = candidate_half(j, p, k, 0), *b = candidate_half(j, p, k, 1);
    for (int c = 0; c < 3; c++)
        rgb[c] = 0.5f * (a[c] + b[c]);
}

/* The squared error of a candidate's value (F_a + F_b)/2 that options->error
 * reports (README "Error estimate"), from its filtered halves F_a, F_b and
 * the halves a, b as rendered (before the outlier cut: the cut's own bias,
 * which every candidate shares with the cut halves, is part of the error).
 * F_a sees b only through its weights, so with a and b independent
 *     E[(F_a − b)²] = MSE(F_a) + Var(b),  Var(b) = Var(a) ≈ (a − b)²/2,
 *     MSE((F_a + F_b)/2) = MSE(F_a) − Var(F_a)/2,  Var(F_a)/2 ≈ (F_a − F_b)²/4
 * (their noise is nearly independent; a bias they share cancels in F_a −
 * F_b). The selection's term (phase_error) counts a shared bias half and
 * compares with the cut halves, which serves choosing (every candidate is
 * compared alike) but reads 0.14–0.24× the truth on materials. It is taken
 * per channel: the relMSE it estimates is measured per channel, and where
 * the image is coloured the luminance's relative error is the smaller (on
 * cornell 128² the denoised image's RGB relMSE is 1.08–1.24× its
 * luminance's, and the luminance estimate read 0.59 and 0.55× the RGB
 * truth at 4 and 8 spp; per channel 0.58 and 0.57, bench/README.md "Error
 * estimate"). */
static float report_term(float fa, float fb, float a, float b)
{
    return 0.5f * ((fa - b) * (fa - b) + (fb - a) * (fb - a)) - 0.5f * (a - b) * (a - b) -
           0.25f * (fa - fb) * (fa - fb);
}

/* The error terms in use: the report terms only when options->error is asked for. */
static int error_terms(const denoise_job *j)
{
    return j->out_error ? ERROR_TERMS : CANDIDATES;
}

static void phase_error(void *arg, int y)
{
    denoise_job *j = arg;
    for (int x = 0; x < j->w; x++) {
        size_t p = pixel_index(j, x, y);
        float v = j->var_lum[p];
        float *e = &j->error_raw[p * ERROR_TERMS];
        float la = luminance(&j->half[0][3 * p]), lb = luminance(&j->half[1][3 * p]);
        const float *ra = &j->raw_half[0][3 * p], *rb = &j->raw_half[1][3 * p]; /* before the cut */
        for (int k = 0; k < RAW_CANDIDATE; k++) {
            const float *ca = candidate_half(j, p, k, 0), *cb = candidate_half(j, p, k, 1);
            float fa = luminance(ca), fb = luminance(cb);
            /* Each filtered half against the other raw half, which its values
             * never saw: E[(F_a − b)²] = MSE(F_a) + Var(b) (b enters F_a only
             * through its weights), Var(b) = 2 Var(c). The mean of the two
             * halves has about half their error (their noise is independent). */
            e[k] = 0.25f * ((fa - lb) * (fa - lb) + (fb - la) * (fb - la)) - v;
            if (j->out_error)
                for (int c = 0; c < 3; c++)
                    e[REPORT_TERM + 3 * k + c] = report_term(ca[c], cb[c], ra[c], rb[c]);
        }
        e[RAW_CANDIDATE] = v;
        if (j->out_error) {
            for (int c = 0; c < 3; c++)
                e[REPORT_TERM + 3 * RAW_CANDIDATE + c] = 0.25f * (ra[c] - rb[c]) * (ra[c] - rb[c]);
            /* box-filtered: > 0 if any half in the box was cut */
            e[CUT_TERM] = la < j->lum[3 * p] || lb < j->lum[3 * p + 1] ? 1.0f : 0.0f;
        }
    }
}

/* The error terms summed over the ERROR_RADIUS row neighbours (the
 * horizontal half of a separable box filter). */
static void phase_error_rows(void *arg, int y)
{
    denoise_job *j = arg;
    const int terms = error_terms(j);
    for (int x = 0; x < j->w; x++) {
        float sum[ERROR_TERMS] = {0};
        for (int qx = x - ERROR_RADIUS; qx <= x + ERROR_RADIUS; qx++) {
            if (qx < 0 || qx >= j->w)
                continue;
            const float *e = &j->error_raw[pixel_index(j, qx, y) * ERROR_TERMS];
            for (int k = 0; k < terms; k++)
                sum[k] += e[k];
        }
        memcpy(&j->error_rows[pixel_index(j, x, y) * ERROR_TERMS], sum, sizeof sum);
    }
}

static void phase_select(void *arg, int y)
{
    denoise_job *j = arg;
    int y0 = y - ERROR_RADIUS < 0 ? 0 : y - ERROR_RADIUS;
    int y1 = y + ERROR_RADIUS >= j->h ? j->h - 1 : y + ERROR_RADIUS;
    const int terms = error_terms(j);
    for (int x = 0; x < j->w; x++) {
        float sum[ERROR_TERMS] = {0};
        for (int qy = y0; qy <= y1; qy++) {
            const float *e = &j->error_rows[pixel_index(j, x, qy) * ERROR_TERMS];
            for (int k = 0; k < terms; k++)
                sum[k] += e[k];
        }
        int x0 = x - ERROR_RADIUS < 0 ? 0 : x - ERROR_RADIUS;
        int x1 = x + ERROR_RADIUS >= j->w ? j->w - 1 : x + ERROR_RADIUS;
        float n = (float)((x1 - x0 + 1) * (y1 - y0 + 1));
        size_t p = pixel_index(j, x, y);
        int best = 0;
        float *err = &j->error[p * ERROR_TERMS];
        for (int k = 0; k < terms; k++)
            err[k] = sum[k] / n;
        for (int k = 0; k < CANDIDATES; k++)
            if (err[k] < err[best])
                best = k;
        j->choice[p] = (uint8_t)best;
    }
}

/* The error options->error reports for candidate k at p. A filtered
 * candidate's is its report term (report_term) box-filtered 5×5 with the
 * selection's, bounded:
 *  - above by the raw image's error there, the larger of its box error and
 *    the pixel's own (a − b)²/4: the raw image is a candidate, so a
 *    selection that works never does much worse, and a box holding one
 *    pixel where the candidate extrapolated wildly (a pixel that did not
 *    choose it) no longer carries that pixel's error to the 24 others (on
 *    smallpt at 16 spp 15 pixels held 58 % of the old estimate);
 *  - below by 0 where a half was cut in the box (phase_outlier cuts a half
 *    to the other half's value + 6σ, so there F_a and b are correlated and
 *    the term reads low: without this bound smallpt at 4 spp read 0.08×
 *    the truth), elsewhere by minus the upper bound (an unbiased term, so
 *    symmetric; it keeps a few heavy-tailed pixels around smallpt's light,
 *    −100 to −290 relative each, from taking the image's mean below 0).
 * The raw candidate reports the pixel's own (a − b)²/4 of the cut halves,
 * whose mean its value is. */
static float candidate_error(const denoise_job *j, size_t p, int k, int c)
{
    float d = j->half[0][3 * p + (size_t)c] - j->half[1][3 * p + (size_t)c];
    float own = 0.25f * d * d;
    if (k == RAW_CANDIDATE)
        return own;
    const float *e = &j->error[p * ERROR_TERMS];
    float bound = fmaxf(e[REPORT_TERM + 3 * RAW_CANDIDATE + c], own);
    float floor = e[CUT_TERM] > 0.0f ? 0.0f : -bound;
    return fmaxf(floor, fminf(e[REPORT_TERM + 3 * k + c], bound));
}

static void phase_output(void *arg, int y)
{
    denoise_job *j = arg;
    for (int x = 0; x < j->w; x++) {
        int votes[CANDIDATES] = {0}, n = 0;
        for (int qy = y - CHOICE_RADIUS; qy <= y + CHOICE_RADIUS; qy++) {
            if (qy < 0 || qy >= j->h)
                continue;
            for (int qx = x - CHOICE_RADIUS; qx <= x + CHOICE_RADIUS; qx++) {
                if (qx < 0 || qx >= j->w)
                    continue;
                votes[j->choice[pixel_index(j, qx, qy)]]++;
                n++;
            }
        }
        size_t p = pixel_index(j, x, y);
        float rgb[3] = {0}, err[3] = {0};
        for (int k = 0; k < CANDIDATES; k++) {
            if (!votes[k])
                continue;
            float share = (float)votes[k] / (float)n, c[3];
            candidate_color(j, p, k, c);
            for (int ch = 0; ch < 3; ch++) {
                rgb[ch] += share * c[ch];
                if (j->out_error)
                    err[ch] += share * candidate_error(j, p, k, ch);
            }
        }
        memcpy(&j->out[3 * p], rgb, sizeof rgb);
        if (j->out_error)
            memcpy(&j->out_error[3 * p], err, sizeof err);
    }
}

/* ------------------------------------------------------------ 6: energy */

/* The residual r = colour − output of every pixel (what the filter moved
 * or dropped: the cut fireflies' excess, a filter whose columns do not sum
 * to one) goes back to the whole image in proportion to the output: pixel
 * p gets max(out_p, 0)·Σr/Σmax(out, 0) (uniformly, Σr/pixels, where the
 * image has no positive output). So the image keeps the colour's sum
 * exactly, and the cut's excess, which belongs to the surfaces whose rare
 * paths made it, is not concentrated next to where the cut happened.
 * Returning it within a box of radius 16 instead (as before 2026-12-18)
 * put a highlight's cut fireflies on the background around a sphere:
 * materials 660×560 at 16 spp, one render, denoised relMSE 0.051 (box 16),
 * 0.034 (32), 0.028 (64), 0.021 (the whole image; 0.017 with nothing
 * returned, but 10 % of the image's energy lost); cornell 256² at 4 / 16
 * spp 6.73e-3 / 2.92e-3 (box 16) against 5.87e-3 / 2.61e-3, smallpt
 * 256×192 1.19e-2 / 3.37e-3 against 1.16e-2 / 3.28e-3 (two seeds each).
 * Pass 1: per row, Σmax(out, 0) and Σr per channel, in double. */
static void phase_energy_rows(void *arg, int y)
{
    denoise_job *j = arg;
    double sum[6] = {0};
    for (int x = 0; x < j->w; x++) {
        size_t p = pixel_index(j, x, y);
        for (int c = 0; c < 3; c++) {
            float o = j->out[3 * p + (size_t)c];
            sum[c] += o > 0.0f ? o : 0.0f;
            sum[3 + c] += (double)j->in->color[3 * p + (size_t)c] - o;
        }
    }
    memcpy(&j->energy_rows[6 * (size_t)y], sum, sizeof sum);
}

/* Pass 2 (one item): the image's sums, adding the rows in order, so the
 * result does not depend on the thread count. */
static void phase_energy_total(void *arg, int item)
{
    denoise_job *j = arg;
    (void)item;
    for (int c = 0; c < 6; c++)
        j->energy_total[c] = 0.0;
    for (int y = 0; y < j->h; y++)
        for (int c = 0; c < 6; c++)
            j->energy_total[c] += j->energy_rows[6 * (size_t)y + (size_t)c];
}

/* Pass 3: every pixel takes its share. */
static void phase_energy_gain(void *arg, int y)
{
    denoise_job *j = arg;
    const double *t = j->energy_total;
    double pixels = (double)j->w * (double)j->h;
    for (int x = 0; x < j->w; x++) {
        float *o = &j->out[3 * pixel_index(j, x, y)];
        for (int c = 0; c < 3; c++) {
            double positive = o[c] > 0.0f ? o[c] : 0.0f;
            bool lit = t[c] > 1e-12;
            o[c] = (float)(o[c] + (lit ? positive * (t[3 + c] / t[c]) : t[3 + c] / pixels));
        }
    }
}

/* ------------------------------------------------------------ 6b: energy within a box */

/* With options->standin (the error estimate's stand-in for the true image,
 * src/cli/progress.c) the output before step 6 is also written there with
 * its residual returned within the box of RT_DENOISE_STANDIN_RADIUS around
 * each pixel: what the whole-image return gains for the image it loses as
 * a stand-in, which should keep a rare path's energy near the pixels that
 * found it (cornell 128² at 4 spp, the raw estimate with the whole-image
 * stand-in 1.35× the truth, with the box's 1.22×; materials 660×560 2.32×
 * against 1.17×). */

/* The clipped box of the energy radius around v on an axis of n pixels. */
static void box_span(const denoise_job *j, int v, int n, int *lo, int *hi)
{
    (void)j;
    *lo = v - RT_DENOISE_STANDIN_RADIUS < 0 ? 0 : v - RT_DENOISE_STANDIN_RADIUS;
    *hi = v + RT_DENOISE_STANDIN_RADIUS >= n ? n - 1 : v + RT_DENOISE_STANDIN_RADIUS;
}

/* `in` (6 floats a pixel) summed over the row neighbours of the box. */
static void box_rows_sum(const denoise_job *j, const float *in, int y, float *out)
{
    for (int x = 0; x < j->w; x++) {
        double sum[6] = {0};
        int x0, x1;
        box_span(j, x, j->w, &x0, &x1);
        for (int qx = x0; qx <= x1; qx++)
            for (int c = 0; c < 6; c++)
                sum[c] += in[6 * pixel_index(j, qx, y) + (size_t)c];
        for (int c = 0; c < 6; c++)
            out[6 * pixel_index(j, x, y) + (size_t)c] = (float)sum[c];
    }
}

/* `rows` (energy_box_rows' result) summed over the column neighbours. */
static void box_sum(const denoise_job *j, const float *rows, int x, int y, double *sum)
{
    int y0, y1;
    box_span(j, y, j->h, &y0, &y1);
    for (int c = 0; c < 6; c++)
        sum[c] = 0.0;
    for (int qy = y0; qy <= y1; qy++)
        for (int c = 0; c < 6; c++)
            sum[c] += rows[6 * pixel_index(j, x, qy) + (size_t)c];
}

/* The residual r = colour − output of every pixel q goes back to the
 * pixels p of the (2·radius+1)² box around q, in proportion to
 * their output: p gets r_q · max(out_p, 0) / D_q with D_q the box's sum of
 * max(out, 0) (uniformly, r_q / |box|, where D_q is 0). The shares of one
 * q sum to one, so the image keeps the colour's sum exactly, and what the
 * filter moved or dropped (a firefly's excess, a filter whose columns do
 * not sum to one) stays within the radius of where it was. The boxes are
 * symmetric (q in box(p) ⇔ p in box(q)), so a pixel's gain is a box sum of
 * its neighbours' r_q / D_q (phase_box_gain).
 * Pass 1: per pixel, max(out, 0) and the residual, for the row sums. */
static void phase_box_residual(void *arg, int y)
{
    denoise_job *j = arg;
    if (!j->standin)
        return;
    memcpy(&j->standin[3 * pixel_index(j, 0, y)], &j->out[3 * pixel_index(j, 0, y)],
           3 * (size_t)j->w * sizeof(float));
    for (int x = 0; x < j->w; x++) {
        size_t p = pixel_index(j, x, y);
        for (int c = 0; c < 3; c++) {
            float o = j->standin[3 * p + (size_t)c];
            j->box_energy[6 * p + (size_t)c] = o > 0.0f ? o : 0.0f;
            j->box_energy[6 * p + 3 + (size_t)c] = j->in->color[3 * p + (size_t)c] - o;
        }
    }
}

static void phase_box_rows(void *arg, int y)
{
    denoise_job *j = arg;
    if (!j->standin)
        return;
    box_rows_sum(j, j->box_energy, y, j->box_rows);
}

/* Pass 2: per pixel q, its residual's shares: r_q / D_q (per unit of
 * output) and r_q / |box| (uniform, where D_q is 0). */
static void phase_box_shares(void *arg, int y)
{
    denoise_job *j = arg;
    if (!j->standin)
        return;
    int y0, y1;
    box_span(j, y, j->h, &y0, &y1);
    for (int x = 0; x < j->w; x++) {
        double sum[6];
        box_sum(j, j->box_rows, x, y, sum);
        int x0, x1;
        box_span(j, x, j->w, &x0, &x1);
        double count = (double)((x1 - x0 + 1) * (y1 - y0 + 1));
        size_t p = pixel_index(j, x, y);
        for (int c = 0; c < 3; c++) {
            double r = j->box_energy[6 * p + 3 + (size_t)c];
            bool lit = sum[c] > 1e-12;
            j->box_shares[6 * p + (size_t)c] = lit ? (float)(r / sum[c]) : 0.0f;
            j->box_shares[6 * p + 3 + (size_t)c] = lit ? 0.0f : (float)(r / count);
        }
    }
}

static void phase_box_share_rows(void *arg, int y)
{
    denoise_job *j = arg;
    if (!j->standin)
        return;
    box_rows_sum(j, j->box_shares, y, j->box_rows);
}

/* Pass 3: every pixel gathers its shares of the residuals around it. */
static void phase_box_gain(void *arg, int y)
{
    denoise_job *j = arg;
    if (!j->standin)
        return;
    for (int x = 0; x < j->w; x++) {
        double sum[6];
        box_sum(j, j->box_rows, x, y, sum);
        float *o = &j->standin[3 * pixel_index(j, x, y)];
        for (int c = 0; c < 3; c++) {
            double positive = o[c] > 0.0f ? o[c] : 0.0f;
            o[c] = (float)(o[c] + positive * sum[c] + sum[3 + c]);
        }
    }
}

/* ------------------------------------------------------------ driver */

static rt_status check_buffer(const float *b, const char *name, size_t count, int width,
                              int channels, rt_error *err)
{
    if (!b)
        return rt_error_format(err, "rt_denoise: the %s buffer is NULL", name);
    for (size_t i = 0; i < count; i++)
        if (!isfinite(b[i])) {
            size_t p = i / (size_t)channels;
            return rt_error_format(err, "rt_denoise: the %s buffer has a non-finite value at pixel (%zu, %zu)",
                                   name, p % (size_t)width, p / (size_t)width);
        }
    return RT_OK;
}

static rt_status check_input(const rt_denoise_input *in, const float *out, rt_error *err)
{
    if (!in || !out)
        return rt_error_format(err, "rt_denoise: %s is NULL", in ? "the output" : "the input");
    if (in->width <= 0 || in->height <= 0 || in->width > RT_MAX_IMAGE_SIDE ||
        in->height > RT_MAX_IMAGE_SIDE ||
        (uint64_t)in->width * (uint64_t)in->height > RT_MAX_IMAGE_PIXELS)
        return rt_error_format(err, "rt_denoise: image size %d×%d is out of range", in->width,
                               in->height);
    size_t n = (size_t)in->width * (size_t)in->height;
    struct {
        const float *b;
        const char *name;
        int channels;
    } buffers[] = {{in->color, "color", 3},   {in->half[0], "even half", 3},
                   {in->half[1], "odd half", 3}, {in->albedo, "albedo", 3},
                   {in->normal, "normal", 3}, {in->depth, "depth", 1}};
    for (size_t i = 0; i < sizeof buffers / sizeof buffers[0]; i++) {
        rt_status s = check_buffer(buffers[i].b, buffers[i].name, n * (size_t)buffers[i].channels,
                                   in->width, buffers[i].channels, err);
        if (s != RT_OK)
            return s;
        const float *lo = buffers[i].b, *hi = lo + n * (size_t)buffers[i].channels;
        if (out < hi && out + 3 * n > lo)
            return rt_error_format(err, "rt_denoise: the output overlaps the %s buffer",
                                   buffers[i].name);
    }
    return RT_OK;
}

/* The centres of one axis: every DENOISE_STRIDE pixels, and the last pixel. */
static int *centre_axis(int size, int *count)
{
    int n = (size - 1) / DENOISE_STRIDE + 1;
    if ((n - 1) * DENOISE_STRIDE < size - 1)
        n++;
    int *c = malloc(sizeof(int) * (size_t)n);
    if (!c)
        return NULL;
    for (int i = 0; i < n; i++)
        c[i] = i * DENOISE_STRIDE < size ? i * DENOISE_STRIDE : size - 1;
    *count = n;
    return c;
}

static void job_free(denoise_job *j)
{
    free(j->raw_half[0]);
    free(j->raw_half[1]);
    free(j->lum);
    free(j->half[0]);
    free(j->half[1]);
    free(j->base);
    free(j->energy_rows);
    free(j->box_energy);
    free(j->box_shares);
    free(j->box_rows);
    free(j->difference);
    free(j->var_half);
    free(j->var_lum);
    free(j->features);
    free(j->cx);
    free(j->cy);
    free(j->distance[0]);
    free(j->distance[1]);
    free(j->beta);
    free(j->filtered);
    free(j->guide[0]);
    free(j->guide[1]);
    free(j->guide_var);
    free(j->distance2[0]);
    free(j->distance2[1]);
    free(j->beta2);
    free(j->error_raw);
    free(j->error_rows);
    free(j->error);
    free(j->choice);
}

static float *float_array(size_t count) { return malloc(count * sizeof(float)); }

static bool job_alloc(denoise_job *j)
{
    size_t n = (size_t)j->w * (size_t)j->h;
    j->cx = centre_axis(j->w, &j->ncx);
    j->cy = centre_axis(j->h, &j->ncy);
    if (!j->cx || !j->cy)
        return false;
    size_t centres = (size_t)j->ncx * (size_t)j->ncy;
    j->raw_half[0] = float_array(3 * n);
    j->raw_half[1] = float_array(3 * n);
    j->lum = float_array(3 * n);
    j->half[0] = float_array(3 * n);
    j->half[1] = float_array(3 * n);
    j->base = float_array(3 * n);
    j->energy_rows = malloc(6 * (size_t)j->h * sizeof(double));
    j->difference = float_array(4 * n);
    j->var_half = float_array(3 * n);
    j->var_lum = float_array(n);
    j->features = float_array(DENOISE_FEATURES * n);
    j->distance[0] = float_array(centres * DENOISE_WINDOW);
    j->distance[1] = float_array(centres * DENOISE_WINDOW);
    j->beta = float_array(centres * FILTERS * DENOISE_BETA);
    j->filtered = float_array(n * ALL_FILTERS * 3);
    j->guide[0] = float_array(3 * n);
    j->guide[1] = float_array(3 * n);
    j->guide_var = float_array(3 * n);
    j->distance2[0] = float_array(centres * DENOISE_WINDOW);
    j->distance2[1] = float_array(centres * DENOISE_WINDOW);
    j->beta2 = float_array(centres * 2 * DENOISE_BETA);
    j->error_raw = float_array(n * ERROR_TERMS);
    j->error_rows = float_array(n * ERROR_TERMS);
    j->error = float_array(n * ERROR_TERMS);
    j->choice = malloc(n);
    if (j->standin) {
        j->box_energy = float_array(6 * n);
        j->box_shares = float_array(6 * n);
        j->box_rows = float_array(6 * n);
        if (!j->box_energy || !j->box_shares || !j->box_rows)
            return false;
    }
    return j->raw_half[0] && j->raw_half[1] && j->lum && j->base && j->half[0] && j->half[1] &&
           j->energy_rows && j->difference && j->var_half && j->var_lum && j->features &&
           j->distance[0] && j->distance[1] && j->beta && j->filtered && j->guide[0] &&
           j->guide[1] && j->guide_var && j->distance2[0] && j->distance2[1] && j->beta2 &&
           j->error_raw && j->error_rows && j->error && j->choice;
}

rt_status rt_denoise(const rt_denoise_input *input, const rt_denoise_options *options,
                     float *out, rt_error *err)
{
    rt_status status = check_input(input, out, err);
    if (status != RT_OK)
        return status;
    const rt_denoise_options none = {0, NULL, NULL, NULL, NULL};
    const rt_denoise_options *o = options ? options : &none;
    if (o->standin && o->standin < out + 3 * (size_t)input->width * (size_t)input->height &&
        out < o->standin + 3 * (size_t)input->width * (size_t)input->height)
        return rt_error_format(err, "rt_denoise: the stand-in overlaps the output");
    denoise_job j = {.in = input, .w = input->width, .h = input->height, .out = out,
                     .out_error = o->error, .standin = o->standin};
    if (!job_alloc(&j)) {
        job_free(&j);
        rt_error_format(err, "rt_denoise: out of memory for a %d×%d image", j.w, j.h);
        return RT_ERR_NOMEM;
    }
    struct {
        denoise_item_fn fn;
        int items;
    } phases[] = {{phase_difference, j.h}, {phase_outlier, j.h}, {phase_prepare, j.h}, {phase_distance, j.ncy},
                  {phase_fit, j.ncy},      {phase_gather, j.h},
                  {phase_guide, 1},        {phase_guide_variance, j.h}, {phase_distance, j.ncy},
                  {phase_fit, j.ncy},      {phase_gather, j.h},  {phase_error, j.h},
                  {phase_error_rows, j.h}, {phase_select, j.h},     {phase_output, j.h},
                  {phase_box_residual, j.h}, {phase_box_rows, j.h}, {phase_box_shares, j.h},
                  {phase_box_share_rows, j.h}, {phase_box_gain, j.h},
                  {phase_energy_rows, j.h}, {phase_energy_total, 1}, {phase_energy_gain, j.h}};
    status = RT_OK;
    for (size_t i = 0; i < sizeof phases / sizeof phases[0]; i++)
        if (!denoise_parallel(o->threads, phases[i].items, phases[i].fn, &j, o->cancelled,
                              o->context)) {
            status = RT_ERR_CANCELLED;
            rt_error_format(err, "rt_denoise: cancelled");
            break;
        }
    job_free(&j);
    return status;
}
