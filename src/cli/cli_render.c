/* cli_render.c — `rt render`: load a scene, apply command-line overrides,
 * render in passes (to a sample count, a time budget or a target error) with
 * progress on a terminal, and write the image atomically; SIGINT or SIGTERM
 * stops the render and writes what it holds, a second one aborts. */
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../core/rt.h"
#include "../frontend/files.h"
#include "../frontend/aov_output.h"
#include "../frontend/interrupt.h"
#include "../frontend/options.h"
#include "../frontend/scene_file.h"
#include "cli.h"
#include "progress.h"

typedef struct render_options {
    const char *scene_path; /* NULL: the built-in default scene; .gltf/.glb: a glTF scene */
    const char *camera;     /* a glTF scene's camera by name; NULL: its first */
    const char *output;
    rt_scene_overrides scene; /* what the options change of the scene's settings */
    int threads;              /* 0: every core */
    float exposure;
    int stats, quiet;
    const char *aov_list; /* --aov, parsed into aovs */
    unsigned aovs;
    int denoise;          /* --denoise: the output is the denoised image */
    double target_relmse; /* --target-relmse, 0: none */
} render_options;

static const option_use render_table[] = {
    {&option_output, "output image; the extension picks the format:\n"
                     ".png (8-bit sRGB, clamped), .hdr (Radiance RGBE),\n"
                     ".pfm, .exr (linear float, exact)    [out.png]"},
    {&option_width, NULL},
    {&option_height, NULL},
    {&option_spp, "samples per pixel, {range} (a deterministic scene\n"
                  "needs 1 and takes 1 whatever is asked)"},
    {&option_threads, "worker threads, {range} [all cores]; the image is\n"
                      "the same for any count"},
    {&option_seed, NULL},
    {&option_time, NULL},
    {&option_target_error, NULL},
    {&option_sampler, NULL},
    {&option_light_sampling, NULL},
    {&option_camera, NULL},
    {&option_aov, NULL},
    {&option_exposure, "multiply radiance by X before the PNG curve [1]"},
    {&option_stats, "print rays per pixel, time, Mrays/s and the\n"
                    "estimated relMSE (raw, and denoised with --denoise)"},
    {&option_target_relmse, "stop once the image's relMSE estimated from its two\n"
                            "halves is below X, {range} (the denoised image's\n"
                            "with --denoise); --spp and --time still cap it"},
    {&option_denoise, "write the denoised image instead of the raw one\n"
                      "(feature-guided regression, README \"Denoising\")"},
    {&option_quiet, NULL},
    {&option_help, NULL},
};
#define RENDER_OPTION_COUNT (sizeof render_table / sizeof *render_table)

static void render_usage(FILE *out)
{
    fputs("usage: rt render [SCENE.json | SCENE.gltf | SCENE.glb] [options]\n"
          "\n"
          "Renders SCENE.json (or the built-in lecture-1 scene) to an image; a glTF 2.0\n"
          "file renders as a whole scene (its meshes, materials, camera and lights;\n"
          "README \"Whole glTF scenes\").\n"
          "\n",
          out);
    options_print_help(out, render_table, RENDER_OPTION_COUNT);
    fputs("\n"
          "Progress (samples, elapsed, the relMSE estimated from the image's two halves,\n"
          "ETA) is shown on stderr when it is a terminal.\n"
          "Ctrl-C (SIGINT) or SIGTERM ends the render after the tiles in flight and\n"
          "writes the image rendered so far; a second one aborts, writing nothing.\n"
          "Exit status: 0 success, 1 failure while rendering or writing, 2 bad input\n"
          "(the message names the file, the JSON path and what was expected); after\n"
          "SIGINT or SIGTERM rt ends by that signal (130 or 143 in the shell).\n",
          out);
}

static void set_option(void *context, int id, const option_value *v)
{
    render_options *o = context;
    if (options_set_override(&o->scene, id, v))
        return;
    switch (id) {
    case OPTION_OUTPUT: o->output = v->text; break;
    case OPTION_CAMERA: o->camera = v->text; break;
    case OPTION_AOV: o->aov_list = v->text; break;
    case OPTION_QUIET: o->quiet = 1; break;
    case OPTION_STATS: o->stats = 1; break;
    case OPTION_THREADS: o->threads = (int)v->integer; break;
    case OPTION_EXPOSURE: o->exposure = (float)v->number; break;
    case OPTION_DENOISE: o->denoise = 1; break;
    case OPTION_TARGET_RELMSE: o->target_relmse = v->number; break;
    default: break;
    }
}

static int parse_options(int argc, char **argv, render_options *o)
{
    *o = (render_options){.output = "out.png", .scene = options_keep_scene(), .exposure = 1.0f};
    char why[RT_ERROR_SIZE];
    int positional = 0;
    int status = options_parse(argc, argv, render_table, RENDER_OPTION_COUNT, "rt render", set_option,
                               o, &o->scene_path, 1, &positional, why, sizeof why);
    if (status == OPTIONS_HELP_ASKED) {
        render_usage(stdout);
        return -1;
    }
    if (status != OPTIONS_PARSED ||
        (o->aov_list && !aov_output_parse(o->aov_list, &o->aovs, why, sizeof why))) {
        fprintf(stderr, "rt render: %s\n", why);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* What a signal may do while rt renders, shared with the watch thread. */
typedef struct render_interrupt {
    interrupt_watch watch;
    pthread_mutex_t lock;     /* guards the three fields below */
    rt_renderer *renderer;    /* set once a pass may be cancelled mid-way */
    bool writing;             /* the output's temporary may exist */
    bool quiet;
} render_interrupt;

/* On the watch thread. The first signal cancels the pass in flight (its
 * finished tiles keep their samples, every pixel stays the mean of its own
 * samples); the render loop then stops and the image is written. A second
 * one ends the process at once, unless the image is being written: then
 * the writer stops, removes its temporary, and rt ends by the signal. */
static void on_interrupt(void *context, int count, int signal)
{
    render_interrupt *ri = context;
    pthread_mutex_lock(&ri->lock);
    if (count == 1) {
        if (ri->renderer)
            rt_renderer_cancel(ri->renderer);
        if (!ri->quiet)
            fprintf(stderr, "\nrt: %s: stopping the render, then writing the image rendered "
                            "so far (again to abort)\n",
                    signal == SIGINT ? "SIGINT" : "SIGTERM");
    } else if (!ri->writing) {
        fprintf(stderr, "rt: %s again: aborted, nothing written\n",
                signal == SIGINT ? "SIGINT" : "SIGTERM");
        interrupt_die(signal); /* nothing on disk yet: nothing to remove */
    }
    pthread_mutex_unlock(&ri->lock);
}

static bool write_aborted(void *context)
{
    render_interrupt *ri = context;
    return interrupt_count(&ri->watch) >= 2;
}

static bool interrupted(render_interrupt *ri)
{
    return interrupt_count(&ri->watch) > 0;
}

/* Renders in passes that double in size, so progress and the time budget are
 * checked often early and rarely later. The first pass is always rendered
 * whole, even after a signal (every pixel gets a sample), nor is any pass whose light paths splat onto
 * other pixels (a cut pass would leave their splats inconsistent with the
 * pixels' counts) cut short; others stop mid-way on a signal. */
static rt_status render_passes(rt_renderer *renderer, const rt_render_plan *plan,
                               const render_options *o, bool progress, render_interrupt *ri,
                               render_estimate *estimate)
{
    double start = now_seconds();
    int done = 0, total = plan->samples_per_pixel;
    int pass = 1;
    while (done < total && !rt_renderer_done(renderer) && (done == 0 || !interrupted(ri))) {
        int count = pass < total - done ? pass : total - done;
        if (o->scene.time_budget > 0.0) {
            /* Keep the last pass from overshooting the budget by much. */
            double elapsed = now_seconds() - start;
            double per_sample = done ? elapsed / done : 0.0;
            double left = o->scene.time_budget - elapsed;
            if (left <= 0.0)
                break;
            if (per_sample > 0.0 && count * per_sample > left)
                count = (int)fmax(1.0, left / per_sample);
        }
        rt_status status = rt_renderer_render(renderer, count);
        if (status == RT_ERR_CANCELLED)
            break;
        if (status != RT_OK)
            return status;
        if (done == 0 && !plan->caustic_splats) {
            pthread_mutex_lock(&ri->lock);
            ri->renderer = renderer;
            pthread_mutex_unlock(&ri->lock);
        }
        done += count;
        rt_error err;
        if (!estimate_update(estimate, renderer, &err)) {
            fprintf(stderr, "rt: error estimate: %s\n", err.message);
            return RT_ERR_NOMEM;
        }
        if (progress)
            progress_show(stderr, done, total, now_seconds() - start, o->scene.time_budget,
                          estimate, false);
        if (estimate_reached(estimate))
            break;
        double pass_seconds = now_seconds() - start;
        if (pass < 64 && pass_seconds < 30.0)
            pass *= 2;
    }
    pthread_mutex_lock(&ri->lock);
    ri->renderer = NULL;
    pthread_mutex_unlock(&ri->lock);
    if (progress)
        progress_show(stderr, done, total, now_seconds() - start, 0.0, estimate, true);
    return RT_OK;
}

static void print_stats(const rt_renderer *renderer, const rt_scene *scene)
{
    rt_render_stats st;
    rt_renderer_stats_get(renderer, &st);
    double pixels = (double)scene->width * scene->height;
    fprintf(stderr,
            "stats: %d×%d, %d..%d spp, %.3f rays/pixel, %.3f ms, %.2f Mrays/s, %.2f ns/ray\n",
            scene->width, scene->height, st.spp_min, st.spp_max, (double)st.rays_total / pixels,
            st.seconds * 1e3, st.seconds > 0 ? (double)st.rays_total / st.seconds * 1e-6 : 0.0,
            st.rays_total ? st.seconds * 1e9 / (double)st.rays_total : 0.0);
    rt_render_plan plan;
    rt_renderer_plan_get(renderer, &plan);
    if (plan.caustic_pairs > 0)
        fprintf(stderr, "caustics: light paths from %d (light, mirror or glass sphere) pairs, %s\n",
                plan.caustic_pairs,
                plan.caustic_splats ? "connected to the eye paths and the camera"
                                    : "connected to the eye paths (no light tracing with a lens)");
}

/* With --denoise and --aov the raw image goes beside the denoised one:
 * out.exr → out.raw.exr (README "Error estimate"). rgb is scratch. */
static rt_status write_raw_beside(const rt_renderer *renderer, const render_options *o,
                                  rt_image_format format, float *rgb, render_interrupt *ri,
                                  rt_error *err)
{
    const char *dot = strrchr(o->output, '.'), *slash = strrchr(o->output, '/');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - o->output) : strlen(o->output);
    char path[4096];
    int n = snprintf(path, sizeof path, "%.*s.raw%s", (int)stem, o->output, o->output + stem);
    if (n < 0 || (size_t)n >= sizeof path) {
        snprintf(err->message, RT_ERROR_SIZE, "%.200s: too long a name for the raw image beside it",
                 o->output);
        return RT_ERR_IO;
    }
    int width, height;
    rt_renderer_size(renderer, &width, &height);
    rt_renderer_copy_radiance(renderer, rgb);
    return rt_image_write_cancellable(path, format, rgb, width, height, o->exposure, write_aborted,
                                      ri, err);
}

/* Writes the image; after a signal, says what it holds. */
static int write_output(rt_renderer *renderer, const rt_scene *scene, const rt_render_plan *plan,
                        const render_options *o, rt_image_format format, render_interrupt *ri,
                        render_estimate *estimate)
{
    float *rgb = malloc((size_t)scene->width * scene->height * 3 * sizeof *rgb);
    if (!rgb) {
        fprintf(stderr, "rt: out of memory for the output image\n");
        return EXIT_FAILURE_RUN;
    }
    rt_error err;
    if (o->denoise && !estimate_denoise(estimate, renderer, rgb, &err)) {
        fprintf(stderr, "rt: denoising failed: %s\n", err.message);
        free(rgb);
        return EXIT_FAILURE_RUN;
    }
    if (!o->denoise)
        rt_renderer_copy_radiance(renderer, rgb);
    pthread_mutex_lock(&ri->lock);
    ri->writing = true;
    pthread_mutex_unlock(&ri->lock);
    rt_status status = cli_write_image(renderer, o->aovs, o->output, format, rgb, scene->width,
                                       scene->height, o->exposure, write_aborted, ri, &err);
    if (status == RT_OK && o->denoise && o->aovs)
        status = write_raw_beside(renderer, o, format, rgb, ri, &err);
    free(rgb);
    if (status != RT_OK) {
        fprintf(stderr, "rt: %s\n", err.message);
        return status == RT_ERR_CANCELLED ? EXIT_OK : EXIT_FAILURE_RUN; /* ends by the signal */
    }
    rt_render_stats st;
    rt_renderer_stats_get(renderer, &st);
    if (interrupted(ri) && (st.spp_min >= plan->samples_per_pixel || rt_renderer_done(renderer))) {
        fprintf(stderr, "rt: interrupted while writing: %s was written whole, the render "
                        "complete\n",
                o->output);
    } else if (interrupted(ri)) {
        fprintf(stderr, "rt: interrupted: %s holds the image rendered so far, %d",
                o->output, st.spp_min);
        if (st.spp_max != st.spp_min)
            fprintf(stderr, " to %d", st.spp_max);
        fprintf(stderr, " samples per pixel (of %d)\n", plan->samples_per_pixel);
    }
    return EXIT_OK;
}

static int load_scene(const render_options *o, rt_scene *scene)
{
    rt_error err;
    rt_status status = scene_file_load(o->scene_path, o->camera, o->scene.width, scene, &err);
    if (status != RT_OK) {
        /* The shipped scenes' meshes and textures are made, not committed. */
        const char *hint = status == RT_ERR_IO && strstr(err.message, "meshes/")
                               ? " (run make meshes: meshes/ is made, not committed)"
                           : status == RT_ERR_IO && strstr(err.message, "assets/glTF2/")
                               ? " (run make assets-gltf: assets/ is fetched, not committed)"
                               : "";
        fprintf(stderr, "rt: %s%s\n", err.message, hint);
        return EXIT_BAD_INPUT; /* a missing, unreadable or invalid scene */
    }
    if (!o->quiet)
        scene_file_print_warnings(stderr, "rt", scene);
    return EXIT_OK;
}

/* Turns on the halves (and the denoiser's features) only when something
 * reads them: the progress line, --stats, --target-relmse, --denoise. */
static rt_status start_estimate(rt_renderer *renderer, const render_options *o, bool progress,
                                render_estimate *e, rt_error *err)
{
    unsigned aovs = estimate_aovs(progress, o->stats, o->target_relmse, o->denoise);
    *e = (render_estimate){.wanted = aovs != 0, .denoise = o->denoise,
                           .denoised_standin = o->stats || o->target_relmse > 0.0,
                           .target = o->target_relmse, .raw = -1.0, .denoised = -1.0};
    unsigned asked = rt_renderer_aovs(renderer); /* --aov's */
    return (aovs | asked) != asked ? rt_renderer_set_aovs(renderer, aovs | asked, err) : RT_OK;
}

/* Loads, renders and writes; the watch is running. */
static int render_and_write(const render_options *o, rt_image_format format,
                            render_interrupt *ri)
{
    rt_scene scene;
    int code = load_scene(o, &scene);
    if (code != EXIT_OK)
        return code;
    char why[RT_ERROR_SIZE];
    if (!output_is_not_a_scene_input(o->output, &scene, why, sizeof why)) {
        fprintf(stderr, "rt render: %s\n", why);
        rt_scene_free(&scene);
        return EXIT_BAD_INPUT;
    }
    rt_scene_apply_overrides(&scene, &o->scene);
    rt_renderer *renderer = NULL;
    rt_error err;
    rt_status status = rt_renderer_create(&scene, o->threads, &renderer, &err);
    if (status != RT_OK) {
        fprintf(stderr, "rt: %s\n", err.message);
        rt_scene_free(&scene);
        return status == RT_ERR_NOMEM ? EXIT_FAILURE_RUN : EXIT_BAD_INPUT;
    }
    if (o->aovs && rt_renderer_set_aovs(renderer, o->aovs, &err) != RT_OK) {
        fprintf(stderr, "rt: %s\n", err.message);
        rt_renderer_free(renderer);
        rt_scene_free(&scene);
        return EXIT_FAILURE_RUN;
    }
    rt_render_plan plan;
    rt_renderer_plan_get(renderer, &plan);
    if (plan.deterministic && o->scene.spp > 1 && !o->quiet)
        fprintf(stderr,
                "rt: note: this scene is deterministic (direct light from point lights, no "
                "jitter): 1 sample per pixel is exact, so --spp %d is not needed\n",
                o->scene.spp);
    bool progress = !o->quiet && isatty(STDERR_FILENO) && !plan.deterministic;
    render_estimate estimate;
    status = start_estimate(renderer, o, progress, &estimate, &err);
    if (status != RT_OK) {
        fprintf(stderr, "rt: %s\n", err.message);
        rt_renderer_free(renderer);
        rt_scene_free(&scene);
        return EXIT_FAILURE_RUN;
    }
    status = render_passes(renderer, &plan, o, progress, ri, &estimate);
    rt_render_stats st;
    rt_renderer_stats_get(renderer, &st);
    if (status != RT_OK) {
        fprintf(stderr, "rt: render failed\n");
        code = EXIT_FAILURE_RUN;
    } else if (st.spp_min == 0) {
        fprintf(stderr, "rt: interrupted before the first pass: nothing written\n");
    } else {
        code = write_output(renderer, &scene, &plan, o, format, ri, &estimate);
        if (o->stats) {
            print_stats(renderer, &scene);
            estimate_print_stats(stderr, &estimate);
        }
    }
    estimate_free(&estimate);
    rt_renderer_free(renderer);
    rt_scene_free(&scene);
    return code;
}

int cli_render(int argc, char **argv)
{
    render_options o;
    int parsed = parse_options(argc, argv, &o);
    if (parsed != 0)
        return parsed < 0 ? EXIT_OK : parsed;
    rt_image_format format;
    if (!rt_image_format_from_path(o.output, &format)) {
        fprintf(stderr, "rt render: -o %s: unknown image format (use .png, .hdr, .pfm or .exr)\n",
                o.output);
        return EXIT_BAD_INPUT;
    }
    /* Every input of the render: more (meshes, textures) go in this list. */
    const char *inputs[] = {o.scene_path};
    char why[RT_ERROR_SIZE];
    if (!output_is_not_an_input(o.output, inputs, sizeof inputs / sizeof *inputs, why,
                                sizeof why)) {
        fprintf(stderr, "rt render: %s\n", why);
        return EXIT_BAD_INPUT;
    }
    render_interrupt ri = {.quiet = o.quiet};
    pthread_mutex_init(&ri.lock, NULL);
    /* Before any other thread: the renderer's threads inherit the mask. */
    bool watching = interrupt_watch_start(&ri.watch, on_interrupt, &ri);
    int code = render_and_write(&o, format, &ri);
    if (watching)
        interrupt_watch_stop(&ri.watch);
    int signal = interrupt_signal(&ri.watch);
    pthread_mutex_destroy(&ri.lock);
    if (signal)
        interrupt_die(signal);
    return code;
}
