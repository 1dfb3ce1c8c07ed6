/* test_viewer_render_loop.c — src/viewer/render_loop.c without a display:
 * the thread refines to the target, an edit restarts the accumulation on the
 * edited scene (the result equals a fresh render of that scene, bit for
 * bit), restart and pause do what they say, and the main thread is woken;
 * a shutter edit resets everything; with the denoiser on, jobs are taken
 * between passes as the samples double and when refining stops, show the
 * accumulation they were taken from, and an edit discards them. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/rt.h"
#include "viewer/render_loop.h"

static atomic_int wakes;

static void count_wake(void *arg)
{
    (void)arg;
    atomic_fetch_add(&wakes, 1);
}

static void load(rt_scene *scene, const char *path, int width, int height, int spp)
{
    rt_error err;
    cr_assert_eq(rt_scene_load_file(scene, path, &err), RT_OK, "%s", err.message);
    scene->width = width;
    scene->height = height;
    scene->integrator.spp = spp;
}

static void sleep_ms(int ms)
{
    struct timespec ts = {0, ms * 1000000L};
    nanosleep(&ts, NULL);
}

/* Waits (two minutes at most: a loaded host under ASan is slow; the wait ends as soon as it holds) until the display shows `generation`, refined. */
static render_loop_status wait_done(render_loop *loop, uint64_t generation)
{
    render_loop_status st;
    for (int i = 0; i < 120000; i++) {
        render_loop_status_get(loop, &st);
        if (st.generation == generation && st.done && !st.busy)
            return st;
        sleep_ms(1);
    }
    cr_assert_fail("generation %llu never finished", (unsigned long long)generation);
    return st;
}

/* The display buffer must hold exactly what a fresh renderer of `scene`
 * accumulates in `spp` samples: float sums and counts. */
static void expect_fresh_render(render_loop *loop, const rt_scene *scene, int spp)
{
    size_t n = (size_t)scene->width * scene->height;
    float *rgba = malloc(n * 4 * sizeof *rgba);
    uint64_t generation;
    cr_assert(render_loop_try_copy(loop, rgba, &generation));
    rt_renderer *r;
    rt_error err;
    cr_assert_eq(rt_renderer_create(scene, 1, &r, &err), RT_OK, "%s", err.message);
    rt_renderer_render(r, spp);
    const double *sums = rt_renderer_sums(r);
    const uint32_t *counts = rt_renderer_counts(r);
    size_t wrong = 0;
    for (size_t p = 0; p < n; p++) {
        wrong += rgba[4 * p + 3] != (float)counts[p];
        for (int c = 0; c < 3; c++)
            wrong += rgba[4 * p + c] != (float)sums[3 * p + c];
    }
    cr_expect_eq(wrong, 0u, "%zu values differ from a fresh render", wrong);
    rt_renderer_free(r);
    free(rgba);
}

Test(viewer_render_loop, refines_the_loaded_scene_then_an_edit_restarts_it)
{
    rt_scene scene, copy;
    load(&scene, "scenes/cornell.json", 24, 16, 8);
    load(&copy, "scenes/cornell.json", 24, 16, 8);
    render_loop *loop;
    rt_error err;
    atomic_store(&wakes, 0);
    cr_assert_eq(render_loop_start(&scene, 2, 0, count_wake, NULL, &loop, &err), RT_OK, "%s",
                 err.message);
    cr_expect_eq(scene.sphere_count, 0, "the loop owns the scene now");
    cr_expect_eq(render_loop_width(loop), 24);
    render_loop_status st = wait_done(loop, 0);
    cr_expect_eq(st.spp, 8);
    cr_expect_eq(st.spp_target, 8);
    cr_expect_gt(atomic_load(&wakes), 1, "woken after the preview and the passes");
    cr_expect_gt(st.refine_samples, 0u);
    expect_fresh_render(loop, &copy, 8);

    /* Move the camera: the accumulation restarts on the new scene, so none
     * of the old samples may survive in the sums. */
    copy.camera.position.x += 7.0;
    copy.camera.fov = 50.0;
    uint64_t g = render_loop_edit(loop, &copy.camera, NULL, 0);
    cr_expect_eq(g, 1u);
    st = wait_done(loop, g);
    cr_expect_eq(st.spp, 8);
    expect_fresh_render(loop, &copy, 8);

    /* Restart: same scene, same samples again (the sums restart at zero). */
    g = render_loop_restart(loop);
    cr_expect_eq(g, 2u);
    wait_done(loop, g);
    expect_fresh_render(loop, &copy, 8);
    render_loop_stop(loop);
    rt_scene_free(&copy);
}

Test(viewer_render_loop, a_light_edit_reaches_the_picture)
{
    rt_scene scene, copy;
    load(&scene, "scenes/lecture1.json", 32, 24, 1);
    load(&copy, "scenes/lecture1.json", 32, 24, 1);
    render_loop *loop;
    rt_error err;
    cr_assert_eq(render_loop_start(&scene, 2, 0, NULL, NULL, &loop, &err), RT_OK, "%s", err.message);
    render_loop_status st = wait_done(loop, 0);
    cr_expect_eq(st.spp_target, 1, "lecture 1 is deterministic: one sample");
    expect_fresh_render(loop, &copy, 1);
    copy.point_lights[0].position.x += 30.0;
    copy.point_lights[0].power.y *= 2.0;
    light_handle lights[1];
    cr_assert_eq(light_handles_list(&copy, lights), 1);
    uint64_t g = render_loop_edit(loop, &copy.camera, lights, 1);
    st = wait_done(loop, g);
    cr_expect_eq(st.sphere_resets, 0, "a point light is not geometry: the BVH stays");
    expect_fresh_render(loop, &copy, 1);
    render_loop_stop(loop);
    rt_scene_free(&copy);
}

/* Moves and brightens the scene's first sphere light through the loop: the
 * picture must equal a fresh render of the moved scene, so the spheres were
 * re-placed (with a stale sphere BVH or stale light set-up it would not). */
static void move_sphere_light(rt_scene *scene, rt_scene *copy, int spp)
{
    render_loop *loop;
    rt_error err;
    int count = light_handles_list(copy, NULL);
    light_handle *lights = malloc(sizeof *lights * (size_t)count);
    cr_assert(count > 0 && lights);
    light_handles_list(copy, lights);
    int sphere = -1;
    for (int i = 0; i < count && sphere < 0; i++)
        sphere = lights[i].kind == LIGHT_SPHERE ? i : -1;
    cr_assert_geq(sphere, 0, "the scene has a sphere light");
    cr_assert_eq(render_loop_start(scene, 2, 0, NULL, NULL, &loop, &err), RT_OK, "%s", err.message);
    wait_done(loop, 0);
    lights[sphere].position.x += 12.0;
    lights[sphere].position.y -= 5.0;
    lights[sphere].emitted.x *= 1.5;
    uint64_t g = render_loop_edit(loop, &copy->camera, lights, count);
    render_loop_status st = wait_done(loop, g);
    cr_expect_eq(st.sphere_resets, 1, "the moved sphere was re-placed");
    cr_expect_eq(light_handles_apply(copy, lights, count), true);
    expect_fresh_render(loop, copy, spp);
    /* Only brighter: no sphere moves, the geometry stays. */
    lights[sphere].emitted.y *= 2.0;
    g = render_loop_edit(loop, &copy->camera, lights, count);
    st = wait_done(loop, g);
    cr_expect_eq(st.sphere_resets, 1);
    cr_expect_eq(light_handles_apply(copy, lights, count), false);
    expect_fresh_render(loop, copy, spp);
    render_loop_stop(loop);
    free(lights);
}

Test(viewer_render_loop, a_moved_sphere_light_reaches_the_picture)
{
    rt_scene scene, copy;
    load(&scene, "scenes/cornell.json", 24, 16, 4);
    load(&copy, "scenes/cornell.json", 24, 16, 4);
    move_sphere_light(&scene, &copy, 4);
    rt_scene_free(&copy);
}

/* Enough spheres for the core to put them in a BVH: the move must rebuild it. */
static void add_small_spheres(rt_scene *scene)
{
    for (int i = 0; i < 60; i++) {
        rt_sphere s = {{-20.0 + (i % 10) * 4.0, -8.0 + (i / 10) * 2.5, -20.0}, 1.0, 0, 0, {0, 0, 0}};
        cr_assert_geq(rt_scene_add_sphere(scene, &s), 0);
    }
}

Test(viewer_render_loop, a_moved_sphere_light_among_many_spheres_reaches_the_picture)
{
    rt_scene scene, copy;
    load(&scene, "scenes/cornell.json", 24, 16, 2);
    load(&copy, "scenes/cornell.json", 24, 16, 2);
    add_small_spheres(&scene);
    add_small_spheres(&copy);
    move_sphere_light(&scene, &copy, 2);
    rt_scene_free(&copy);
}

Test(viewer_render_loop, pause_stops_refining_and_resume_goes_on)
{
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 16, 16, RT_MAX_SPP);
    render_loop *loop;
    rt_error err;
    cr_assert_eq(render_loop_start(&scene, 2, 0, NULL, NULL, &loop, &err), RT_OK, "%s", err.message);
    render_loop_status st;
    do {
        sleep_ms(1);
        render_loop_status_get(loop, &st);
    } while (st.spp < 2);
    render_loop_pause(loop, true);
    do {
        sleep_ms(1);
        render_loop_status_get(loop, &st);
    } while (st.busy);
    cr_expect(st.paused);
    uint64_t updates = st.updates;
    int spp = st.spp;
    sleep_ms(50);
    render_loop_status_get(loop, &st);
    cr_expect_eq(st.updates, updates, "no pass while paused");
    cr_expect_eq(st.spp, spp);

    /* An edit while paused still shows its preview (one update), no more. */
    uint64_t g = render_loop_restart(loop);
    do {
        sleep_ms(1);
        render_loop_status_get(loop, &st);
    } while (st.generation != g || st.busy);
    cr_expect_eq(st.spp, 0);
    sleep_ms(30);
    render_loop_status_get(loop, &st);
    cr_expect_eq(st.spp, 0, "paused: the preview is not refined");

    render_loop_pause(loop, false);
    for (int i = 0; i < 120000 && st.spp == 0; i++) {
        sleep_ms(1);
        render_loop_status_get(loop, &st);
    }
    cr_expect_gt(st.spp, 0, "resumed");
    render_loop_stop(loop);
}

Test(viewer_render_loop, a_bad_scene_is_refused_and_stays_with_the_caller)
{
    rt_scene scene;
    load(&scene, "scenes/lecture1.json", 8, 8, 1);
    scene.camera.fov = 0.0;
    render_loop *loop = (render_loop *)&scene;
    rt_error err;
    cr_expect_neq(render_loop_start(&scene, 1, 0, NULL, NULL, &loop, &err), RT_OK);
    cr_expect_null(loop);
    cr_expect(strstr(err.message, "fov") != NULL, "%s", err.message);
    cr_expect_gt(scene.sphere_count, 0, "not taken: the caller still owns it");
    rt_scene_free(&scene);
}

/* Lecture 1's sphere moving 16 units along +x while the shutter is open. */
static void load_moving(rt_scene *scene)
{
    load(scene, "scenes/lecture1.json", 32, 24, 2);
    scene->spheres[0].velocity = (rt_vec3){16.0, 0.0, 0.0};
}

/* M through the loop: opening the shutter must show the sphere blurred
 * along its whole path, closing it the still sphere; with the motion
 * structure bounding the sphere over the old interval (a reset that kept
 * the BVH), the picture would differ from a fresh render's. */
Test(viewer_render_loop, a_shutter_edit_resets_everything_and_other_edits_do_not)
{
    rt_scene scene, copy;
    load_moving(&scene);
    load_moving(&copy);
    render_loop *loop;
    rt_error err;
    cr_assert_eq(render_loop_start(&scene, 2, 0, NULL, NULL, &loop, &err), RT_OK, "%s",
                 err.message);
    render_loop_status st = wait_done(loop, 0);
    int spp = st.spp;
    copy.camera.shutter_close = copy.camera.shutter_open + 1.0; /* M, the other way round */
    uint64_t g = render_loop_edit(loop, &copy.camera, NULL, 0);
    st = wait_done(loop, g);
    cr_expect_eq(st.full_resets, 1, "the BVH bounds motion over the shutter: rebuilt");
    expect_fresh_render(loop, &copy, st.spp);
    copy.camera.fov *= 0.9;
    g = render_loop_edit(loop, &copy.camera, NULL, 0);
    st = wait_done(loop, g);
    cr_expect_eq(st.full_resets, 1, "a camera edit keeps the geometry");
    expect_fresh_render(loop, &copy, st.spp);
    copy.camera.shutter_close = copy.camera.shutter_open; /* M: an instant again */
    g = render_loop_edit(loop, &copy.camera, NULL, 0);
    st = wait_done(loop, g);
    cr_expect_eq(st.full_resets, 2);
    cr_expect_eq(st.spp, spp);
    expect_fresh_render(loop, &copy, st.spp);
    render_loop_stop(loop);
    rt_scene_free(&copy);
}

/* ---------------------------------------------------------------- denoising */

static atomic_int identity_jobs;

/* A stand-in denoiser that returns the colour it was given, so the result
 * can be compared with the accumulation the job was taken from, and twice
 * the colour as the error estimate's stand-in (options->standin), so that
 * a test sees which of the two the estimate took. */
static rt_status identity(const rt_denoise_input *in, const rt_denoise_options *o, float *out,
                          rt_error *err)
{
    (void)err;
    size_t n = 3 * (size_t)in->width * (size_t)in->height;
    memcpy(out, in->color, sizeof *out * n);
    for (size_t i = 0; o->standin && i < n; i++)
        o->standin[i] = 2.0f * in->color[i];
    atomic_fetch_add(&identity_jobs, 1);
    return RT_OK;
}

/* Waits (two minutes at most: a loaded host under ASan is slow; the wait
 * ends as soon as it holds) for the last denoised picture of `generation`:
 * the newest one taken, once the status (read before that take) says
 * refining is done and no denoise is due, being copied or running, so
 * nothing newer can come. A take consumes the picture (*seen), so it is
 * kept even while the status still says denoising: dropping it then and
 * waiting for another hung the test in 2 of about 300 runs on a loaded host,
 * when the last job published between the status and the take. */
static denoise_result wait_denoised(render_loop *loop, uint64_t generation, float *rgba,
                                    uint64_t *seen)
{
    denoise_result r = {0, 0, 0.0, 0}, taken;
    bool have = false;
    for (int i = 0; i < 120000; i++) {
        render_loop_status st;
        render_loop_status_get(loop, &st);
        if (render_loop_take_denoised(loop, rgba, &taken, seen)) {
            r = taken;
            have = true;
        }
        if (have && r.generation == generation && st.done && !st.denoising &&
            st.generation == generation)
            return r;
        sleep_ms(1);
    }
    cr_assert_fail("no denoised picture of generation %llu", (unsigned long long)generation);
    return r;
}

/* The picture must be the radiance of a fresh `spp`-sample render of
 * `scene` (identity denoiser), with A = 1. */
static void expect_fresh_radiance(const float *rgba, const rt_scene *scene, int spp)
{
    size_t n = (size_t)scene->width * scene->height;
    float *rgb = malloc(n * 3 * sizeof *rgb);
    rt_renderer *r;
    rt_error err;
    cr_assert_eq(rt_renderer_create(scene, 1, &r, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_set_aovs(r, RT_DENOISE_AOVS, &err), RT_OK, "%s", err.message);
    rt_renderer_render(r, spp);
    rt_renderer_copy_radiance(r, rgb);
    size_t wrong = 0;
    for (size_t p = 0; p < n; p++) {
        wrong += rgba[4 * p + 3] != 1.0f;
        for (int c = 0; c < 3; c++)
            wrong += rgba[4 * p + c] != rgb[3 * p + c];
    }
    cr_expect_eq(wrong, 0u, "%zu values differ from the fresh render's radiance", wrong);
    rt_renderer_free(r);
    free(rgb);
}

Test(viewer_render_loop, denoise_jobs_follow_the_doubling_and_an_edit_discards_them)
{
    rt_scene scene, copy;
    load(&scene, "scenes/cornell.json", 24, 16, 6);
    load(&copy, "scenes/cornell.json", 24, 16, 6);
    render_loop *loop;
    rt_error err;
    atomic_store(&identity_jobs, 0);
    cr_assert_eq(render_loop_start(&scene, 2, RT_DENOISE_AOVS, NULL, NULL, &loop, &err), RT_OK,
                 "%s", err.message);
    uint64_t restarted = 99;
    cr_assert(render_loop_set_denoise(loop, true, identity, &restarted, &err), "%s",
              err.message);
    cr_expect_eq(restarted, 0u, "the buffers were there from the start: no restart");
    float *rgba = malloc(sizeof *rgba * 4 * 24 * 16);
    uint64_t seen = 0;
    denoise_result r = wait_denoised(loop, 0, rgba, &seen);
    cr_expect_eq(r.spp, 6, "refining stopped at 6 spp: denoised at once");
    render_loop_status st;
    render_loop_status_get(loop, &st);
    /* Pass sizes follow the time a pass takes (1, 1, 2 … or 1, 2, 3), so
     * the samples seen between passes vary; doubling from 2 allows at most
     * 2, 4 and the 6 of the stop, and the stop always takes one. */
    cr_expect(st.denoise_jobs >= 1 && st.denoise_jobs <= 3, "%d jobs", st.denoise_jobs);
    expect_fresh_radiance(rgba, &copy, 6);
    /* The title's estimate is the renderer's own, taken after the last pass,
     * with the stand-in the newest denoise published by then made beside
     * its picture (which one depends on the threads' timing: the status
     * says; the identity denoiser's stand-in is twice the radiance at that
     * count, its picture the radiance). */
    rt_renderer *fresh;
    cr_assert_eq(rt_renderer_create(&copy, 1, &fresh, &err), RT_OK, "%s", err.message);
    cr_assert_eq(rt_renderer_set_aovs(fresh, RT_DENOISE_AOVS, &err), RT_OK, "%s", err.message);
    int standin_spp = st.relmse_standin_spp;
    cr_assert(standin_spp >= 0 && standin_spp < 6, "stand-in at %d spp", standin_spp);
    float *standin = NULL;
    if (standin_spp > 0) {
        standin = malloc(3 * (size_t)copy.width * copy.height * sizeof *standin);
        cr_assert_not_null(standin);
        rt_renderer_render(fresh, standin_spp);
        rt_renderer_copy_radiance(fresh, standin);
        for (size_t i = 0; i < 3 * (size_t)copy.width * copy.height; i++)
            standin[i] *= 2.0f;
    }
    rt_renderer_render(fresh, 6 - standin_spp);
    cr_expect_eq(st.relmse, rt_renderer_estimate_relmse(fresh, standin), "%g (stand-in at %d spp)",
                 st.relmse, standin_spp);
    free(standin);
    cr_expect_gt(st.relmse, 0.0, "6 spp of cornell are noisy");
    rt_renderer_free(fresh);

    /* An edit: nothing of the old accumulation is handed out any more. */
    copy.camera.position.x += 3.0;
    uint64_t g = render_loop_edit(loop, &copy.camera, NULL, 0);
    uint64_t old_seen = 0;
    cr_expect(!render_loop_take_denoised(loop, rgba, &r, &old_seen) || r.generation == g,
              "a result of the edit before the camera move was handed out");
    r = wait_denoised(loop, g, rgba, &seen);
    cr_expect_eq(r.spp, 6);
    expect_fresh_radiance(rgba, &copy, 6);

    /* D off: no job for a restart; D on again: one at once, done already. */
    cr_assert(render_loop_set_denoise(loop, false, NULL, &restarted, &err));
    g = render_loop_restart(loop);
    st = wait_done(loop, g);
    int jobs = st.denoise_jobs;
    sleep_ms(20);
    render_loop_status_get(loop, &st);
    cr_expect_eq(st.denoise_jobs, jobs, "D off takes no job");
    cr_assert(render_loop_set_denoise(loop, true, NULL, &restarted, &err));
    cr_expect_eq(restarted, 0u);
    r = wait_denoised(loop, g, rgba, &seen);
    cr_expect_eq(r.spp, 6);
    render_loop_status_get(loop, &st);
    cr_expect_eq(st.denoise_jobs, jobs + 1, "one job for the finished picture");
    render_loop_stop(loop);
    rt_scene_free(&copy);
    free(rgba);
}

Test(viewer_render_loop, turning_the_denoiser_on_adds_the_buffers_once)
{
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 16, 16, 4);
    render_loop *loop;
    rt_error err;
    cr_assert_eq(render_loop_start(&scene, 2, 0, NULL, NULL, &loop, &err), RT_OK, "%s",
                 err.message);
    render_loop_status st = wait_done(loop, 0);
    cr_expect_lt(st.relmse, 0.0, "no halves, no estimate");
    cr_expect_eq(st.denoise_jobs, 0);
    uint64_t restarted = 0;
    cr_assert(render_loop_set_denoise(loop, true, identity, &restarted, &err), "%s",
              err.message);
    cr_expect_eq(restarted, 1u, "the feature buffers clear the accumulation: a restart");
    float *rgba = malloc(sizeof *rgba * 4 * 16 * 16);
    uint64_t seen = 0;
    denoise_result r = wait_denoised(loop, restarted, rgba, &seen);
    cr_expect_eq(r.spp, 4, "%d spp", r.spp);
    cr_assert(render_loop_set_denoise(loop, false, NULL, &restarted, &err));
    cr_assert(render_loop_set_denoise(loop, true, NULL, &restarted, &err));
    cr_expect_eq(restarted, 0u, "the buffers stay: no second restart");
    render_loop_stop(loop);
    free(rgba);
}

Test(viewer_render_loop, pausing_denoises_what_is_there)
{
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 16, 16, RT_MAX_SPP);
    render_loop *loop;
    rt_error err;
    cr_assert_eq(render_loop_start(&scene, 2, RT_DENOISE_AOVS, NULL, NULL, &loop, &err), RT_OK,
                 "%s", err.message);
    uint64_t restarted;
    cr_assert(render_loop_set_denoise(loop, true, identity, &restarted, &err));
    render_loop_status st;
    do {
        sleep_ms(1);
        render_loop_status_get(loop, &st);
    } while (st.spp < 3);
    render_loop_pause(loop, true);
    float *rgba = malloc(sizeof *rgba * 4 * 16 * 16);
    uint64_t seen = 0;
    denoise_result r = {0, 0, 0.0, 0};
    for (int i = 0; i < 120000; i++) {
        render_loop_status_get(loop, &st);
        if (!st.busy && !st.denoising && render_loop_take_denoised(loop, rgba, &r, &seen) &&
            r.spp == st.spp)
            break;
        sleep_ms(1);
    }
    cr_expect_eq(r.spp, st.spp, "paused at %d spp: denoised at once", st.spp);
    render_loop_stop(loop);
    free(rgba);
}

Test(viewer_render_loop, the_real_denoiser_runs_on_its_thread)
{
    rt_scene scene;
    load(&scene, "scenes/cornell.json", 32, 24, 8);
    render_loop *loop;
    rt_error err;
    cr_assert_eq(render_loop_start(&scene, 2, RT_DENOISE_AOVS, NULL, NULL, &loop, &err), RT_OK,
                 "%s", err.message);
    uint64_t restarted;
    cr_assert(render_loop_set_denoise(loop, true, NULL, &restarted, &err), "%s", err.message);
    float *rgba = malloc(sizeof *rgba * 4 * 32 * 24);
    uint64_t seen = 0;
    denoise_result r = wait_denoised(loop, 0, rgba, &seen);
    cr_expect_eq(r.spp, 8);
    double sum = 0.0;
    for (int p = 0; p < 32 * 24; p++) {
        cr_expect(isfinite(rgba[4 * p]) && rgba[4 * p] >= 0.0f, "pixel %d: %g", p, rgba[4 * p]);
        sum += rgba[4 * p];
    }
    cr_expect_gt(sum, 0.0, "the denoised cornell box is not black");
    render_loop_stop(loop);
    free(rgba);
}
