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

#include "denoise_schedule.h"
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

/* How much of the renderer an edit resets. */
typedef enum reset_kind {
    RESET_VIEW,    /* camera, point lights, materials: every object stays */
    RESET_SPHERES, /* a sphere light moved: the spheres are re-placed */
    RESET_ALL      /* the shutter changed: the BVH bounds every moving object over it */
} reset_kind;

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
    int threads;
    /* The error estimate's stand-in for the true image: the newest denoise's
     * (rt_denoise_options.standin) of edit standin_generation, made at
     * standin_spp (0: none). */
    float *standin;
    uint64_t standin_seen, standin_generation;
    int standin_spp;

    /* Guarded by lock. */
    bool quit, paused, edit_pending, in_pass;
    bool taking_job; /* a denoise job is being copied */
    unsigned aovs_applied; /* rt_renderer_aovs as the render thread set them */
    uint64_t copied_updates; /* status.updates as of the main thread's last copy */
    uint64_t preview_updates; /* status.updates when the last preview was published */
    rt_camera camera;       /* the posted edit */
    light_handle *lights;   /* light_handles_list of the scene, as posted */
    int light_count;
    unsigned aovs_wanted;   /* applied at the next reset */
    bool denoise_on;
    denoise_thread *denoiser; /* NULL until the denoiser is first turned on; then fixed */
    denoise_schedule schedule;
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

/* Render thread, lock held: copies the posted edit into the scene; *kind
 * says what the reset must rebuild for it. M changes the shutter, and the
 * BVH bounds the moving objects over the shutter interval, so a new
 * interval rebuilds everything (rt_renderer_reset), to be safe. */
static uint64_t take_edit(render_loop *l, reset_kind *kind)
{
    bool shutter = l->camera.shutter_open != l->scene.camera.shutter_open ||
                   l->camera.shutter_close != l->scene.camera.shutter_close;
    l->scene.camera = l->camera;
    bool moved = light_handles_apply(&l->scene, l->lights, l->light_count);
    *kind = shutter ? RESET_ALL : moved ? RESET_SPHERES : RESET_VIEW;
    l->edit_pending = false;
    l->status.busy = true;
    return l->status.posted;
}

static rt_status reset(render_loop *l, reset_kind kind, rt_error *err)
{
    switch (kind) {
    case RESET_ALL: return rt_renderer_reset(l->renderer, err);
    case RESET_SPHERES: return rt_renderer_reset_spheres(l->renderer, err);
    default: return rt_renderer_reset_view(l->renderer, err);
    }
}

/* Render thread, after a reset: the feature buffers asked for (set_aovs
 * clears the accumulation, so it goes before the preview). Returns the
 * mask the renderer has now. */
static unsigned apply_aovs(render_loop *l, unsigned aovs)
{
    if (aovs == l->aovs_applied)
        return aovs;
    rt_error err;
    if (rt_renderer_set_aovs(l->renderer, aovs, &err) == RT_OK)
        return aovs;
    fprintf(stderr, "rtview: feature buffers off: %s\n", err.message);
    return 0u; /* RT_ERR_NOMEM leaves them off */
}

/* Render thread, lock not held: reset and preview under display_lock, then
 * publish the new generation. */
static void start_accumulation(render_loop *l, uint64_t generation, reset_kind kind,
                               unsigned aovs)
{
    pthread_mutex_lock(&l->display_lock);
    rt_error err;
    /* Viewer edits move the camera and lights. A sphere light is an object:
     * when one moved, the spheres are re-placed, but the triangles' BVH (the
     * bunny's 70k triangles take 120 ms to rebuild) stays, unless the
     * shutter changed. */
    double start = now_seconds();
    rt_status status = reset(l, kind, &err);
    double reset_seconds = now_seconds() - start;
    if (status != RT_OK)
        fprintf(stderr, "rtview: %s\n", err.message);
    unsigned applied = status == RT_OK ? apply_aovs(l, aovs) : l->aovs_applied;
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
    l->status.relmse = -1.0;
    l->status.relmse_standin_spp = 0;
    l->aovs_applied = applied;
    denoise_schedule_restart(&l->schedule, generation);
    if (kind == RESET_ALL) {
        l->status.full_resets++;
        l->status.full_reset_seconds += reset_seconds;
    } else if (kind == RESET_SPHERES) {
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

/* Render thread: the stand-in made by the newest denoise of edit
 * `generation` (copied without waiting), or NULL while it has none; the
 * error estimate then takes the neighbours alone for the true image
 * (README "Error estimate"). */
static const float *estimate_standin(render_loop *l, denoise_thread *t, uint64_t generation)
{
    if (!l->standin)
        l->standin = malloc(3 * (size_t)l->scene.width * (size_t)l->scene.height * sizeof *l->standin);
    int spp;
    if (l->standin &&
        denoise_thread_copy_standin(t, generation, l->standin, &l->standin_seen, &spp)) {
        l->standin_generation = generation;
        l->standin_spp = spp;
    }
    return l->standin && l->standin_spp > 0 && l->standin_generation == generation ? l->standin
                                                                                  : NULL;
}

/* Render thread, lock held on entry and exit: one full pass. */
static void refine(render_loop *l)
{
    denoise_thread *denoiser = l->denoiser;
    uint64_t generation = l->status.generation;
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
    /* Between passes: the halves are not being written now. */
    const float *standin = denoiser ? estimate_standin(l, denoiser, generation) : NULL;
    double relmse = (l->aovs_applied & RENDER_LOOP_ESTIMATE_AOVS) == RENDER_LOOP_ESTIMATE_AOVS
                        ? rt_renderer_estimate_relmse(l->renderer, standin)
                        : -1.0;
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
    l->status.relmse = relmse;
    l->status.relmse_standin_spp = standin ? l->standin_spp : 0;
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

/* Lock held: whether to take a denoise job now (between passes, never for
 * a picture an edit has already replaced). */
static bool denoise_due(const render_loop *l)
{
    return l->denoiser && l->denoise_on && !l->edit_pending &&
           (l->aovs_applied & RT_DENOISE_AOVS) == RT_DENOISE_AOVS &&
           l->status.generation == l->status.posted && l->status.updates > 0 &&
           denoise_schedule_due(&l->schedule, l->status.spp, l->status.done || l->paused);
}

/* Render thread, lock held on entry and exit: copies the accumulation into
 * a job and hands it to the denoise thread, which an edit posted meanwhile
 * has already told to skip it. */
static void take_denoise_job(render_loop *l)
{
    uint64_t generation = l->status.generation;
    int spp = l->status.spp;
    denoise_schedule_taken(&l->schedule, spp); /* even if the copy fails: no retry loop */
    l->status.denoise_jobs++;
    l->taking_job = true;
    pthread_mutex_unlock(&l->lock);
    denoise_job *job = denoise_thread_job(l->denoiser);
    if (denoise_job_fill(job, l->renderer, generation, spp))
        denoise_thread_submit(l->denoiser);
    pthread_mutex_lock(&l->lock);
    l->taking_job = false;
}

static void *run(void *arg)
{
    render_loop *l = arg;
    double ready = 0.0; /* when the last preview was published */
    pthread_mutex_lock(&l->lock);
    for (;;) {
        while (!l->quit && !l->edit_pending && (l->paused || l->status.done) &&
               !denoise_due(l))
            pthread_cond_wait(&l->changed, &l->lock);
        if (l->quit)
            break;
        if (l->edit_pending && hold_preview(l, ready))
            continue;
        if (l->edit_pending) {
            reset_kind kind;
            uint64_t generation = take_edit(l, &kind);
            unsigned aovs = l->aovs_wanted;
            pthread_mutex_unlock(&l->lock);
            start_accumulation(l, generation, kind, aovs);
            ready = now_seconds(); /* the preview's */
            notify(l);
            pthread_mutex_lock(&l->lock);
            continue;
        }
        if (denoise_due(l)) {
            take_denoise_job(l);
            continue;
        }
        if (l->paused || l->status.done)
            continue;
        refine(l);
        pthread_mutex_unlock(&l->lock);
        notify(l);
        pthread_mutex_lock(&l->lock);
    }
    pthread_mutex_unlock(&l->lock);
    return NULL;
}

rt_status render_loop_start(rt_scene *scene, int threads, unsigned aovs,
                            render_loop_wake_fn wake, void *wake_arg, render_loop **out,
                            rt_error *err)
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
    l->threads = threads;
    l->aovs_wanted = aovs;
    l->status.relmse = -1.0;
    l->status.relmse_standin_spp = 0;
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
    denoise_thread_stop(l->denoiser);
    free(l->standin);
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
    if (l->denoiser)
        denoise_thread_cancel(l->denoiser, generation);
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

bool render_loop_set_denoise(render_loop *l, bool on, denoise_fn denoise, uint64_t *restarted,
                             rt_error *err)
{
    *restarted = 0;
    pthread_mutex_lock(&l->lock);
    bool started = l->denoiser != NULL;
    pthread_mutex_unlock(&l->lock);
    denoise_thread *t = NULL;
    if (on && !started) {
        /* Outside the lock: the buffers are big, and only this (the main)
         * thread ever sets the denoiser. */
        if (denoise_thread_start(l->scene.width, l->scene.height, l->threads, denoise,
                                 l->wake, l->wake_arg, &t, err) != RT_OK)
            return false;
    }
    pthread_mutex_lock(&l->lock);
    if (t) {
        denoise_thread_cancel(t, l->status.posted);
        l->denoiser = t;
    }
    l->denoise_on = on;
    if (on && (l->aovs_wanted & RT_DENOISE_AOVS) != RT_DENOISE_AOVS) {
        l->aovs_wanted |= RT_DENOISE_AOVS; /* kept from now on: D off only hides */
        *restarted = post(l);
    }
    pthread_cond_signal(&l->changed); /* refining may have stopped: a job may be due now */
    pthread_mutex_unlock(&l->lock);
    return true;
}

bool render_loop_take_denoised(render_loop *l, float *rgba, denoise_result *result,
                               uint64_t *seen)
{
    pthread_mutex_lock(&l->lock);
    denoise_thread *t = l->denoiser;
    pthread_mutex_unlock(&l->lock);
    return t && denoise_thread_take(t, rgba, result, seen);
}

void render_loop_status_get(render_loop *l, render_loop_status *status)
{
    pthread_mutex_lock(&l->lock);
    if (l->in_pass && (l->edit_pending || l->paused))
        rt_renderer_cancel(l->renderer);
    *status = l->status;
    status->paused = l->paused;
    /* Due or being copied counts too: "done, not denoising" then means
     * the last result is final. */
    status->denoising = l->taking_job || denoise_due(l) ||
                        (l->denoiser && denoise_thread_busy(l->denoiser));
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
