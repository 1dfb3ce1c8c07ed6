/* denoise_thread.h — the viewer's denoiser on a thread of its own. The
 * render thread, between two passes (rt_renderer_copy_aov and the colour
 * copy are "not during a render"), copies the accumulation's colour and
 * feature buffers into a job and submits it; the denoise thread runs
 * rt_denoise on that copy while the render thread goes on refining, and
 * publishes the result for the main thread, which takes it without ever
 * waiting (a trylock: a busy lock means "next frame").
 *
 * Three job buffers rotate (filling, waiting, running): a submit never
 * waits for a running denoise; a job that waits is replaced by a newer one.
 * An edit calls denoise_thread_cancel with its generation: the running job
 * of an older one stops at the denoiser's next cancellation check
 * (rt_denoise_options.cancelled), a waiting one is skipped, and no result
 * of an older generation is ever published or handed out. */
#ifndef RT_VIEWER_DENOISE_THREAD_H
#define RT_VIEWER_DENOISE_THREAD_H

#include "../core/rt.h"

/* rt_denoise, or a stand-in for tests. */
typedef rt_status (*denoise_fn)(const rt_denoise_input *input,
                                const rt_denoise_options *options, float *out, rt_error *err);

/* A snapshot of an accumulation: what rt_denoise reads. */
typedef struct denoise_job {
    uint64_t generation; /* the render loop's edit it shows */
    int spp;             /* its samples per pixel (the least of any pixel) */
    int width, height;
    float *color, *half[2], *albedo, *normal, *depth;
} denoise_job;

/* What a published result is. */
typedef struct denoise_result {
    uint64_t generation;
    int spp;
    double seconds;    /* the denoise's wall time */
    uint64_t serial;   /* 1 for the first result published, then 2, … */
} denoise_result;

typedef struct denoise_thread denoise_thread;

/* Called from the denoise thread after it published a result. */
typedef void (*denoise_wake_fn)(void *arg);

/* Allocates the buffers of width×height jobs and starts the thread; `fn`
 * NULL is rt_denoise, run with `threads` threads (0: every core). */
rt_status denoise_thread_start(int width, int height, int threads, denoise_fn fn,
                               denoise_wake_fn wake, void *wake_arg, denoise_thread **out,
                               rt_error *err);

/* Cancels the running job, stops the thread and frees everything. */
void denoise_thread_stop(denoise_thread *t);

/* The job to fill before denoise_thread_submit. One submitting thread only:
 * the job is that thread's until it submits. */
denoise_job *denoise_thread_job(denoise_thread *t);

/* Fills `job` from the renderer (which must have RT_DENOISE_AOVS and not be
 * rendering). False, filling nothing sensible, if a buffer is missing. */
bool denoise_job_fill(denoise_job *job, const rt_renderer *renderer, uint64_t generation,
                      int spp);

/* Hands the filled job over; it replaces a job still waiting. */
void denoise_thread_submit(denoise_thread *t);

/* Any thread: `generation` is now the newest edit; jobs and results of
 * older ones are cancelled and discarded. */
void denoise_thread_cancel(denoise_thread *t, uint64_t generation);

/* True while a job runs or waits. */
bool denoise_thread_busy(denoise_thread *t);

/* Never blocks. If a result newer than *seen (a serial; start at 0) is
 * published and belongs to the newest edit, copies it into `rgba` as the
 * display buffer holds pixels (RGB radiance, A = 1: one "sample"), stores
 * what it is in *result, sets *seen and returns true. */
bool denoise_thread_take(denoise_thread *t, float *rgba, denoise_result *result,
                         uint64_t *seen);

/* Never blocks. If a result newer than *seen is published and shows edit
 * `generation`, copies into `rgb` (width×height×3) the stand-in for the
 * true image the same denoise made beside the picture
 * (rt_denoise_options.standin: what the filter moved or cut returned
 * within 16 pixels, as `rt render` makes it), sets *seen and *spp (its
 * samples per pixel) and returns true: the error estimate's stand-in
 * (rt_renderer_estimate_relmse). */
bool denoise_thread_copy_standin(denoise_thread *t, uint64_t generation, float *rgb,
                                 uint64_t *seen, int *spp);

#endif
