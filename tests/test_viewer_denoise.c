/* test_viewer_denoise.c — src/viewer/denoise_schedule.c (the rule, without
 * threads) and src/viewer/denoise_thread.c (a real thread, with stand-in
 * denoisers that block, ignore or obey the cancellation): jobs come at 2,
 * 4, 8 … spp and when refining stops; an edit cancels the running job and
 * its result never reaches the screen; a waiting job is replaced by a newer
 * one; the result handed out is the denoiser's output with A = 1. */
#include <criterion/criterion.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/rt.h"
#include "viewer/denoise_schedule.h"
#include "viewer/denoise_thread.h"

Test(viewer_denoise, jobs_come_when_the_samples_double)
{
    denoise_schedule s;
    denoise_schedule_restart(&s, 7);
    cr_expect_eq(s.generation, 7u);
    cr_expect(!denoise_schedule_due(&s, 0, false));
    cr_expect(!denoise_schedule_due(&s, 1, false), "the odd half is empty at 1 spp");
    cr_expect(denoise_schedule_due(&s, 2, false));
    denoise_schedule_taken(&s, 2);
    cr_expect(!denoise_schedule_due(&s, 2, false));
    cr_expect(!denoise_schedule_due(&s, 3, false));
    cr_expect(denoise_schedule_due(&s, 4, false));
    denoise_schedule_taken(&s, 5); /* a pass may overshoot the doubling */
    cr_expect(!denoise_schedule_due(&s, 9, false));
    cr_expect(denoise_schedule_due(&s, 10, false));
    cr_expect(denoise_schedule_due(&s, 64, false));
}

Test(viewer_denoise, a_job_comes_at_once_when_refining_stops)
{
    denoise_schedule s;
    denoise_schedule_restart(&s, 0);
    cr_expect(!denoise_schedule_due(&s, 1, true), "1 spp: nothing to denoise, even when done");
    denoise_schedule_taken(&s, 4);
    cr_expect(!denoise_schedule_due(&s, 6, false));
    cr_expect(denoise_schedule_due(&s, 6, true), "done at 6 spp: denoise the last samples");
    denoise_schedule_taken(&s, 6);
    cr_expect(!denoise_schedule_due(&s, 6, true), "once: not again for the same samples");
}

Test(viewer_denoise, an_edit_starts_over_and_makes_older_jobs_stale)
{
    denoise_schedule s;
    denoise_schedule_restart(&s, 3);
    denoise_schedule_taken(&s, 32);
    cr_expect(!denoise_schedule_due(&s, 40, false));
    denoise_schedule_restart(&s, 4);
    cr_expect_eq(s.last_spp, 0);
    cr_expect(denoise_schedule_due(&s, 2, false), "the new accumulation's first job at 2 spp");
    cr_expect(!denoise_job_stale(4, 4));
    cr_expect(denoise_job_stale(3, 4), "a job of the edit before is cancelled");
}

/* ---------------------------------------------------------------- thread */

#define W 5
#define H 3

static void sleep_ms(int ms)
{
    struct timespec ts = {0, ms * 1000000L};
    nanosleep(&ts, NULL);
}

/* What the stand-in denoisers do, and what they saw. */
static atomic_int started, finished_cancelled, gate_open;
static atomic_int ran_spp[8], ran_count;
static atomic_int wakes;

static void reset_counters(void)
{
    atomic_store(&started, 0);
    atomic_store(&finished_cancelled, 0);
    atomic_store(&gate_open, 0);
    atomic_store(&ran_count, 0);
    atomic_store(&wakes, 0);
}

static void count_wake(void *arg)
{
    (void)arg;
    atomic_fetch_add(&wakes, 1);
}

/* out = 2 × colour + 0.5 × depth, so the test can tell the buffers apart;
 * the job's spp is recorded from the colour's first value (colour = spp). */
static void fake_output(const rt_denoise_input *in, float *out)
{
    for (int p = 0; p < in->width * in->height; p++)
        for (int c = 0; c < 3; c++)
            out[3 * p + c] = 2.0f * in->color[3 * p + c] + 0.5f * in->depth[p];
    int n = atomic_fetch_add(&ran_count, 1);
    if (n < 8)
        atomic_store(&ran_spp[n], (int)in->color[0]);
}

/* Also fills the stand-in when asked for one (options->standin): three
 * times the colour, unlike the picture. */
static rt_status fake_quick(const rt_denoise_input *in, const rt_denoise_options *o, float *out,
                            rt_error *err)
{
    (void)err;
    atomic_fetch_add(&started, 1);
    fake_output(in, out);
    for (int i = 0; o->standin && i < 3 * in->width * in->height; i++)
        o->standin[i] = 3.0f * in->color[i];
    return RT_OK;
}

/* Runs until the gate opens (two minutes at most: a loaded host under ASan is slow; the wait ends as soon as it holds), asking `cancelled` meanwhile
 * as rt_denoise does between its pieces. */
static rt_status fake_obeying(const rt_denoise_input *in, const rt_denoise_options *o,
                              float *out, rt_error *err)
{
    atomic_fetch_add(&started, 1);
    for (int i = 0; i < 120000 && !atomic_load(&gate_open); i++) {
        if (o->cancelled && o->cancelled(o->context)) {
            atomic_fetch_add(&finished_cancelled, 1);
            snprintf(err->message, RT_ERROR_SIZE, "cancelled");
            return RT_ERR_CANCELLED;
        }
        sleep_ms(1);
    }
    fake_output(in, out);
    return RT_OK;
}

/* Never asks: finishes with RT_OK whatever happened meanwhile. */
static rt_status fake_ignoring(const rt_denoise_input *in, const rt_denoise_options *o,
                               float *out, rt_error *err)
{
    (void)o;
    (void)err;
    atomic_fetch_add(&started, 1);
    for (int i = 0; i < 120000 && !atomic_load(&gate_open); i++)
        sleep_ms(1);
    fake_output(in, out);
    return RT_OK;
}

static denoise_thread *start(denoise_fn fn)
{
    reset_counters();
    denoise_thread *t;
    rt_error err;
    cr_assert_eq(denoise_thread_start(W, H, 1, fn, count_wake, NULL, &t, &err), RT_OK, "%s",
                 err.message);
    return t;
}

/* Fills the thread's job by hand: colour = spp everywhere, depth = 1. */
static void submit(denoise_thread *t, uint64_t generation, int spp)
{
    denoise_job *job = denoise_thread_job(t);
    cr_assert_eq(job->width, W);
    cr_assert_eq(job->height, H);
    job->generation = generation;
    job->spp = spp;
    for (int p = 0; p < W * H; p++) {
        for (int c = 0; c < 3; c++)
            job->color[3 * p + c] = job->half[0][3 * p + c] = job->half[1][3 * p + c] =
                (float)spp;
        job->depth[p] = 1.0f;
    }
    denoise_thread_submit(t);
}

static void wait_idle(denoise_thread *t)
{
    for (int i = 0; i < 120000 && denoise_thread_busy(t); i++)
        sleep_ms(1);
    cr_assert(!denoise_thread_busy(t), "the denoise thread never went idle");
}

static void wait_started(int count)
{
    for (int i = 0; i < 120000 && atomic_load(&started) < count; i++)
        sleep_ms(1);
    cr_assert_geq(atomic_load(&started), count, "the denoiser never started");
}

Test(viewer_denoise, a_job_is_denoised_and_handed_out_once)
{
    denoise_thread *t = start(fake_quick);
    float rgba[W * H * 4];
    denoise_result r;
    uint64_t seen = 0;
    cr_expect(!denoise_thread_take(t, rgba, &r, &seen), "nothing yet");
    submit(t, 0, 4);
    wait_idle(t);
    cr_assert(denoise_thread_take(t, rgba, &r, &seen));
    cr_expect_eq(r.generation, 0u);
    cr_expect_eq(r.spp, 4);
    cr_expect_eq(r.serial, 1u);
    cr_expect_eq(seen, 1u);
    for (int p = 0; p < W * H; p++) {
        cr_expect_eq(rgba[4 * p], 8.5f, "the denoiser's output, pixel %d", p);
        cr_expect_eq(rgba[4 * p + 3], 1.0f, "one 'sample': the display divides by A");
    }
    cr_expect(!denoise_thread_take(t, rgba, &r, &seen), "handed out once");
    cr_expect_geq(atomic_load(&wakes), 1, "the main thread is woken for it");
    denoise_thread_stop(t);
}

/* The error estimate's stand-in is the one the same denoise made beside
 * the picture (rt_denoise_options.standin, as `rt render` makes it), not
 * the picture; handed out once per result, and only for its edit. */
Test(viewer_denoise, the_estimate_gets_the_standin_made_beside_the_picture)
{
    denoise_thread *t = start(fake_quick);
    float rgb[W * H * 3];
    uint64_t seen = 0;
    int spp = 0;
    cr_expect(!denoise_thread_copy_standin(t, 0, rgb, &seen, &spp), "nothing yet");
    submit(t, 0, 4);
    wait_idle(t);
    cr_expect(!denoise_thread_copy_standin(t, 1, rgb, &seen, &spp), "another edit's");
    cr_assert(denoise_thread_copy_standin(t, 0, rgb, &seen, &spp));
    cr_expect_eq(spp, 4);
    cr_expect_eq(seen, 1u);
    for (int i = 0; i < W * H * 3; i++)
        cr_expect_eq(rgb[i], 12.0f, "the stand-in (3 × colour 4), not the picture (8.5): %d", i);
    cr_expect(!denoise_thread_copy_standin(t, 0, rgb, &seen, &spp), "handed out once");
    denoise_thread_stop(t);
}

Test(viewer_denoise, an_edit_cancels_the_running_job_and_nothing_of_it_shows)
{
    denoise_thread *t = start(fake_obeying);
    submit(t, 0, 8);
    wait_started(1);
    cr_expect(denoise_thread_busy(t));
    denoise_thread_cancel(t, 1); /* the edit */
    wait_idle(t);
    cr_expect_eq(atomic_load(&finished_cancelled), 1, "the denoiser was told to stop");
    float rgba[W * H * 4];
    denoise_result r;
    uint64_t seen = 0;
    cr_expect(!denoise_thread_take(t, rgba, &r, &seen));
    /* The new edit's job runs normally. */
    atomic_store(&gate_open, 1);
    submit(t, 1, 2);
    wait_idle(t);
    cr_assert(denoise_thread_take(t, rgba, &r, &seen));
    cr_expect_eq(r.generation, 1u);
    cr_expect_eq(r.spp, 2);
    denoise_thread_stop(t);
}

Test(viewer_denoise, the_result_of_a_cancelled_job_is_discarded_even_if_it_finishes)
{
    denoise_thread *t = start(fake_ignoring);
    denoise_thread_cancel(t, 5); /* the edit the job belongs to is the newest */
    submit(t, 5, 16);
    wait_started(1);
    denoise_thread_cancel(t, 6);
    atomic_store(&gate_open, 1); /* it finishes with RT_OK regardless */
    wait_idle(t);
    cr_expect_eq(atomic_load(&ran_count), 1);
    float rgba[W * H * 4];
    denoise_result r;
    uint64_t seen = 0;
    cr_expect(!denoise_thread_take(t, rgba, &r, &seen), "a stale result is never published");
    cr_expect_eq(atomic_load(&wakes), 0, "nor is anyone woken for it");
    denoise_thread_stop(t);
}

Test(viewer_denoise, a_published_result_goes_stale_with_the_next_edit)
{
    denoise_thread *t = start(fake_quick);
    denoise_thread_cancel(t, 2);
    submit(t, 2, 4);
    wait_idle(t);
    cr_assert_eq(atomic_load(&wakes), 1, "published");
    denoise_thread_cancel(t, 3); /* edited before the main thread took it */
    float rgba[W * H * 4];
    denoise_result r;
    uint64_t seen = 0;
    cr_expect(!denoise_thread_take(t, rgba, &r, &seen));
    denoise_thread_stop(t);
}

Test(viewer_denoise, a_job_of_an_edit_already_replaced_never_runs)
{
    denoise_thread *t = start(fake_quick);
    denoise_thread_cancel(t, 9);
    submit(t, 8, 4); /* taken just before the edit was posted */
    wait_idle(t);
    cr_expect_eq(atomic_load(&started), 0, "skipped, not denoised for nothing");
    denoise_thread_stop(t);
}

Test(viewer_denoise, a_waiting_job_is_replaced_by_a_newer_one)
{
    denoise_thread *t = start(fake_obeying);
    submit(t, 0, 2);
    wait_started(1);
    submit(t, 0, 4); /* waits behind the running job… */
    submit(t, 0, 8); /* …and is replaced: 4 spp is never denoised */
    atomic_store(&gate_open, 1);
    wait_idle(t);
    cr_expect_eq(atomic_load(&ran_count), 2);
    cr_expect_eq(atomic_load(&ran_spp[0]), 2);
    cr_expect_eq(atomic_load(&ran_spp[1]), 8);
    float rgba[W * H * 4];
    denoise_result r;
    uint64_t seen = 0;
    cr_assert(denoise_thread_take(t, rgba, &r, &seen));
    cr_expect_eq(r.spp, 8);
    cr_expect_eq(r.serial, 2u);
    denoise_thread_stop(t);
}

Test(viewer_denoise, stop_cancels_a_running_job)
{
    denoise_thread *t = start(fake_obeying);
    submit(t, 0, 2);
    wait_started(1);
    denoise_thread_stop(t); /* returns only once the thread has ended */
    cr_expect_eq(atomic_load(&finished_cancelled), 1);
}
