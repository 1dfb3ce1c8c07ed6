/* render.c — the renderer: threads, tiles and passes.
 *
 * A pass hands 16×16 tiles to worker threads through an atomic counter. A
 * pixel belongs to one tile, so each pixel's samples are added by one thread
 * in sample-index order; what they add up to (sums, splats, the adaptive
 * decision, the display) is the film's (film.c). Every sample's random
 * numbers come from sampler_get(pixel, index, dimension, seed). */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "internal/integrator.h"
#include "internal/scene_rebase.h"
#include "internal/text.h"
#include "internal/sampling.h"
#include "internal/tile_cull.h"

#define TILE_SIZE 16
/* The buffers the integrator fills (path_features); the halves are the film's. */
#define FEATURE_AOVS (RT_AOV_BIT(RT_AOV_ALBEDO) | RT_AOV_BIT(RT_AOV_NORMAL) | RT_AOV_BIT(RT_AOV_DEPTH))

struct rt_renderer {
    const rt_scene *scene;
    render_context ctx;
    integrator_fn integrate;
    int threads;
    int width, height;
    film film;

    uint32_t sample_base; /* index of a pixel's first sample */
    unsigned aovs;        /* rt_renderer_set_aovs's mask: kept across resets */
    atomic_bool cancel;
    uint64_t rays_total, samples_total, deciding_total, nonfinite_total;
    double seconds;
};

/* What a thread's tiles traced: rays, estimating and deciding samples,
 * non-finite samples dropped. */
typedef struct work_counts {
    uint64_t rays, samples, deciding, nonfinite;
} work_counts;

typedef struct pass {
    rt_renderer *renderer;
    int count;      /* samples per pixel to add (or preview block size) */
    bool preview;
    atomic_int next_tile;
    atomic_uint_fast64_t rays, samples, deciding, nonfinite;
    splat_list *tile_splats; /* one per tile when splatting, else NULL */
} pass;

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
    case RT_FILTER_SMALLPT: {
        /* smallpt's 2×2 sub-pixels, each with its tent: the top bit of u
         * (of v) picks the column (row) and the rest is the tent's number,
         * so the one Owen-scrambled (0, 2)-sequence of the sample's half
         * stratifies the whole footprint (every half covers every
         * sub-pixel, as the film's RT_AOV_HALF_* need). Taking the sub-pixel
         * from the sample index instead, in smallpt's turn of every 4, gave
         * each sub-pixel one point of each consecutive 4 of the sequence, a
         * quarter sample as stratified as an independent one: at the edge
         * of smallpt's light (radiance 12 against the ceiling's 0.2) the
         * pixels' relMSE was 2.5× today's at 64 spp (bench/README.md,
         * "Denoising"). 2u − 1 and 2u are exact. */
        int column = u >= 0.5, row = v >= 0.5;
        *dx = 0.5 + sample_smallpt(2.0 * u - column, column);
        *dy = 0.5 + sample_smallpt(2.0 * v - row, row);
        return;
    }
    }
    *dx = *dy = 0.5;
}

/* Sample `index` of pixel (x, y), of its first half of samples or of the
 * independent second half adaptive sampling draws (film.h). */
static sampler sample_numbers(const rt_renderer *r, int x, int y, uint32_t index, int half)
{
    const render_context *ctx = &r->ctx;
    sampler s = {0};
    if (ctx->plan.deterministic) /* a deterministic scene draws no random number */
        return s;
    sampler_start(&s, ctx->settings.sampler, (uint32_t)(y * r->width + x), index,
                  ctx->settings.seed);
    return half ? sampler_stream(&s, FILM_SECOND_HALF_STREAM) : s;
}

static rt_vec3 trace_sample(const rt_renderer *r, int x, int y, const sampler *numbers,
                            const sphere_subset *spheres, splat_list *splats,
                            path_features *features, work_counts *work)
{
    const render_context *ctx = &r->ctx;
    const sampler s = *numbers;
    double dx, dy;
    filter_offset(ctx, &s, &dx, &dy);
    double lu = 0.5, lv = 0.5;
    if (ctx->camera.aperture > 0.0)
        sampler_get2(&s, DIM_LENS_U, &lu, &lv);
    camera_sample camera = {camera_frame_ray(&ctx->camera, x + dx, y + dy, lu, lv), spheres};
    if (ctx->camera.timed) { /* motion blur: the sample's time, from a stream of its own */
        sampler time = sampler_stream(&s, TIME_STREAM);
        camera_frame_time(&ctx->camera, sampler_get(&time, 0), &camera.ray);
    }
    size_t splats_before = splats ? splats->count : 0;
    rt_vec3 L = r->integrate(ctx, &camera, &s, splats, features, &work->rays);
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
    work->nonfinite++;
    return vec3_splat(0.0);
}

/* The feature buffers of a pixel's sample that enters its value: its
 * features (when the integrator was given `features`) and its half. */
static void add_aovs(film *f, size_t p, const path_features *features, int half, rt_vec3 L)
{
    if (features)
        film_add_features(f, p, features->albedo, features->normal, features->depth);
    film_add_half(f, p, half, L);
}

/* Adds sample n to pixel (x, y) (of both halves under adaptive sampling)
 * and, when the render asked for feature buffers (rt_renderer_set_aovs),
 * what it adds to them; false once the pixel needs no more. Without them
 * the integrator is given no features to fill and no half is kept. */
static bool add_sample(rt_renderer *r, int x, int y, const sphere_subset *spheres,
                       splat_list *splats, work_counts *work)
{
    film *f = &r->film;
    size_t p = (size_t)y * r->width + x;
    if (!film_pixel_active(f, p, (uint32_t)r->ctx.plan.samples_per_pixel))
        return false;
    uint32_t index = r->sample_base + film_next_index(f, p);
    bool aovs = f->aovs.mask != 0;
    path_features pf; /* the integrator fills it */
    path_features *features = f->aovs.mask & FEATURE_AOVS ? &pf : NULL;
    if (!film_adaptive(f)) {
        sampler s = sample_numbers(r, x, y, index, 0);
        rt_vec3 L = trace_sample(r, x, y, &s, spheres, splats, features, work);
        film_add_sample(f, p, L);
        if (aovs)
            add_aovs(f, p, features, film_half_of(f, index, 0), L);
        work->samples++;
        return true;
    }
    rt_vec3 L[2];
    for (int half = 0; half < 2; half++) {
        bool counts = film_half_counts(f, p, half); /* else it only decides */
        sampler s = sample_numbers(r, x, y, index, half);
        size_t splats_before = splats ? splats->count : 0;
        L[half] = trace_sample(r, x, y, &s, spheres, counts ? splats : NULL, features, work);
        *(counts ? &work->samples : &work->deciding) += 1;
        if (counts && splats)
            film_splat_set_half(splats, splats_before, half);
        if (counts && aovs)
            add_aovs(f, p, features, film_half_of(f, index, half), L[half]);
    }
    film_add_halves(f, p, L[0], L[1]);
    return true;
}

static void render_tile_samples(rt_renderer *r, int x0, int y0, int x1, int y1, int count,
                                splat_list *splats, work_counts *work)
{
    int visible[TILE_CULL_MAX_SPHERES];
    const render_context *ctx = &r->ctx;
    sphere_subset subset = {
        visible, tile_cull_spheres(&ctx->geometry, &ctx->camera,
                                   ctx->camera_cached ? &ctx->camera_origin : NULL, x0, y0, x1, y1,
                                   visible)};
    const sphere_subset *spheres = subset.count >= 0 ? &subset : NULL;
    if (splats) {
        /* Sample index by sample index, so that the tile's splats come in
         * index order; each pixel still gets its samples in order. */
        for (int k = 0; k < count; k++)
            for (int y = y0; y < y1; y++)
                for (int x = x0; x < x1; x++)
                    add_sample(r, x, y, spheres, splats, work);
    } else {
        for (int y = y0; y < y1; y++)
            for (int x = x0; x < x1; x++)
                for (int k = 0; k < count; k++)
                    if (!add_sample(r, x, y, spheres, NULL, work))
                        break;
    }
    film_store_rect(&r->film, x0, y0, x1, y1);
}

/* Preview: one centred sample per block, written to the display only. */
static void render_tile_preview(rt_renderer *r, int x0, int y0, int x1, int y1, int block,
                                work_counts *work)
{
    for (int by = y0; by < y1; by += block)
        for (int bx = x0; bx < x1; bx += block) {
            int cx = bx + block / 2 < x1 ? bx + block / 2 : bx;
            int cy = by + block / 2 < y1 ? by + block / 2 : by;
            sampler s = sample_numbers(r, cx, cy, 0, 0);
            rt_vec3 L = trace_sample(r, cx, cy, &s, NULL, NULL, NULL, work);
            film_display_fill(&r->film, bx, by, bx + block < x1 ? bx + block : x1,
                              by + block < y1 ? by + block : y1, L);
        }
}

static void *worker(void *arg)
{
    pass *job = arg;
    rt_renderer *r = job->renderer;
    int tile_size = job->preview ? TILE_SIZE * job->count : TILE_SIZE;
    int tiles_x = (r->width + tile_size - 1) / tile_size;
    int tiles_y = (r->height + tile_size - 1) / tile_size;
    work_counts work = {0};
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
            render_tile_preview(r, x0, y0, x1, y1, job->count, &work);
        else
            render_tile_samples(r, x0, y0, x1, y1, job->count,
                                job->tile_splats ? &job->tile_splats[tile] : NULL, &work);
    }
    atomic_fetch_add(&job->nonfinite, work.nonfinite);
    atomic_fetch_add(&job->rays, work.rays);
    atomic_fetch_add(&job->samples, work.samples);
    atomic_fetch_add(&job->deciding, work.deciding);
    return NULL;
}

static rt_status run_pass(rt_renderer *r, int count, bool preview)
{
    double start = now_seconds();
    pass job = {.renderer = r, .count = count, .preview = preview};
    int tile_count = ((r->width + TILE_SIZE - 1) / TILE_SIZE) * ((r->height + TILE_SIZE - 1) / TILE_SIZE);
    if (r->film.splat_sums && !preview) {
        job.tile_splats = calloc((size_t)tile_count, sizeof *job.tile_splats);
        if (!job.tile_splats)
            return RT_ERR_NOMEM;
    }
    atomic_init(&job.next_tile, 0);
    atomic_init(&job.rays, 0);
    atomic_init(&job.samples, 0);
    atomic_init(&job.deciding, 0);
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
    r->deciding_total += atomic_load(&job.deciding);
    r->nonfinite_total += atomic_load(&job.nonfinite);
    r->film.samples_total = r->samples_total;
    bool splats_ok = !job.tile_splats || film_merge_splats(&r->film, job.tile_splats, tile_count);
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
        if (film_pixel_active(&r->film, p, target))
            return false;
    return true;
}

static void clear_accumulation(rt_renderer *r)
{
    film_clear(&r->film);
    r->rays_total = r->samples_total = r->deciding_total = r->nonfinite_total = 0;
    r->seconds = 0.0;
}

/* The film's buffers for this plan: splats, the halves of adaptive
 * sampling (a deterministic scene's one sample is exact: nothing to
 * decide), and the feature buffers asked for (whose halves follow the
 * splats). False when out of memory. */
static bool film_for_plan(rt_renderer *r)
{
    const render_context *ctx = &r->ctx;
    if (!film_set_splats(&r->film, ctx->plan.caustic_splats) ||
        !film_set_adaptive(&r->film, ctx->plan.deterministic ? 0.0 : ctx->settings.target_error,
                           ctx->settings.min_spp))
        return false;
    if (film_set_aovs(&r->film, r->aovs))
        return true;
    r->aovs = 0; /* RT_ERR_NOMEM leaves them off */
    return false;
}

/* The integrator; the direct one has a variant that fills the features. */
static integrator_fn integrator_for(rt_integrator_type type, unsigned aovs)
{
    if (type == RT_INTEGRATOR_PATH)
        return integrator_path;
    return aovs & FEATURE_AOVS ? integrator_direct_features : integrator_direct;
}

rt_status rt_renderer_create(const rt_scene *scene, int threads, rt_renderer **out, rt_error *err)
{
    *out = NULL;
    rt_renderer *r = calloc(1, sizeof *r);
    if (!r) {
        text_format(err->message, RT_ERROR_SIZE, "out of memory creating the renderer");
        return RT_ERR_NOMEM;
    }
    rt_status status = render_context_init(&r->ctx, scene, threads, NULL, REUSE_NOTHING, err);
    if (status != RT_OK) {
        free(r);
        return status;
    }
    r->scene = scene;
    r->integrate = integrator_for(scene->integrator.type, 0);
    r->threads = r->ctx.plan.threads;
    r->width = scene->width;
    r->height = scene->height;
    atomic_init(&r->cancel, false);
    bool film_made = film_init(&r->film, r->width, r->height, r->ctx.plan.caustic_splats);
    if (!film_made || !film_for_plan(r)) {
        if (film_made)
            film_free(&r->film);
        render_context_free(&r->ctx);
        free(r);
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
    film_free(&r->film);
    free(r);
}

static rt_status reset(rt_renderer *r, geometry_reuse reuse, rt_error *err)
{
    const rt_scene *scene = r->scene;
    if (scene->width != r->width || scene->height != r->height) {
        text_format(err->message, RT_ERROR_SIZE,
                    "the image size changed: create a new renderer instead of resetting");
        return RT_ERR_INVALID;
    }
    /* The shutter or what moves changed, or spheres moved in a geometry
     * that keeps its still spheres apart (motion.h): build it anew. */
    if (!scene_geometry_motion_matches(&r->ctx.geometry, scene) ||
        (reuse == REUSE_TRIANGLES && r->ctx.geometry.motion))
        reuse = REUSE_NOTHING;
    render_context fresh;
    rt_status status = render_context_init(&fresh, scene, r->threads, &r->ctx.geometry, reuse, err);
    if (status != RT_OK)
        return status; /* the old context stays in place and usable */
    if (reuse != REUSE_NOTHING) {
        fresh.geometry_borrowed = false; /* now the new context's own */
        fresh.sphere_tree_rebuilt = false;
        if (reuse == REUSE_TRIANGLES)
            scene_geometry_free_spheres(&r->ctx.geometry); /* the replaced ones */
        memset(&r->ctx.geometry, 0, sizeof r->ctx.geometry);
    }
    render_context_free(&r->ctx);
    r->ctx = fresh;
    bool film_ok = film_for_plan(r);
    r->integrate = integrator_for(scene->integrator.type, r->aovs);
    if (!film_ok) {
        /* Keep a consistent renderer: without the buffers it cannot splat
         * (and samples uniformly). */
        r->ctx.plan.caustic_splats = r->film.splat_sums != NULL;
        text_format(err->message, RT_ERROR_SIZE,
                    "out of memory for the light-tracing, adaptive sampling or feature buffers");
        clear_accumulation(r);
        return RT_ERR_NOMEM;
    }
    clear_accumulation(r);
    atomic_store(&r->cancel, false);
    return RT_OK;
}

rt_status rt_renderer_reset(rt_renderer *r, rt_error *err) { return reset(r, REUSE_NOTHING, err); }

rt_status rt_renderer_reset_view(rt_renderer *r, rt_error *err) { return reset(r, REUSE_ALL, err); }

rt_status rt_renderer_reset_spheres(rt_renderer *r, rt_error *err)
{
    /* The triangles' tree stays valid while its slots' origin is the one a
     * new renderer would choose, so the picture is a new renderer's. */
    rt_vec3 origin = scene_rebase_origin(r->scene), kept = r->ctx.geometry.origin;
    bool same_origin = origin.x == kept.x && origin.y == kept.y && origin.z == kept.z;
    if (r->scene->sphere_count != r->ctx.geometry.sphere_count || !same_origin)
        return reset(r, REUSE_NOTHING, err);
    return reset(r, REUSE_TRIANGLES, err);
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
    uint32_t lo, hi;
    film_sample_range(&r->film, (uint32_t)r->ctx.plan.samples_per_pixel, &lo, &hi,
                      &stats->active_fraction);
    stats->samples_total = r->samples_total;
    stats->deciding_samples = r->deciding_total;
    stats->rays_total = r->rays_total;
    stats->nonfinite_samples = r->nonfinite_total;
    stats->spp_min = (int)lo;
    stats->spp_max = (int)hi;
    stats->seconds = r->seconds;
}

void rt_renderer_copy_display(rt_renderer *r, float *rgba) { film_copy_display(&r->film, rgba); }

void rt_renderer_copy_radiance(const rt_renderer *r, float *rgb) { film_copy_radiance(&r->film, rgb); }

void rt_renderer_size(const rt_renderer *r, int *width, int *height)
{
    *width = r->width;
    *height = r->height;
}

void rt_renderer_set_sample_base(rt_renderer *r, uint32_t first) { r->sample_base = first; }

const double *rt_renderer_sums(const rt_renderer *r) { return film_sums(&r->film); }
const uint32_t *rt_renderer_counts(const rt_renderer *r) { return r->film.counts; }

/* ---------------------------------------------------------------- features */

rt_status rt_renderer_set_aovs(rt_renderer *r, unsigned mask, rt_error *err)
{
    mask &= RT_AOV_BIT(RT_AOV_COUNT) - 1u;
    bool ok = film_set_aovs(&r->film, mask);
    r->aovs = ok ? mask : 0;
    r->integrate = integrator_for(r->scene->integrator.type, r->aovs);
    clear_accumulation(r);
    if (ok)
        return RT_OK;
    text_format(err->message, RT_ERROR_SIZE, "out of memory for the feature buffers of a %d×%d image",
                r->width, r->height);
    return RT_ERR_NOMEM;
}

unsigned rt_renderer_aovs(const rt_renderer *r) { return r->aovs; }

bool rt_renderer_copy_aov(const rt_renderer *r, rt_aov aov, float *out)
{
    return film_copy_aov(&r->film, (int)aov, out);
}

const double *rt_renderer_aov_sums(const rt_renderer *r, rt_aov aov)
{
    return film_aov_sums(&r->film, (int)aov);
}

const uint32_t *rt_renderer_aov_counts(const rt_renderer *r, rt_aov aov)
{
    return film_aov_counts(&r->film, (int)aov);
}
