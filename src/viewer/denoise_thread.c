/* denoise_thread.c — the viewer's denoise thread (see denoise_thread.h).
 *
 * `lock` guards the job rotation and the running flag; `result_lock` the
 * published result, which the main thread copies under a trylock. Neither
 * is held while denoising, and the denoise thread takes them one at a time.
 * Lock order for callers: the render loop's lock, then `lock`. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "denoise_schedule.h"
#include "denoise_thread.h"

/* Floats per pixel of a job: colour, two halves, albedo, normal (3 each), depth. */
#define JOB_FLOATS 16

struct denoise_thread {
    pthread_t thread;
    pthread_mutex_t lock, result_lock;
    pthread_cond_t changed;
    denoise_fn fn;
    int threads, width, height;
    denoise_wake_fn wake;
    void *wake_arg;
    _Atomic uint64_t newest; /* the newest edit's generation */
    atomic_bool quit;

    /* Guarded by lock. */
    denoise_job jobs[3];
    denoise_job *filling, *waiting, *running_job;
    bool have_waiting, running;

    /* Touched by the denoise thread only: the picture and beside it the
     * error estimate's stand-in for the true image (rt_denoise_options.standin). */
    float *out, *out_standin;
    uint64_t failed_generation; /* + 1: the last generation an error was printed for */

    /* Guarded by result_lock. */
    float *published, *published_standin;
    denoise_result result;
};

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static bool job_alloc(denoise_job *job, int width, int height)
{
    size_t pixels = (size_t)width * (size_t)height;
    float *block = malloc(sizeof *block * JOB_FLOATS * pixels);
    if (!block)
        return false;
    *job = (denoise_job){0, 0, width, height, block, {block + 3 * pixels, block + 6 * pixels},
                         block + 9 * pixels, block + 12 * pixels, block + 15 * pixels};
    return true;
}

bool denoise_job_fill(denoise_job *job, const rt_renderer *r, uint64_t generation, int spp)
{
    job->generation = generation;
    job->spp = spp;
    rt_renderer_copy_radiance(r, job->color);
    return rt_renderer_copy_aov(r, RT_AOV_HALF_EVEN, job->half[0]) &&
           rt_renderer_copy_aov(r, RT_AOV_HALF_ODD, job->half[1]) &&
           rt_renderer_copy_aov(r, RT_AOV_ALBEDO, job->albedo) &&
           rt_renderer_copy_aov(r, RT_AOV_NORMAL, job->normal) &&
           rt_renderer_copy_aov(r, RT_AOV_DEPTH, job->depth);
}

typedef struct cancel_context {
    denoise_thread *t;
    uint64_t generation;
} cancel_context;

/* rt_denoise_options.cancelled, asked by the denoiser between its pieces. */
static bool stale_or_quitting(void *context)
{
    const cancel_context *c = context;
    return atomic_load(&c->t->quit) ||
           denoise_job_stale(c->generation, atomic_load(&c->t->newest));
}

/* Denoise thread, no lock held: runs the job; true if it finished. */
static bool run_job(denoise_thread *t, const denoise_job *job)
{
    cancel_context cancel = {t, job->generation};
    if (stale_or_quitting(&cancel))
        return false;
    rt_denoise_input input = {job->width,  job->height, job->color, {job->half[0], job->half[1]},
                              job->albedo, job->normal, job->depth};
    rt_denoise_options options = {t->threads, stale_or_quitting, &cancel, NULL, t->out_standin};
    rt_error err;
    rt_status status = t->fn(&input, &options, t->out, &err);
    if (status == RT_OK)
        return true;
    if (status != RT_ERR_CANCELLED && t->failed_generation != job->generation + 1) {
        fprintf(stderr, "rtview: denoise failed: %s\n", err.message);
        t->failed_generation = job->generation + 1; /* once per edit, not per job */
    }
    return false;
}

/* Denoise thread: makes t->out the published result, unless an edit came
 * while it ran (checked under result_lock, so a take after a cancel never
 * sees it). */
static bool publish(denoise_thread *t, const denoise_job *job, double seconds)
{
    pthread_mutex_lock(&t->result_lock);
    bool fresh = !denoise_job_stale(job->generation, atomic_load(&t->newest));
    if (fresh) {
        float *swap = t->published;
        t->published = t->out;
        t->out = swap;
        swap = t->published_standin;
        t->published_standin = t->out_standin;
        t->out_standin = swap;
        t->result.generation = job->generation;
        t->result.spp = job->spp;
        t->result.seconds = seconds;
        t->result.serial++;
    }
    pthread_mutex_unlock(&t->result_lock);
    return fresh;
}

static void *run(void *arg)
{
    denoise_thread *t = arg;
    pthread_mutex_lock(&t->lock);
    for (;;) {
        while (!atomic_load(&t->quit) && !t->have_waiting)
            pthread_cond_wait(&t->changed, &t->lock);
        if (atomic_load(&t->quit))
            break;
        denoise_job *job = t->waiting;
        t->waiting = t->running_job;
        t->running_job = job;
        t->have_waiting = false;
        t->running = true;
        pthread_mutex_unlock(&t->lock);

        double start = now_seconds();
        bool published = run_job(t, job) && publish(t, job, now_seconds() - start);
        if (published && t->wake)
            t->wake(t->wake_arg);

        pthread_mutex_lock(&t->lock);
        t->running = false;
    }
    pthread_mutex_unlock(&t->lock);
    return NULL;
}

static void free_buffers(denoise_thread *t)
{
    for (int i = 0; i < 3; i++)
        free(t->jobs[i].color);
    free(t->out);
    free(t->out_standin);
    free(t->published);
    free(t->published_standin);
}

rt_status denoise_thread_start(int width, int height, int threads, denoise_fn fn,
                               denoise_wake_fn wake, void *wake_arg, denoise_thread **out,
                               rt_error *err)
{
    *out = NULL;
    denoise_thread *t = calloc(1, sizeof *t);
    size_t pixels = (size_t)width * (size_t)height;
    bool ok = t != NULL;
    for (int i = 0; ok && i < 3; i++)
        ok = job_alloc(&t->jobs[i], width, height);
    if (ok) {
        t->out = calloc(pixels * 3, sizeof *t->out);
        t->out_standin = calloc(pixels * 3, sizeof *t->out_standin);
        t->published = calloc(pixels * 3, sizeof *t->published);
        t->published_standin = calloc(pixels * 3, sizeof *t->published_standin);
        ok = t->out && t->out_standin && t->published && t->published_standin;
    }
    if (!ok) {
        if (t)
            free_buffers(t);
        free(t);
        snprintf(err->message, RT_ERROR_SIZE,
                 "out of memory for the denoiser's buffers of a %d×%d image", width, height);
        return RT_ERR_NOMEM;
    }
    t->fn = fn ? fn : rt_denoise;
    t->threads = threads;
    t->width = width;
    t->height = height;
    t->wake = wake;
    t->wake_arg = wake_arg;
    atomic_init(&t->newest, 0);
    atomic_init(&t->quit, false);
    t->filling = &t->jobs[0];
    t->waiting = &t->jobs[1];
    t->running_job = &t->jobs[2];
    pthread_mutex_init(&t->lock, NULL);
    pthread_mutex_init(&t->result_lock, NULL);
    pthread_cond_init(&t->changed, NULL);
    if (pthread_create(&t->thread, NULL, run, t) != 0) {
        pthread_cond_destroy(&t->changed);
        pthread_mutex_destroy(&t->result_lock);
        pthread_mutex_destroy(&t->lock);
        free_buffers(t);
        free(t);
        snprintf(err->message, RT_ERROR_SIZE, "cannot start the denoise thread");
        return RT_ERR_NOMEM;
    }
    *out = t;
    return RT_OK;
}

void denoise_thread_stop(denoise_thread *t)
{
    if (!t)
        return;
    pthread_mutex_lock(&t->lock);
    atomic_store(&t->quit, true); /* also stops a running denoise (stale_or_quitting) */
    pthread_cond_signal(&t->changed);
    pthread_mutex_unlock(&t->lock);
    pthread_join(t->thread, NULL);
    pthread_cond_destroy(&t->changed);
    pthread_mutex_destroy(&t->result_lock);
    pthread_mutex_destroy(&t->lock);
    free_buffers(t);
    free(t);
}

denoise_job *denoise_thread_job(denoise_thread *t)
{
    pthread_mutex_lock(&t->lock);
    denoise_job *job = t->filling;
    pthread_mutex_unlock(&t->lock);
    return job;
}

void denoise_thread_submit(denoise_thread *t)
{
    pthread_mutex_lock(&t->lock);
    denoise_job *job = t->filling;
    t->filling = t->waiting; /* a job still waiting is dropped: this one is newer */
    t->waiting = job;
    t->have_waiting = true;
    pthread_cond_signal(&t->changed);
    pthread_mutex_unlock(&t->lock);
}

void denoise_thread_cancel(denoise_thread *t, uint64_t generation)
{
    atomic_store(&t->newest, generation);
}

bool denoise_thread_busy(denoise_thread *t)
{
    pthread_mutex_lock(&t->lock);
    bool busy = t->running || t->have_waiting;
    pthread_mutex_unlock(&t->lock);
    return busy;
}

bool denoise_thread_take(denoise_thread *t, float *rgba, denoise_result *result, uint64_t *seen)
{
    if (pthread_mutex_trylock(&t->result_lock) != 0)
        return false;
    bool take = t->result.serial > *seen &&
                !denoise_job_stale(t->result.generation, atomic_load(&t->newest));
    if (take) {
        size_t pixels = (size_t)t->width * (size_t)t->height;
        for (size_t p = 0; p < pixels; p++) {
            rgba[4 * p] = t->published[3 * p];
            rgba[4 * p + 1] = t->published[3 * p + 1];
            rgba[4 * p + 2] = t->published[3 * p + 2];
            rgba[4 * p + 3] = 1.0f;
        }
        *result = t->result;
        *seen = t->result.serial;
    }
    pthread_mutex_unlock(&t->result_lock);
    return take;
}

bool denoise_thread_copy_standin(denoise_thread *t, uint64_t generation, float *rgb,
                                 uint64_t *seen, int *spp)
{
    if (pthread_mutex_trylock(&t->result_lock) != 0)
        return false;
    bool copy = t->result.serial > *seen && t->result.generation == generation;
    if (copy) {
        memcpy(rgb, t->published_standin,
               3 * (size_t)t->width * (size_t)t->height * sizeof *rgb);
        *seen = t->result.serial;
        *spp = t->result.spp;
    }
    pthread_mutex_unlock(&t->result_lock);
    return copy;
}
