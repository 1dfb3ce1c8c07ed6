/* film.c — per-pixel accumulation, splats, adaptive state and the display.
 *
 * A pixel's samples arrive in sample-index order from one thread, so its
 * double sums are bit-identical for any thread count, tile order or split
 * of the samples into passes.
 *
 * Adaptive sampling without bias: the pixel's value is the mean of its
 * first N estimating samples (indices 0..N−1 of its own sampler), and the
 * stopping time N is decided by other samples only. After every
 * FILM_DECIDING_RATIO-th estimating sample the renderer traces one deciding
 * sample: the same estimator, its numbers from an independently scrambled
 * stream of the same sampler (sampler_stream(DECIDING_STREAM): another
 * Owen scramble and index shuffle, still a pure function of (pixel, index,
 * dimension, seed)), no splats. At every multiple of ADAPTIVE_STRIDE
 * estimating samples n ≥ min_spp the pixel stops once the deciding
 * samples' standard deviation s_d (from their n_d = n / ratio samples)
 * predicts a standard error s_d / √n below target_error × their mean (with
 * a floor for black pixels). Why this is unbiased: N is a function of the
 * deciding samples alone, which are independent of the estimating ones,
 * so E[mean of the first N estimating samples | N = n] = E[mean of n] = I
 * for every n (each sample of a scrambled Sobol or independent sequence
 * has the pixel's integral as its expectation), hence E[estimate] = I.
 * Deciding on the pixel's own samples instead stops more often after a run
 * of dark samples: 1–2.4 % too dark on smallpt (README). Owen-scrambled
 * Sobol samples of one sequence are stratified jointly, so the deciding
 * samples must come from another scramble, not from the odd indices of
 * the same one. Fewer deciding than estimating samples is as unbiased and
 * cheaper; bench/README.md measures the ratio at equal time. Light-traced
 * splats come only from estimating samples, whose light paths depend on
 * no stopping decision, so they stay unbiased too (total_store).
 *
 * Splats (light paths seen by the camera, integrator_path.c) land on any
 * pixel. Each tile keeps its own list, made sample index by sample index;
 * after the pass the lists are added in (sample index, tile, order made)
 * order to a buffer of their own, the same order for any thread count or
 * pass split, and the pixel's value is (its sum + its scaled splats) / its
 * count (total_store). */
#include "internal/film.h"

#include <stdlib.h>
#include <string.h>

#define ADAPTIVE_STRIDE 8
/* Radiance below this counts as black for the relative error test. */
#define ADAPTIVE_BLACK_LEVEL 1e-3

static size_t pixel_count(const film *f) { return (size_t)f->width * f->height; }

bool film_init(film *f, int width, int height, bool splats)
{
    memset(f, 0, sizeof *f);
    f->width = width;
    f->height = height;
    size_t n = pixel_count(f);
    f->sums = malloc(n * 3 * sizeof *f->sums);
    f->deciding_sums = malloc(n * 2 * sizeof *f->deciding_sums);
    f->deciding_counts = malloc(n * sizeof *f->deciding_counts);
    f->counts = malloc(n * sizeof *f->counts);
    f->converged = malloc(n);
    f->display = malloc(n * 4 * sizeof *f->display);
    pthread_mutex_init(&f->display_lock, NULL);
    if (!f->sums || !f->deciding_sums || !f->deciding_counts || !f->counts || !f->converged || !f->display ||
        !film_set_splats(f, splats)) {
        film_free(f);
        return false;
    }
    film_clear(f);
    return true;
}

void film_free(film *f)
{
    free(f->sums);
    free(f->splat_sums);
    free(f->totals);
    free(f->deciding_sums);
    free(f->deciding_counts);
    free(f->counts);
    free(f->converged);
    free(f->display);
    pthread_mutex_destroy(&f->display_lock);
    memset(f, 0, sizeof *f);
}

void film_clear(film *f)
{
    size_t n = pixel_count(f);
    memset(f->sums, 0, n * 3 * sizeof *f->sums);
    if (f->splat_sums) {
        memset(f->splat_sums, 0, n * 3 * sizeof *f->splat_sums);
        memset(f->totals, 0, n * 3 * sizeof *f->totals);
    }
    memset(f->deciding_sums, 0, n * 2 * sizeof *f->deciding_sums);
    memset(f->deciding_counts, 0, n * sizeof *f->deciding_counts);
    memset(f->counts, 0, n * sizeof *f->counts);
    memset(f->converged, 0, n);
    pthread_mutex_lock(&f->display_lock);
    memset(f->display, 0, n * 4 * sizeof *f->display);
    pthread_mutex_unlock(&f->display_lock);
    f->samples_total = 0;
}

bool film_set_splats(film *f, bool splats)
{
    if (splats == (f->splat_sums != NULL))
        return true;
    free(f->splat_sums);
    free(f->totals);
    f->splat_sums = f->totals = NULL;
    if (!splats)
        return true;
    size_t n = pixel_count(f);
    f->splat_sums = calloc(n * 3, sizeof *f->splat_sums);
    f->totals = calloc(n * 3, sizeof *f->totals);
    if (f->splat_sums && f->totals)
        return true;
    free(f->splat_sums);
    free(f->totals);
    f->splat_sums = f->totals = NULL;
    return false;
}

void film_set_adaptive(film *f, double target_error, int min_spp)
{
    f->target_error = target_error;
    f->min_spp = min_spp;
}

bool film_pixel_active(const film *f, size_t p, uint32_t spp)
{
    return f->counts[p] < spp && !f->converged[p];
}

void film_add_sample(film *f, size_t p, rt_vec3 L)
{
    f->sums[3 * p + 0] += L.x;
    f->sums[3 * p + 1] += L.y;
    f->sums[3 * p + 2] += L.z;
    f->counts[p]++;
}

bool film_wants_deciding_sample(const film *f, size_t p)
{
    return f->target_error > 0.0 && !f->converged[p] && f->counts[p] % FILM_DECIDING_RATIO == 0;
}

/* The stopping rule, on the deciding samples only (see the top). */
static bool pixel_converged(const film *f, size_t p)
{
    uint32_t n = f->counts[p], m = f->deciding_counts[p];
    if (n < (uint32_t)f->min_spp || n % ADAPTIVE_STRIDE != 0 || m < 2)
        return false;
    double mean = f->deciding_sums[2 * p] / m;
    double spread2 = fmax(0.0, f->deciding_sums[2 * p + 1] / m - mean * mean) * m / (m - 1);
    double standard_error = sqrt(spread2 / n);
    return standard_error <= f->target_error * fmax(mean, ADAPTIVE_BLACK_LEVEL);
}

void film_add_deciding_sample(film *f, size_t p, rt_vec3 L)
{
    double lum = vec3_luminance(L);
    f->deciding_sums[2 * p] += lum;
    f->deciding_sums[2 * p + 1] += lum * lum;
    f->deciding_counts[p]++;
    f->converged[p] = pixel_converged(f, p);
}

void film_splat_push(splat_list *list, uint32_t pixel, uint32_t index, rt_vec3 value)
{
    if (list->count == list->capacity) {
        size_t capacity = list->capacity ? 2 * list->capacity : 256;
        splat *items = realloc(list->items, capacity * sizeof *items);
        if (!items) {
            list->failed = true;
            return;
        }
        list->items = items;
        list->capacity = capacity;
    }
    list->items[list->count++] =
        (splat){pixel, index, {(float)value.x, (float)value.y, (float)value.z}};
}

/* totals = sums + splats, the splats scaled so that totals / count is the
 * pixel's camera mean plus its light-traced part Σ splats / (light paths
 * per pixel), whatever the pixel's own count (adaptive sampling): a sample
 * slot of every pixel traces a light path, so the light paths so far are
 * samples_total / (W·H) per pixel. With equal counts the scale is exactly
 * 1 (integers below 2⁵³). */
static void total_store(film *f, size_t p)
{
    double scale = f->samples_total > 0 ? (double)f->counts[p] * ((double)f->width * f->height) /
                                              (double)f->samples_total
                                        : 0.0;
    for (int c = 0; c < 3; c++)
        f->totals[3 * p + c] = f->sums[3 * p + c] + f->splat_sums[3 * p + c] * scale;
}

/* The display's RGBA of pixel p: the sum of its samples (and splats so
 * far) and their count. Under display_lock. */
static void display_store(film *f, size_t p)
{
    const double *sum = f->splat_sums ? &f->totals[3 * p] : &f->sums[3 * p];
    float *out = &f->display[4 * p];
    out[0] = (float)sum[0];
    out[1] = (float)sum[1];
    out[2] = (float)sum[2];
    out[3] = (float)f->counts[p];
}

void film_store_rect(film *f, int x0, int y0, int x1, int y1)
{
    pthread_mutex_lock(&f->display_lock);
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            size_t p = (size_t)y * f->width + x;
            if (f->splat_sums)
                total_store(f, p); /* this pass's splats come at its end */
            display_store(f, p);
        }
    pthread_mutex_unlock(&f->display_lock);
}

void film_display_fill(film *f, int x0, int y0, int x1, int y1, rt_vec3 value)
{
    pthread_mutex_lock(&f->display_lock);
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            float *out = &f->display[4 * ((size_t)y * f->width + x)];
            out[0] = (float)value.x;
            out[1] = (float)value.y;
            out[2] = (float)value.z;
            out[3] = 1.0f;
        }
    pthread_mutex_unlock(&f->display_lock);
}

bool film_merge_splats(film *f, splat_list *lists, int tile_count)
{
    bool ok = true;
    size_t *next = calloc((size_t)tile_count + 1, sizeof *next);
    if (!next)
        ok = false;
    for (int t = 0; t < tile_count; t++)
        ok = ok && !lists[t].failed;
    for (bool more = next != NULL; more;) {
        uint32_t lowest = UINT32_MAX;
        more = false;
        for (int t = 0; t < tile_count; t++)
            if (next[t] < lists[t].count && lists[t].items[next[t]].index <= lowest) {
                lowest = lists[t].items[next[t]].index;
                more = true;
            }
        for (int t = 0; more && t < tile_count; t++)
            for (; next[t] < lists[t].count && lists[t].items[next[t]].index == lowest; next[t]++) {
                const splat *s = &lists[t].items[next[t]];
                for (int c = 0; c < 3; c++)
                    f->splat_sums[3 * (size_t)s->pixel + c] += s->rgb[c];
            }
    }
    free(next);
    for (int t = 0; t < tile_count; t++)
        free(lists[t].items);
    size_t n = pixel_count(f);
    pthread_mutex_lock(&f->display_lock);
    for (size_t p = 0; p < n; p++) {
        total_store(f, p);
        display_store(f, p);
    }
    pthread_mutex_unlock(&f->display_lock);
    return ok;
}

void film_copy_display(film *f, float *rgba)
{
    pthread_mutex_lock(&f->display_lock);
    memcpy(rgba, f->display, pixel_count(f) * 4 * sizeof *rgba);
    pthread_mutex_unlock(&f->display_lock);
}

const double *film_sums(const film *f) { return f->splat_sums ? f->totals : f->sums; }

void film_copy_radiance(const film *f, float *rgb)
{
    const double *sums = film_sums(f);
    size_t n = pixel_count(f);
    for (size_t p = 0; p < n; p++) {
        double scale = f->counts[p] ? 1.0 / f->counts[p] : 0.0;
        for (int c = 0; c < 3; c++)
            rgb[3 * p + c] = (float)(sums[3 * p + c] * scale);
    }
}

void film_sample_range(const film *f, uint32_t spp, uint32_t *lo, uint32_t *hi,
                       double *active_fraction)
{
    size_t n = pixel_count(f);
    uint32_t low = UINT32_MAX, high = 0;
    size_t active = 0;
    for (size_t p = 0; p < n; p++) {
        low = f->counts[p] < low ? f->counts[p] : low;
        high = f->counts[p] > high ? f->counts[p] : high;
        active += film_pixel_active(f, p, spp);
    }
    *lo = low;
    *hi = high;
    *active_fraction = n ? (double)active / (double)n : 0.0;
}
