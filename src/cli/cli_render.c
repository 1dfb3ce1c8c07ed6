/* cli_render.c — `rt render`: load a scene, apply command-line overrides,
 * render in passes (to a sample count, a time budget or a target error) with
 * progress on a terminal, and write the image atomically. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../core/rt.h"
#include "cli.h"

typedef struct render_options {
    const char *scene_path; /* NULL: the built-in default scene */
    const char *output;
    int width, height, spp, threads; /* 0: keep the scene's */
    long seed;                       /* −1: keep the scene's */
    double time_budget;              /* seconds, 0: none */
    double target_error;             /* −1: keep the scene's */
    float exposure;
    int sampler;                     /* −1 keep, else rt_sampler_type */
    int light_sampling;              /* −1 keep, 0 off, 1 on */
    int stats, quiet;
} render_options;

static void render_usage(FILE *out)
{
    fputs("usage: rt render [SCENE.json] [options]\n"
          "\n"
          "Renders SCENE.json (or the built-in lecture-1 scene) to an image.\n"
          "\n"
          "  -o, --output FILE       output image; the extension picks the format:\n"
          "                          .png (8-bit sRGB, clamped), .hdr (Radiance RGBE),\n"
          "                          .pfm, .exr (linear float, exact)    [out.png]\n"
          "      --width N           image width in pixels (overrides the scene)\n"
          "      --height N          image height in pixels (overrides the scene)\n"
          "      --spp N             samples per pixel (a deterministic scene needs 1\n"
          "                          and takes 1 whatever is asked)\n"
          "      --threads N         worker threads [all cores]; the image is the same\n"
          "                          for any count\n"
          "      --seed N            random seed (0..2147483647)\n"
          "      --time T            stop after T (e.g. 10s, 2m, 1h) or --spp, first\n"
          "      --target-error E    adaptive sampling: a pixel stops once its relative\n"
          "                          standard error is below E (e.g. 0.01)\n"
          "      --sampler S         sobol (Owen-scrambled, default) or independent\n"
          "      --light-sampling B  on/off: next-event estimation in the path integrator\n"
          "      --exposure X        multiply radiance by X before the PNG curve [1]\n"
          "      --stats             print rays per pixel, time and Mrays/s\n"
          "  -q, --quiet             no progress or notes on stderr\n"
          "  -h, --help              this text\n"
          "\n"
          "Progress (samples, elapsed, ETA) is shown on stderr when it is a terminal.\n"
          "Exit status: 0 success, 1 failure while rendering or writing, 2 bad input\n"
          "(the message names the file, the JSON path and what was expected).\n",
          out);
}

static int bad_option(const char *option, const char *value, const char *expected)
{
    fprintf(stderr, "rt render: %s %s: expected %s\n", option, value, expected);
    return EXIT_BAD_INPUT;
}

enum {
    OPT_WIDTH = 256, OPT_HEIGHT, OPT_SPP, OPT_THREADS, OPT_SEED, OPT_TIME, OPT_TARGET,
    OPT_SAMPLER, OPT_LIGHT, OPT_EXPOSURE, OPT_STATS
};

static int parse_options(int argc, char **argv, render_options *o)
{
    static const struct option longs[] = {
        {"output", required_argument, NULL, 'o'},   {"width", required_argument, NULL, OPT_WIDTH},
        {"height", required_argument, NULL, OPT_HEIGHT}, {"spp", required_argument, NULL, OPT_SPP},
        {"threads", required_argument, NULL, OPT_THREADS}, {"seed", required_argument, NULL, OPT_SEED},
        {"time", required_argument, NULL, OPT_TIME}, {"target-error", required_argument, NULL, OPT_TARGET},
        {"sampler", required_argument, NULL, OPT_SAMPLER},
        {"light-sampling", required_argument, NULL, OPT_LIGHT},
        {"exposure", required_argument, NULL, OPT_EXPOSURE}, {"stats", no_argument, NULL, OPT_STATS},
        {"quiet", no_argument, NULL, 'q'},          {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    *o = (render_options){.output = "out.png", .seed = -1, .target_error = -1.0, .exposure = 1.0f,
                          .sampler = -1, .light_sampling = -1};
    optind = 1;
    opterr = 0;
    int c;
    long v;
    double d;
    while ((c = getopt_long(argc, argv, ":o:qh", longs, NULL)) != -1) {
        switch (c) {
        case 'o': o->output = optarg; break;
        case 'q': o->quiet = 1; break;
        case 'h': render_usage(stdout); return -1;
        case OPT_STATS: o->stats = 1; break;
        case OPT_WIDTH:
            if (!rt_parse_long(optarg, 1, RT_MAX_IMAGE_SIDE, &v))
                return bad_option("--width", optarg, "an integer in [1, 16384]");
            o->width = (int)v;
            break;
        case OPT_HEIGHT:
            if (!rt_parse_long(optarg, 1, RT_MAX_IMAGE_SIDE, &v))
                return bad_option("--height", optarg, "an integer in [1, 16384]");
            o->height = (int)v;
            break;
        case OPT_SPP:
            if (!rt_parse_long(optarg, 1, RT_MAX_SPP, &v))
                return bad_option("--spp", optarg, "an integer in [1, 1048576]");
            o->spp = (int)v;
            break;
        case OPT_THREADS:
            if (!rt_parse_long(optarg, 1, RT_MAX_THREADS, &v))
                return bad_option("--threads", optarg, "an integer in [1, 256]");
            o->threads = (int)v;
            break;
        case OPT_SEED:
            if (!rt_parse_long(optarg, 0, 2147483647L, &v))
                return bad_option("--seed", optarg, "an integer in [0, 2147483647]");
            o->seed = v;
            break;
        case OPT_TIME:
            if (!rt_parse_duration(optarg, &o->time_budget))
                return bad_option("--time", optarg, "a positive duration such as 10s, 2m or 1h");
            break;
        case OPT_TARGET:
            if (!rt_parse_positive(optarg, &d))
                return bad_option("--target-error", optarg, "a positive number such as 0.01");
            o->target_error = d;
            break;
        case OPT_EXPOSURE:
            if (!rt_parse_positive(optarg, &d))
                return bad_option("--exposure", optarg, "a positive number");
            o->exposure = (float)d;
            break;
        case OPT_SAMPLER:
            if (strcmp(optarg, "sobol") == 0)
                o->sampler = RT_SAMPLER_SOBOL;
            else if (strcmp(optarg, "independent") == 0)
                o->sampler = RT_SAMPLER_INDEPENDENT;
            else
                return bad_option("--sampler", optarg, "sobol or independent");
            break;
        case OPT_LIGHT:
            if (strcmp(optarg, "on") == 0)
                o->light_sampling = 1;
            else if (strcmp(optarg, "off") == 0)
                o->light_sampling = 0;
            else
                return bad_option("--light-sampling", optarg, "on or off");
            break;
        case ':':
            fprintf(stderr, "rt render: %s needs a value\n", argv[optind - 1]);
            return EXIT_BAD_INPUT;
        default:
            fprintf(stderr, "rt render: unknown option '%s' (try rt render --help)\n",
                    argv[optind - 1]);
            return EXIT_BAD_INPUT;
        }
    }
    if (optind < argc)
        o->scene_path = argv[optind++];
    if (optind < argc) {
        fprintf(stderr, "rt render: one scene file at most, got '%s' too\n", argv[optind]);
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

static void show_progress(int done, int total, double elapsed, double budget, bool finished)
{
    double fraction = (double)done / total;
    if (budget > 0.0 && elapsed / budget > fraction)
        fraction = elapsed / budget;
    double eta = fraction > 0.0 ? elapsed / fraction - elapsed : 0.0;
    fprintf(stderr, "\r\033[Krt: %d/%d spp  %.1f s elapsed  ETA %.1f s%s", done, total, elapsed,
            finished ? 0.0 : eta, finished ? "\n" : "");
}

/* Renders in passes that double in size, so progress and the time budget are
 * checked often early and rarely later. */
static rt_status render_passes(rt_renderer *renderer, const rt_render_plan *plan,
                               const render_options *o, bool progress)
{
    double start = now_seconds();
    int done = 0, total = plan->samples_per_pixel;
    int pass = 1;
    while (done < total && !rt_renderer_done(renderer)) {
        int count = pass < total - done ? pass : total - done;
        if (o->time_budget > 0.0) {
            /* Keep the last pass from overshooting the budget by much. */
            double elapsed = now_seconds() - start;
            double per_sample = done ? elapsed / done : 0.0;
            double left = o->time_budget - elapsed;
            if (left <= 0.0)
                break;
            if (per_sample > 0.0 && count * per_sample > left)
                count = (int)fmax(1.0, left / per_sample);
        }
        rt_status status = rt_renderer_render(renderer, count);
        if (status != RT_OK)
            return status;
        done += count;
        if (progress)
            show_progress(done, total, now_seconds() - start, o->time_budget, false);
        double pass_seconds = now_seconds() - start;
        if (pass < 64 && pass_seconds < 30.0)
            pass *= 2;
    }
    if (progress)
        show_progress(done, total, now_seconds() - start, 0.0, true);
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
    rt_scene scene;
    rt_error err;
    rt_status status;
    if (o.scene_path) {
        status = rt_scene_load_file(&scene, o.scene_path, &err);
    } else {
        const char *json = rt_default_scene_json();
        status = rt_scene_load_string(&scene, json, strlen(json), "(built-in lecture1.json)", &err);
    }
    if (status != RT_OK) {
        /* The shipped scenes' meshes and textures are made, not committed. */
        const char *hint = status == RT_ERR_IO && strstr(err.message, "meshes/")
                               ? " (run make meshes: meshes/ is made, not committed)"
                               : "";
        fprintf(stderr, "rt: %s%s\n", err.message, hint);
        return EXIT_BAD_INPUT; /* a missing, unreadable or invalid scene */
    }
    rt_scene_apply_overrides(&scene, &(rt_scene_overrides){o.width, o.height, o.spp, o.seed,
                                                           o.time_budget, o.target_error,
                                                           o.sampler, o.light_sampling});
    rt_renderer *renderer = NULL;
    status = rt_renderer_create(&scene, o.threads, &renderer, &err);
    if (status != RT_OK) {
        fprintf(stderr, "rt: %s\n", err.message);
        rt_scene_free(&scene);
        return status == RT_ERR_NOMEM ? EXIT_FAILURE_RUN : EXIT_BAD_INPUT;
    }
    rt_render_plan plan;
    rt_renderer_plan_get(renderer, &plan);
    if (plan.deterministic && o.spp > 1 && !o.quiet)
        fprintf(stderr,
                "rt: note: this scene is deterministic (direct light from point lights, no "
                "jitter): 1 sample per pixel is exact, so --spp %d is not needed\n",
                o.spp);
    bool progress = !o.quiet && isatty(STDERR_FILENO) && !plan.deterministic;
    status = render_passes(renderer, &plan, &o, progress);
    int code = EXIT_OK;
    if (status != RT_OK) {
        fprintf(stderr, "rt: render failed\n");
        code = EXIT_FAILURE_RUN;
    } else {
        float *rgb = malloc((size_t)scene.width * scene.height * 3 * sizeof *rgb);
        if (!rgb) {
            fprintf(stderr, "rt: out of memory for the output image\n");
            code = EXIT_FAILURE_RUN;
        } else {
            rt_renderer_copy_radiance(renderer, rgb);
            status = rt_image_write(o.output, format, rgb, scene.width, scene.height, o.exposure,
                                    &err);
            if (status != RT_OK) {
                fprintf(stderr, "rt: %s\n", err.message);
                code = EXIT_FAILURE_RUN;
            }
            free(rgb);
        }
        if (o.stats)
            print_stats(renderer, &scene);
    }
    rt_renderer_free(renderer);
    rt_scene_free(&scene);
    return code;
}
