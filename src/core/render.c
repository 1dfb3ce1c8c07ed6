/* render.c — the renderer: threads, tiles, passes and the accumulation.
 *
 * A pass hands 16×16 tiles to worker threads through an atomic counter. A
 * pixel belongs to one tile, so each pixel's samples are added by one thread
 * in sample-index order: the sums are bit-identical for any thread count,
 * tile order or split of the samples into passes. Every sample's random
 * numbers come from sampler_get(pixel, index, dimension, seed).
 *
 * Adaptive sampling: each pixel keeps the sum of its samples' luminance
 * squared; at every multiple of ADAPTIVE_STRIDE samples past min_spp it
 * compares the standard error of its mean luminance with target_error × the
 * mean (plus a floor for black pixels) and stops when below. The test depends
 * only on the pixel's own samples, so it is as reproducible as the rest.
 *
 * Splats (light paths seen by the camera, integrator_path.c) land on any
 * pixel. Each tile keeps its own list, made sample index by sample index;
 * after the pass the lists are added in (sample index, tile, order made)
 * order to a buffer of their own, the same order for any thread count or
 * pass split, and the pixel's value is (its sum + its scaled splats) / its
 * count (total_store). */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "internal/integrator.h"
#include "internal/text.h"
#include "internal/sampling.h"
#include "internal/tile_cull.h"

#define TILE_SIZE 16
#define ADAPTIVE_STRIDE 8
/* Radiance below this counts as black for the relative error test. */
#define ADAPTIVE_BLACK_LEVEL 1e-3

struct rt_renderer {
    const rt_scene *scene;
    render_context ctx;
    integrator_fn integrate;
    int threads;
    int width, height;

    double *sums;        /* 3 per pixel */
    double *splat_sums;  /* 3 per pixel when the plan splats, else NULL */
    double *totals;      /* sums + splat_sums, what rt_renderer_sums shows */
    double *luminance2;  /* sum of luminance² per pixel */
    uint32_t *counts;
    uint8_t *converged;  /* adaptive: 1 once the pixel stopped */
    float *display;      /* RGBA per pixel, guarded by display_lock */
    pthread_mutex_t display_lock;

    uint32_t sample_base; /* index of a pixel's first sample */
    atomic_bool cancel;
    uint64_t rays_total, samples_total, nonfinite_total;
    double seconds;
};

typedef struct pass {
    rt_renderer *renderer;
    int count;      /* samples per pixel to add (or preview block size) */
    bool preview;
    atomic_int next_tile;
    atomic_uint_fast64_t rays, samples, nonfinite;
    splat_list *tile_splats; /* one per tile when splatting, else NULL */
} pass;

void splat_list_push(splat_list *list, uint32_t pixel, uint32_t index, rt_vec3 value)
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

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Sub-pixel offset of sample `index` in pixel units, from the pixel's corner. */
static void filter_offset(const render_context *ctx, const sampler *s, double *dx, double *dy)
{
    if (ctx->plan.deterministic) {
        *dx = *dy = 0.5;
        return;
    }
    double u, v;
    sampler_get2(s, DIM_FILTER_X, &u, &v);
    switch (ctx->settings.filter) {
    case RT_FILTER_BOX:
        *dx = u;
        *dy = v;
        return;
    case RT_FILTER_TENT:
        *dx = 0.5 + sample_tent(u);
        *dy = 0.5 + sample_tent(v);
        return;
    case RT_FILTER_GAUSSIAN:
        *dx = 0.5 + sample_gaussian(u);
        *dy = 0.5 + sample_gaussian(v);
        return;
    case RT_FILTER_SMALLPT:
        /* smallpt takes its 2×2 sub-pixels in turn. */
        *dx = 0.5 + sample_smallpt(u, (int)(s->index & 1u));
        *dy = 0.5 + sample_smallpt(v, (int)((s->index >> 1) & 1u));
        return;
    }
    *dx = *dy = 0.5;
}

static rt_vec3 trace_sample(const rt_renderer *r, int x, int y, uint32_t index,
                            const sphere_subset *spheres, splat_list *splats, uint64_t *rays,
                            uint64_t *nonfinite)
{
    const render_context *ctx = &r->ctx;
    sampler s = {0};
    if (!ctx->plan.deterministic) /* a deterministic scene draws no random number */
        sampler_start(&s, ctx->settings.sampler, (uint32_t)(y * r->width + x), index,
                      ctx->settings.seed);
    double dx, dy;
    filter_offset(ctx, &s, &dx, &dy);
    double lu = 0.5, lv = 0.5;
    if (ctx->camera.aperture > 0.0)
        sampler_get2(&s, DIM_LENS_U, &lu, &lv);
    camera_sample camera = {camera_frame_ray(&ctx->camera, x + dx, y + dy, lu, lv), spheres};
    size_t splats_before = splats ? splats->count : 0;
    rt_vec3 L = r->integrate(ctx, &camera, &s, splats, rays);
    if (splats) /* a non-finite splat is dropped with its sample */
        for (size_t i = splats_before; i < splats->count; i++)
            if (!isfinite(splats->items[i].rgb[0] + splats->items[i].rgb[1] + splats->items[i].rgb[2])) {
                splats->count = splats_before;
                L = vec3_splat(NAN);
                break;
            }
    /* A non-finite sample would poison the pixel forever: it is dropped and
     * counted, and the tests assert that no shipped scene produces one. */
    if (vec3_is_finite(L))
        return L;
    (*nonfinite)++;
    return vec3_splat(0.0);
}

static bool pixel_converged(const rt_renderer *r, size_t p)
{
    const rt_integrator *in = &r->ctx.settings;
    uint32_t n = r->counts[p];
    if (n < (uint32_t)in->min_spp || n % ADAPTIVE_STRIDE != 0)
        return false;
    const double *sum = &r->sums[3 * p];
    double mean = vec3_luminance(vec3(sum[0], sum[1], sum[2])) / n;
    double variance = fmax(0.0, r->luminance2[p] / n - mean * mean) / (n - 1);
    double standard_error = sqrt(variance);
    return standard_error <= in->target_error * fmax(mean, ADAPTIVE_BLACK_LEVEL);
}

/* Adds one sample to pixel (x, y); false once the pixel needs no more. */
static bool add_sample(rt_renderer *r, int x, int y, const sphere_subset *spheres,
                       splat_list *splats, uint64_t *rays, uint64_t *samples, uint64_t *nonfinite)
{
    size_t p = (size_t)y * r->width + x;
    if (r->counts[p] >= (uint32_t)r->ctx.plan.samples_per_pixel || r->converged[p])
        return false;
    rt_vec3 L = trace_sample(r, x, y, r->sample_base + r->counts[p], spheres, splats, rays,
                             nonfinite);
    r->sums[3 * p + 0] += L.x;
    r->sums[3 * p + 1] += L.y;
    r->sums[3 * p + 2] += L.z;
    r->counts[p]++;
    (*samples)++;
    if (r->ctx.settings.target_error > 0.0) {
        double lum = vec3_luminance(L);
        r->luminance2[p] += lum * lum;
        r->converged[p] = pixel_converged(r, p);
    }
    return true;
}

/* totals = sums + splats, the splats scaled so that totals / count is the
 * pixel's camera mean plus its light-traced part Σ splats / (light paths
 * per pixel), whatever the pixel's own count (adaptive sampling): a sample
 * slot of every pixel traces a light path, so the light paths so far are
 * samples_total / (W·H) per pixel. With equal counts the scale is exactly
 * 1 (integers below 2⁵³). */
static void total_store(rt_renderer *r, size_t p)
{
    double scale = r->samples_total > 0 ? (double)r->counts[p] * ((double)r->width * r->height) /
                                              (double)r->samples_total
                                        : 0.0;
    for (int c = 0; c < 3; c++)
        r->totals[3 * p + c] = r->sums[3 * p + c] + r->splat_sums[3 * p + c] * scale;
}

/* The display's RGBA of pixel p: the sum of its samples (and splats so
 * far) and their count. Under display_lock. */
static void display_store(rt_renderer *r, size_t p)
{
    const double *sum = r->splat_sums ? &r->totals[3 * p] : &r->sums[3 * p];
    float *out = &r->display[4 * p];
    out[0] = (float)sum[0];
    out[1] = (float)sum[1];
    out[2] = (float)sum[2];
    out[3] = (float)r->counts[p];
}

static void render_tile_samples(rt_renderer *r, int x0, int y0, int x1, int y1, int count,
                                splat_list *splats, uint64_t *rays, uint64_t *samples,
                                uint64_t *nonfinite)
{
    int visible[TILE_CULL_MAX_SPHERES];
    sphere_subset subset = {visible, tile_cull_spheres(&r->ctx, x0, y0, x1, y1, visible)};
    const sphere_subset *spheres = subset.count >= 0 ? &subset : NULL;
    if (splats) {
        /* Sample index by sample index, so that the tile's splats come in
         * index order; each pixel still gets its samples in order. */
        for (int k = 0; k < count; k++)
            for (int y = y0; y < y1; y++)
                for (int x = x0; x < x1; x++)
                    add_sample(r, x, y, spheres, splats, rays, samples, nonfinite);
    } else {
        for (int y = y0; y < y1; y++)
            for (int x = x0; x < x1; x++)
                for (int k = 0; k < count; k++)
                    if (!add_sample(r, x, y, spheres, NULL, rays, samples, nonfinite))
                        break;
    }
    pthread_mutex_lock(&r->display_lock);
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            size_t p = (size_t)y * r->width + x;
            if (r->splat_sums)
                total_store(r, p); /* this pass's splats come at its end */
            display_store(r, p);
        }
    pthread_mutex_unlock(&r->display_lock);
}

/* Preview: one centred sample per block, written to the display only. */
static void render_tile_preview(rt_renderer *r, int x0, int y0, int x1, int y1, int block,
                                uint64_t *rays, uint64_t *nonfinite)
{
    for (int by = y0; by < y1; by += block)
        for (int bx = x0; bx < x1; bx += block) {
            int cx = bx + block / 2 < x1 ? bx + block / 2 : bx;
            int cy = by + block / 2 < y1 ? by + block / 2 : by;
            rt_vec3 L = trace_sample(r, cx, cy, 0, NULL, NULL, rays, nonfinite);
            pthread_mutex_lock(&r->display_lock);
            for (int y = by; y < by + block && y < y1; y++)
                for (int x = bx; x < bx + block && x < x1; x++) {
                    float *out = &r->display[4 * ((size_t)y * r->width + x)];
                    out[0] = (float)L.x;
                    out[1] = (float)L.y;
                    out[2] = (float)L.z;
                    out[3] = 1.0f;
                }
            pthread_mutex_unlock(&r->display_lock);
        }
}

static void *worker(void *arg)
{
    pass *job = arg;
    rt_renderer *r = job->renderer;
    int tile_size = job->preview ? TILE_SIZE * job->count : TILE_SIZE;
    int tiles_x = (r->width + tile_size - 1) / tile_size;
    int tiles_y = (r->height + tile_size - 1) / tile_size;
    uint64_t rays = 0, samples = 0, nonfinite = 0;
    for (;;) {
        if (atomic_load_explicit(&r->cancel, memory_order_relaxed))
            break;
        int tile = atomic_fetch_add(&job->next_tile, 1);
        if (tile >= tiles_x * tiles_y)
            break;
        int x0 = (tile % tiles_x) * tile_size, y0 = (tile / tiles_x) * tile_size;
        int x1 = x0 + tile_size < r->width ? x0 + tile_size : r->width;
        int y1 = y0 + tile_size < r->height ? y0 + tile_size : r->height;
        if (job->preview)
            render_tile_preview(r, x0, y0, x1, y1, job->count, &rays, &nonfinite);
        else
            render_tile_samples(r, x0, y0, x1, y1, job->count,
                                job->tile_splats ? &job->tile_splats[tile] : NULL, &rays, &samples,
                                &nonfinite);
    }
    atomic_fetch_add(&job->nonfinite, nonfinite);
    atomic_fetch_add(&job->rays, rays);
    atomic_fetch_add(&job->samples, samples);
    return NULL;
}

/* Adds the pass's splats in (sample index, tile, order made) order, then
 * refreshes every pixel's total and display. Each list is in index order:
 * a tile is always rendered whole (cancelling stops between tiles), so its
 * pixels share their sample count. False if a list ran out of memory (its
 * splats are lost, the render must report it). */
static bool merge_splats(rt_renderer *r, splat_list *lists, int tile_count)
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
                    r->splat_sums[3 * (size_t)s->pixel + c] += s->rgb[c];
            }
    }
    free(next);
    for (int t = 0; t < tile_count; t++)
        free(lists[t].items);
    size_t n = (size_t)r->width * r->height;
    pthread_mutex_lock(&r->display_lock);
    for (size_t p = 0; p < n; p++) {
        total_store(r, p);
        display_store(r, p);
    }
    pthread_mutex_unlock(&r->display_lock);
    return ok;
}

static rt_status run_pass(rt_renderer *r, int count, bool preview)
{
    double start = now_seconds();
    pass job = {.renderer = r, .count = count, .preview = preview};
    int tile_count = ((r->width + TILE_SIZE - 1) / TILE_SIZE) * ((r->height + TILE_SIZE - 1) / TILE_SIZE);
    if (r->splat_sums && !preview) {
        job.tile_splats = calloc((size_t)tile_count, sizeof *job.tile_splats);
        if (!job.tile_splats)
            return RT_ERR_NOMEM;
    }
    atomic_init(&job.next_tile, 0);
    atomic_init(&job.rays, 0);
    atomic_init(&job.samples, 0);
    atomic_init(&job.nonfinite, 0);
    pthread_t threads[RT_MAX_THREADS];
    int started = 0;
    for (int i = 1; i < r->threads; i++) {
        if (pthread_create(&threads[started], NULL, worker, &job) != 0)
            break; /* fewer threads is slower, never wrong */
        started++;
    }
    worker(&job); /* the calling thread works too */
    for (int i = 0; i < started; i++)
        pthread_join(threads[i], NULL);
    r->rays_total += atomic_load(&job.rays);
    r->samples_total += atomic_load(&job.samples);
    r->nonfinite_total += atomic_load(&job.nonfinite);
    bool splats_ok = !job.tile_splats || merge_splats(r, job.tile_splats, tile_count);
    free(job.tile_splats);
    r->seconds += now_seconds() - start;
    if (!splats_ok)
        return RT_ERR_NOMEM;
    return atomic_load(&r->cancel) ? RT_ERR_CANCELLED : RT_OK;
}

rt_status rt_renderer_render(rt_renderer *r, int count)
{
    atomic_store(&r->cancel, false);
    if (count < 1)
        return RT_OK;
    return run_pass(r, count, false);
}

rt_status rt_renderer_render_preview(rt_renderer *r, int block)
{
    atomic_store(&r->cancel, false);
    return run_pass(r, block < 1 ? 1 : block, true);
}

void rt_renderer_cancel(rt_renderer *r) { atomic_store(&r->cancel, true); }

bool rt_renderer_done(const rt_renderer *r)
{
    uint32_t target = (uint32_t)r->ctx.plan.samples_per_pixel;
    size_t n = (size_t)r->width * r->height;
    for (size_t p = 0; p < n; p++)
        if (r->counts[p] < target && !r->converged[p])
            return false;
    return true;
}

static void clear_accumulation(rt_renderer *r)
{
    size_t n = (size_t)r->width * r->height;
    memset(r->sums, 0, n * 3 * sizeof *r->sums);
    if (r->splat_sums) {
        memset(r->splat_sums, 0, n * 3 * sizeof *r->splat_sums);
        memset(r->totals, 0, n * 3 * sizeof *r->totals);
    }
    memset(r->luminance2, 0, n * sizeof *r->luminance2);
    memset(r->counts, 0, n * sizeof *r->counts);
    memset(r->converged, 0, n);
    pthread_mutex_lock(&r->display_lock);
    memset(r->display, 0, n * 4 * sizeof *r->display);
    pthread_mutex_unlock(&r->display_lock);
    r->rays_total = r->samples_total = r->nonfinite_total = 0;
    r->seconds = 0.0;
}

/* Splat buffers exist exactly when the plan splats. */
static bool splat_buffers_update(rt_renderer *r)
{
    bool wanted = r->ctx.plan.caustic_splats;
    if (wanted == (r->splat_sums != NULL))
        return true;
    free(r->splat_sums);
    free(r->totals);
    r->splat_sums = r->totals = NULL;
    if (!wanted)
        return true;
    size_t n = (size_t)r->width * r->height;
    r->splat_sums = calloc(n * 3, sizeof *r->splat_sums);
    r->totals = calloc(n * 3, sizeof *r->totals);
    if (r->splat_sums && r->totals)
        return true;
    free(r->splat_sums);
    free(r->totals);
    r->splat_sums = r->totals = NULL;
    return false;
}

static integrator_fn integrator_for(rt_integrator_type type)
{
    return type == RT_INTEGRATOR_PATH ? integrator_path : integrator_direct;
}

rt_status rt_renderer_create(const rt_scene *scene, int threads, rt_renderer **out, rt_error *err)
{
    *out = NULL;
    rt_renderer *r = calloc(1, sizeof *r);
    if (!r) {
        text_format(err->message, RT_ERROR_SIZE, "out of memory creating the renderer");
        return RT_ERR_NOMEM;
    }
    rt_status status = render_context_init(&r->ctx, scene, threads, NULL, err);
    if (status != RT_OK) {
        free(r);
        return status;
    }
    r->scene = scene;
    r->integrate = integrator_for(scene->integrator.type);
    r->threads = r->ctx.plan.threads;
    r->width = scene->width;
    r->height = scene->height;
    size_t n = (size_t)r->width * r->height;
    r->sums = malloc(n * 3 * sizeof *r->sums);
    r->luminance2 = malloc(n * sizeof *r->luminance2);
    r->counts = malloc(n * sizeof *r->counts);
    r->converged = malloc(n);
    r->display = malloc(n * 4 * sizeof *r->display);
    pthread_mutex_init(&r->display_lock, NULL);
    atomic_init(&r->cancel, false);
    if (!r->sums || !r->luminance2 || !r->counts || !r->converged || !r->display ||
        !splat_buffers_update(r)) {
        rt_renderer_free(r);
        text_format(err->message, RT_ERROR_SIZE, "out of memory for a %d×%d image", scene->width,
                 scene->height);
        return RT_ERR_NOMEM;
    }
    clear_accumulation(r);
    *out = r;
    return RT_OK;
}

void rt_renderer_free(rt_renderer *r)
{
    if (!r)
        return;
    render_context_free(&r->ctx);
    free(r->sums);
    free(r->splat_sums);
    free(r->totals);
    free(r->luminance2);
    free(r->counts);
    free(r->converged);
    free(r->display);
    pthread_mutex_destroy(&r->display_lock);
    free(r);
}

static rt_status reset(rt_renderer *r, bool keep_geometry, rt_error *err)
{
    const rt_scene *scene = r->scene;
    if (scene->width != r->width || scene->height != r->height) {
        text_format(err->message, RT_ERROR_SIZE,
                    "the image size changed: create a new renderer instead of resetting");
        return RT_ERR_INVALID;
    }
    render_context fresh;
    rt_status status = render_context_init(&fresh, scene, r->threads,
                                           keep_geometry ? &r->ctx.geometry : NULL, err);
    if (status != RT_OK)
        return status; /* the old context stays in place and usable */
    if (keep_geometry) {
        fresh.geometry_borrowed = false; /* now the new context's own */
        memset(&r->ctx.geometry, 0, sizeof r->ctx.geometry);
    }
    render_context_free(&r->ctx);
    r->ctx = fresh;
    r->integrate = integrator_for(scene->integrator.type);
    if (!splat_buffers_update(r)) {
        /* Keep a consistent renderer: without the buffers it cannot splat. */
        r->ctx.plan.caustic_splats = false;
        text_format(err->message, RT_ERROR_SIZE, "out of memory for the light-tracing buffers");
        clear_accumulation(r);
        return RT_ERR_NOMEM;
    }
    clear_accumulation(r);
    atomic_store(&r->cancel, false);
    return RT_OK;
}

rt_status rt_renderer_reset(rt_renderer *r, rt_error *err) { return reset(r, false, err); }

rt_status rt_renderer_reset_view(rt_renderer *r, rt_error *err) { return reset(r, true, err); }

rt_status rt_renderer_reset_spheres(rt_renderer *r, rt_error *err)
{
    if (r->scene->sphere_count != r->ctx.geometry.sphere_count)
        return reset(r, false, err);
    /* Before the context is rebuilt: its origin caches query the geometry. */
    scene_geometry_rebuild_spheres(&r->ctx.geometry, r->threads);
    return reset(r, true, err);
}

void rt_renderer_clear(rt_renderer *r)
{
    clear_accumulation(r);
    atomic_store(&r->cancel, false);
}

void rt_renderer_set_threads(rt_renderer *r, int threads)
{
    r->threads = render_thread_count(threads);
    r->ctx.plan.threads = r->threads;
}

void rt_renderer_plan_get(const rt_renderer *r, rt_render_plan *plan) { *plan = r->ctx.plan; }

void rt_renderer_stats_get(const rt_renderer *r, rt_render_stats *stats)
{
    size_t n = (size_t)r->width * r->height;
    uint32_t lo = UINT32_MAX, hi = 0;
    size_t active = 0;
    uint32_t target = (uint32_t)r->ctx.plan.samples_per_pixel;
    for (size_t p = 0; p < n; p++) {
        lo = r->counts[p] < lo ? r->counts[p] : lo;
        hi = r->counts[p] > hi ? r->counts[p] : hi;
        active += r->counts[p] < target && !r->converged[p];
    }
    stats->samples_total = r->samples_total;
    stats->rays_total = r->rays_total;
    stats->nonfinite_samples = r->nonfinite_total;
    stats->spp_min = (int)lo;
    stats->spp_max = (int)hi;
    stats->seconds = r->seconds;
    stats->active_fraction = n ? (double)active / (double)n : 0.0;
}

void rt_renderer_copy_display(rt_renderer *r, float *rgba)
{
    pthread_mutex_lock(&r->display_lock);
    memcpy(rgba, r->display, (size_t)r->width * r->height * 4 * sizeof *rgba);
    pthread_mutex_unlock(&r->display_lock);
}

void rt_renderer_copy_radiance(const rt_renderer *r, float *rgb)
{
    size_t n = (size_t)r->width * r->height;
    for (size_t p = 0; p < n; p++) {
        double scale = r->counts[p] ? 1.0 / r->counts[p] : 0.0;
        for (int c = 0; c < 3; c++)
            rgb[3 * p + c] = (float)(rt_renderer_sums(r)[3 * p + c] * scale);
    }
}

void rt_renderer_set_sample_base(rt_renderer *r, uint32_t first) { r->sample_base = first; }

const double *rt_renderer_sums(const rt_renderer *r) { return r->splat_sums ? r->totals : r->sums; }
const uint32_t *rt_renderer_counts(const rt_renderer *r) { return r->counts; }
