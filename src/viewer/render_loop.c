/* render_loop.c — the render thread behind the viewer (see render_loop.h).
 *
 * Two locks: `lock` guards the posted edit and the published status and is
 * only ever held briefly; `display_lock` is held by the render thread from a
 * reset to the end of the preview that follows it, so the main thread (with
 * a trylock) never uploads the black buffer a reset leaves. Lock order:
 * display_lock, then lock. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "render_loop.h"

#define PREVIEW_BLOCK_START 4
#define PREVIEW_BLOCK_MAX 16
#define PREVIEW_SECONDS_HIGH 0.006 /* a preview must fit well inside a 60 Hz frame */
#define PREVIEW_SECONDS_LOW 0.0015
#define PASS_SECONDS_GROW 0.05 /* passes double while shorter than this */
#define PASS_COUNT_MAX 64
/* While edits stream in (a key held), a new preview waits until the main
 * thread has copied the last one, for at most this long: previews nobody
 * sees would only keep display_lock busy and starve the copies. */
#define PREVIEW_HOLD_SECONDS 0.05

struct render_loop {
    pthread_t thread;
    pthread_mutex_t lock;
    pthread_cond_t changed;
    pthread_mutex_t display_lock;
    render_loop_wake_fn wake;
    void *wake_arg;

    /* Touched only by the render thread once it runs. */
    rt_scene scene;
    rt_renderer *renderer;
    int preview_block;
    int pass_count;
    uint64_t samples_seen; /* samples_total of the accumulation after the last pass */

    /* Guarded by lock. */
    bool quit, paused, edit_pending, in_pass;
    uint64_t copied_updates; /* status.updates as of the main thread's last copy */
    uint64_t preview_updates; /* status.updates when the last preview was published */
    rt_camera camera;       /* the posted edit */
    light_handle *lights;   /* light_handles_list of the scene, as posted */
    int light_count;
    render_loop_status status;
};

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void notify(render_loop *l)
{
    if (l->wake)
        l->wake(l->wake_arg);
}

/* Render thread, lock held: copies the posted edit into the scene; *moved
 * tells whether a sphere moved with it. */
static uint64_t take_edit(render_loop *l, bool *moved)
{
    l->scene.camera = l->camera;
    *moved = light_handles_apply(&l->scene, l->lights, l->light_count);
    l->edit_pending = false;
    l->status.busy = true;
    return l->status.posted;
}

/* Render thread, lock not held: reset and preview under display_lock, then
 * publish the new generation. */
static void start_accumulation(render_loop *l, uint64_t generation, bool moved)
{
    pthread_mutex_lock(&l->display_lock);
    rt_error err;
    /* Viewer edits move the camera and lights. A sphere light is an object:
     * when one moved, the spheres are re-placed, but the triangles' BVH (the
     * bunny's 70k triangles take 120 ms to rebuild) always stays. */
    double start = now_seconds();
    rt_status status = moved ? rt_renderer_reset_spheres(l->renderer, &err)
                             : rt_renderer_reset_view(l->renderer, &err);
    double reset_seconds = now_seconds() - start;
    if (status != RT_OK)
        fprintf(stderr, "rtview: %s\n", err.message);
    start = now_seconds();
    rt_renderer_render_preview(l->renderer, l->preview_block);
    double seconds = now_seconds() - start;
    if (seconds > PREVIEW_SECONDS_HIGH && l->preview_block < PREVIEW_BLOCK_MAX)
        l->preview_block *= 2;
    else if (seconds < PREVIEW_SECONDS_LOW && l->preview_block > 2)
        l->preview_block /= 2;
    rt_render_plan plan;
    rt_renderer_plan_get(l->renderer, &plan);
    l->pass_count = 1;
    l->samples_seen = 0;

    pthread_mutex_lock(&l->lock);
    l->status.generation = generation;
    l->status.spp = 0;
    l->status.spp_target = plan.samples_per_pixel;
    l->status.done = status != RT_OK; /* nothing sensible to refine */
    l->status.busy = false;
    l->status.mrays_per_second = 0.0;
    l->status.accumulate_seconds = 0.0;
    if (moved) {
        l->status.sphere_resets++;
        l->status.sphere_reset_seconds += reset_seconds;
    } else {
        l->status.view_resets++;
        l->status.view_reset_seconds += reset_seconds;
    }
    l->preview_updates = ++l->status.updates;
    pthread_mutex_unlock(&l->lock);
    pthread_mutex_unlock(&l->display_lock);
}

/* Render thread, lock held on entry and exit: one full pass. */
static void refine(render_loop *l)
{
    int count = l->pass_count;
    if (count > l->status.spp_target - l->status.spp)
        count = l->status.spp_target - l->status.spp;
    if (count < 1)
        count = 1; /* adaptive scenes decide themselves when they are done */
    l->in_pass = true;
    l->status.busy = true;
    pthread_mutex_unlock(&l->lock);

    double start = now_seconds();
    rt_status status = rt_renderer_render(l->renderer, count);
    double seconds = now_seconds() - start;
    rt_render_stats stats;
    rt_renderer_stats_get(l->renderer, &stats);
    bool done = rt_renderer_done(l->renderer);
    if (status == RT_OK && seconds < PASS_SECONDS_GROW && l->pass_count < PASS_COUNT_MAX)
        l->pass_count *= 2;

    pthread_mutex_lock(&l->lock);
    l->in_pass = false;
    l->status.busy = false;
    l->status.refine_seconds += seconds;
    l->status.refine_samples += stats.samples_total - l->samples_seen;
    l->samples_seen = stats.samples_total;
    l->status.spp = stats.spp_min;
    l->status.done = done;
    l->status.accumulate_seconds = stats.seconds;
    l->status.mrays_per_second =
        stats.seconds > 0.0 ? (double)stats.rays_total / stats.seconds * 1e-6 : 0.0;
    l->status.updates++;
}

/* Lock held: true while the main thread has not copied the last preview
 * and has been given less than PREVIEW_HOLD_SECONDS since it was ready.
 * (A pass is never waited for: its picture is no reason to delay an edit.) */
static bool hold_preview(render_loop *l, double ready)
{
    if (l->copied_updates >= l->preview_updates)
        return false;
    double left = ready + PREVIEW_HOLD_SECONDS - now_seconds();
    if (left <= 0.0)
        return false;
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    long long ns = until.tv_nsec + (long long)(left * 1e9);
    until.tv_sec += (time_t)(ns / 1000000000LL);
    until.tv_nsec = (long)(ns % 1000000000LL);
    pthread_cond_timedwait(&l->changed, &l->lock, &until);
    return true;
}

static void *run(void *arg)
{
    render_loop *l = arg;
    double ready = 0.0; /* when the last preview was published */
    pthread_mutex_lock(&l->lock);
    for (;;) {
        while (!l->quit && !l->edit_pending && (l->paused || l->status.done))
            pthread_cond_wait(&l->changed, &l->lock);
        if (l->quit)
            break;
        if (l->edit_pending && hold_preview(l, ready))
            continue;
        if (l->edit_pending) {
            bool moved;
            uint64_t generation = take_edit(l, &moved);
            pthread_mutex_unlock(&l->lock);
            start_accumulation(l, generation, moved);
            ready = now_seconds(); /* the preview's */
            notify(l);
            pthread_mutex_lock(&l->lock);
            continue;
        }
        refine(l);
        pthread_mutex_unlock(&l->lock);
        notify(l);
        pthread_mutex_lock(&l->lock);
    }
    pthread_mutex_unlock(&l->lock);
    return NULL;
}

rt_status render_loop_start(rt_scene *scene, int threads, render_loop_wake_fn wake,
                            void *wake_arg, render_loop **out, rt_error *err)
{
    *out = NULL;
    render_loop *l = calloc(1, sizeof *l);
    int light_count = light_handles_list(scene, NULL);
    light_handle *lights = malloc(sizeof *lights * (size_t)(light_count + 1));
    if (!l || !lights) {
        free(l);
        free(lights);
        snprintf(err->message, RT_ERROR_SIZE, "out of memory starting the render thread");
        return RT_ERR_NOMEM;
    }
    l->scene = *scene; /* ownership moves: the caller's copy must not be freed */
    l->lights = lights;
    l->light_count = light_count;
    rt_status status = rt_renderer_create(&l->scene, threads, &l->renderer, err);
    if (status != RT_OK) {
        free(lights);
        free(l);
        return status;
    }
    memset(scene, 0, sizeof *scene);
    l->wake = wake;
    l->wake_arg = wake_arg;
    l->preview_block = PREVIEW_BLOCK_START;
    l->camera = l->scene.camera;
    light_handles_list(&l->scene, l->lights);
    l->edit_pending = true; /* generation 0: the scene as loaded */
    pthread_mutex_init(&l->lock, NULL);
    pthread_mutex_init(&l->display_lock, NULL);
    pthread_cond_init(&l->changed, NULL);
    if (pthread_create(&l->thread, NULL, run, l) != 0) {
        *scene = l->scene; /* give it back */
        rt_renderer_free(l->renderer);
        pthread_cond_destroy(&l->changed);
        pthread_mutex_destroy(&l->display_lock);
        pthread_mutex_destroy(&l->lock);
        free(lights);
        free(l);
        snprintf(err->message, RT_ERROR_SIZE, "cannot start the render thread");
        return RT_ERR_NOMEM;
    }
    *out = l;
    return RT_OK;
}

void render_loop_stop(render_loop *l)
{
    if (!l)
        return;
    pthread_mutex_lock(&l->lock);
    l->quit = true;
    rt_renderer_cancel(l->renderer);
    pthread_cond_signal(&l->changed);
    pthread_mutex_unlock(&l->lock);
    pthread_join(l->thread, NULL);
    rt_renderer_free(l->renderer);
    rt_scene_free(&l->scene);
    pthread_cond_destroy(&l->changed);
    pthread_mutex_destroy(&l->display_lock);
    pthread_mutex_destroy(&l->lock);
    free(l->lights);
    free(l);
}

int render_loop_width(const render_loop *l) { return l->scene.width; }
int render_loop_height(const render_loop *l) { return l->scene.height; }

/* Lock held: marks a new edit and stops the pass refining the old one. A
 * preview is left to finish: cancelling it would show black blocks. */
static uint64_t post(render_loop *l)
{
    l->edit_pending = true;
    uint64_t generation = ++l->status.posted;
    if (l->in_pass)
        rt_renderer_cancel(l->renderer);
    pthread_cond_signal(&l->changed);
    return generation;
}

uint64_t render_loop_edit(render_loop *l, const rt_camera *camera, const light_handle *lights,
                          int light_count)
{
    pthread_mutex_lock(&l->lock);
    l->camera = *camera;
    if (light_count > l->light_count)
        light_count = l->light_count;
    if (light_count > 0)
        memcpy(l->lights, lights, sizeof *lights * (size_t)light_count);
    uint64_t generation = post(l);
    pthread_mutex_unlock(&l->lock);
    return generation;
}

uint64_t render_loop_restart(render_loop *l)
{
    pthread_mutex_lock(&l->lock);
    uint64_t generation = post(l);
    pthread_mutex_unlock(&l->lock);
    return generation;
}

void render_loop_pause(render_loop *l, bool paused)
{
    pthread_mutex_lock(&l->lock);
    l->paused = paused;
    if (paused && l->in_pass)
        rt_renderer_cancel(l->renderer);
    pthread_cond_signal(&l->changed);
    pthread_mutex_unlock(&l->lock);
}

void render_loop_status_get(render_loop *l, render_loop_status *status)
{
    pthread_mutex_lock(&l->lock);
    if (l->in_pass && (l->edit_pending || l->paused))
        rt_renderer_cancel(l->renderer);
    *status = l->status;
    status->paused = l->paused;
    pthread_mutex_unlock(&l->lock);
}

bool render_loop_try_copy(render_loop *l, float *rgba, uint64_t *generation)
{
    if (pthread_mutex_trylock(&l->display_lock) != 0)
        return false;
    pthread_mutex_lock(&l->lock);
    *generation = l->status.generation;
    uint64_t updates = l->status.updates;
    pthread_mutex_unlock(&l->lock);
    if (updates == 0) { /* before the first preview: black */
        pthread_mutex_unlock(&l->display_lock);
        return false;
    }
    rt_renderer_copy_display(l->renderer, rgba);
    pthread_mutex_unlock(&l->display_lock);
    pthread_mutex_lock(&l->lock);
    l->copied_updates = updates;
    pthread_cond_signal(&l->changed); /* a held preview may go now */
    pthread_mutex_unlock(&l->lock);
    return true;
}
