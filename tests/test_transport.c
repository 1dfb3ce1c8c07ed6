/* test_transport.c — light transport against closed forms and against
 * itself: the white furnace, invisible objects in a uniform emitter, a
 * plane under a spherical light (π L sin²α), NEE+MIS against BSDF-only on
 * cornell, caustic connections against the eye paths alone, bit-identical sums for any thread count or pass split, and no
 * NaN or Inf from any shipped scene.
 *
 * Statistical tolerances: each pixel's sample variance comes from a render
 * made one sample per pass (tests/reference/stats.c); a mean is accepted
 * within K standard errors of its expected value. The standard errors are
 * conservative for Sobol points (stratified samples vary less than their
 * sample variance says), so a correct renderer fails with a probability
 * below the Gaussian tail of K, while a bias of a few standard errors, which
 * the counts below make a few percent or less, fails. */
#include <criterion/criterion.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reference/regions.h"
#include "reference/stats.h"

#define K_SIGMA 5.0

static void load(rt_scene *scene, const char *path)
{
    rt_error err;
    cr_assert_eq(rt_scene_load_file(scene, path, &err), RT_OK, "%s", err.message);
}

static rt_material *material(rt_scene *scene, const char *name)
{
    int index = rt_scene_find_material(scene, name);
    cr_assert_geq(index, 0, "no material %s", name);
    return &scene->materials[index];
}

static void render_stats(const rt_scene *scene, int samples, pixel_stats *out)
{
    rt_error err;
    cr_assert(pixel_stats_render(scene, samples, 1, out, &err), "%s", err.message);
}

/* Every pixel within K σ of `expected` (plus a 1e-12 floor for pixels
 * whose samples are all equal), and the whole image's mean too. Under the
 * hypothesis every pixel estimates the same value with the same
 * distribution, so σ comes from the variance pooled over all pixels: a
 * single pixel's own estimate from 64 samples of a skewed (Russian-roulette)
 * distribution is low exactly when its mean is low, which made a 5σ test
 * fail by chance. */
static void expect_uniform_image(const pixel_stats *s, double expected, const char *what)
{
    int bad = 0, n = s->width * s->height;
    double pooled[3] = {0, 0, 0};
    for (int p = 0; p < n; p++)
        for (int c = 0; c < 3; c++)
            pooled[c] += s->variance[3 * p + c] / n;
    for (int p = 0; p < n; p++)
        for (int c = 0; c < 3; c++) {
            double se = sqrt(pooled[c] / s->samples);
            double error = fabs(s->mean[3 * p + c] - expected);
            if (error > K_SIGMA * se + 1e-12 * expected && bad++ < 3)
                cr_expect_fail("%s: pixel %d channel %d = %.9g ± %.3g, expected %.9g", what, p, c,
                               s->mean[3 * p + c], se, expected);
        }
    cr_expect_eq(bad, 0, "%s: %d pixel channels off", what, bad);
    double mean[3], se[3];
    pixel_stats_region(s, 0, 0, s->width, s->height, mean, se);
    for (int c = 0; c < 3; c++)
        cr_expect(fabs(mean[c] - expected) <= K_SIGMA * se[c] + 1e-12 * expected,
                  "%s: image mean %.9g ± %.3g, expected %.9g", what, mean[c], se[c], expected);
}

/* ------------------------------------------------------------ furnace */

Test(transport, white_furnace_converges_to_e_over_one_minus_albedo)
{
    /* L = E + ρ L inside a closed sphere, so L = E/(1 − ρ) in every
     * direction. 256 pixels × 64 samples; the pixel test at 5σ. */
    const double albedos[] = {0.5, 0.8};
    for (int a = 0; a < 2; a++)
        for (int nee = 0; nee < 2; nee++) {
            rt_scene scene;
            load(&scene, "tests/scenes/transport/furnace.json");
            material(&scene, "wall")->albedo = (rt_vec3){albedos[a], albedos[a], albedos[a]};
            scene.integrator.light_sampling = nee;
            pixel_stats s;
            render_stats(&scene, 64, &s);
            char what[64];
            snprintf(what, sizeof what, "furnace albedo %g nee %d", albedos[a], nee);
            expect_uniform_image(&s, 1.0 / (1.0 - albedos[a]), what);
            pixel_stats_free(&s);
            rt_scene_free(&scene);
        }
}

static void uniform_emitter_case(rt_material ball, int nee, double expected, const char *what)
{
    rt_scene scene;
    load(&scene, "tests/scenes/transport/uniform_emitter.json");
    *material(&scene, "ball") = ball;
    scene.integrator.light_sampling = nee;
    pixel_stats s;
    render_stats(&scene, 32, &s);
    expect_uniform_image(&s, expected, what);
    pixel_stats_free(&s);
    rt_scene_free(&scene);
}

Test(transport, lossless_spheres_are_invisible_in_a_uniform_emitter)
{
    /* Radiance 0.7 arrives from every direction and nothing absorbs: every
     * pixel is 0.7. Glass and mirror paths carry weight exactly 1 (no
     * roulette in this scene), so their pixels must be 0.7 to 1e-12. */
    for (int nee = 0; nee < 2; nee++) {
        uniform_emitter_case((rt_material){.type = RT_MATERIAL_DIELECTRIC, .albedo = {1, 1, 1},
                                           .ior = 1.5, .fresnel = RT_FRESNEL_EXACT},
                             nee, 0.7, "exact-Fresnel glass");
        uniform_emitter_case((rt_material){.type = RT_MATERIAL_DIELECTRIC, .albedo = {1, 1, 1},
                                           .ior = 2.4, .fresnel = RT_FRESNEL_SCHLICK},
                             nee, 0.7, "Schlick glass");
        uniform_emitter_case((rt_material){.type = RT_MATERIAL_MIRROR, .albedo = {1, 1, 1}}, nee,
                             0.7, "mirror");
        uniform_emitter_case((rt_material){.type = RT_MATERIAL_DIFFUSE, .albedo = {1, 1, 1}}, nee,
                             0.7, "white diffuse");
    }
}

Test(transport, diffuse_sphere_in_a_uniform_emitter_reflects_albedo_times_e)
{
    /* A convex diffuse ball sees only the emitter: L = ρ E exactly. With
     * NEE the light is sampled from inside its sphere (uniform directions)
     * and weighted by MIS against the cosine lobe. */
    for (int nee = 0; nee < 2; nee++)
        uniform_emitter_case((rt_material){.type = RT_MATERIAL_DIFFUSE, .albedo = {0.3, 0.3, 0.3}},
                             nee, 0.3 * 0.7, nee ? "albedo 0.3, NEE" : "albedo 0.3, BSDF only");
}

/* ------------------------------------------------------------ sphere light */

Test(transport, plane_under_a_sphere_light_matches_the_analytic_irradiance)
{
    /* E = π L sin²α for a fully visible spherical cap (sin α = R/d = 1/3),
     * so the diffuse plane's radiance is ρ/π · E = ρ L sin²α = 5/9.
     * NEE: 64 pixels × 256 samples, σ ≈ 0.05% of the value. BSDF only: a
     * sample hits the light with probability sin²α = 1/9, so 64 × 1024
     * samples give σ ≈ 1.1%; both at 5σ. */
    const double expected = 0.5 * 10.0 / 9.0;
    const int samples[] = {1024, 256};
    for (int nee = 0; nee < 2; nee++) {
        rt_scene scene;
        load(&scene, "tests/scenes/transport/sphere_light_plane.json");
        scene.integrator.light_sampling = nee;
        pixel_stats s;
        render_stats(&scene, samples[nee], &s);
        double mean[3], se[3];
        pixel_stats_region(&s, 0, 0, s.width, s.height, mean, se);
        for (int c = 0; c < 3; c++)
            cr_expect(fabs(mean[c] - expected) < K_SIGMA * se[c],
                      "%s: %.6f ± %.6f, analytic %.6f", nee ? "NEE+MIS" : "BSDF only", mean[c],
                      se[c], expected);
        cr_expect_lt(se[0], (nee ? 0.002 : 0.02) * expected, "the test is as tight as stated");
        pixel_stats_free(&s);
        rt_scene_free(&scene);
    }
}

Test(transport, nee_and_bsdf_sampling_agree_at_every_max_depth)
{
    /* Whatever max_depth means, both estimators must sum the same set of
     * paths: NEE at the last vertex allowed adds paths the BSDF estimator
     * would only reach by one more segment, so it must either be skipped
     * there or be matched by tracing that segment for emission. Under the
     * plane's light (the plane cannot see itself, the sky is black) every
     * max_depth gives either 0 or the direct light, the same for both. */
    for (int depth = 1; depth <= 3; depth++) {
        double mean[2][3], se[2][3];
        for (int nee = 0; nee < 2; nee++) {
            rt_scene scene;
            load(&scene, "tests/scenes/transport/sphere_light_plane.json");
            scene.integrator.light_sampling = nee;
            scene.integrator.max_depth = depth;
            pixel_stats s;
            render_stats(&scene, 256, &s);
            pixel_stats_region(&s, 0, 0, s.width, s.height, mean[nee], se[nee]);
            pixel_stats_free(&s);
            rt_scene_free(&scene);
        }
        double sigma = sqrt(se[0][0] * se[0][0] + se[1][0] * se[1][0]);
        cr_expect(fabs(mean[0][0] - mean[1][0]) <= K_SIGMA * sigma + 1e-12,
                  "max_depth %d: BSDF only %.5f ± %.5f, NEE %.5f ± %.5f", depth, mean[0][0],
                  se[0][0], mean[1][0], se[1][0]);
    }
}

/* ------------------------------------------------------------ cornell */

static void cornell(rt_scene *scene, int width, int height)
{
    load(scene, "scenes/cornell.json");
    scene->width = width;
    scene->height = height;
}

Test(transport, nee_mis_and_bsdf_only_agree_on_cornell, .timeout = 120)
{
    /* BSDF-only finds the light (radius 4) by chance, so it takes 4× the
     * samples; its regions still carry ~4% errors, the whole image ~1%. */
    pixel_stats s[2];
    const int samples[2] = {256, 64};
    for (int nee = 0; nee < 2; nee++) {
        rt_scene scene;
        cornell(&scene, 32, 32);
        scene.integrator.light_sampling = nee;
        render_stats(&scene, samples[nee], &s[nee]);
        rt_scene_free(&scene);
    }
    expect_regions_agree(s, 4, K_SIGMA, (const char *const[]){"BSDF only", "NEE+MIS"});
    pixel_stats_free(&s[0]);
    pixel_stats_free(&s[1]);
}

/* Σ over pixels and channels of variance / (mean² + 0.01): the per-sample
 * relMSE the error benchmark measures. */
static double relative_variance(const pixel_stats *s)
{
    double sum = 0.0;
    int n = 3 * s->width * s->height;
    for (int i = 0; i < n; i++)
        sum += s->variance[i] / (s->mean[i] * s->mean[i] + 1e-2);
    return sum / n;
}

Test(transport, caustic_connections_agree_with_eye_paths_alone_on_cornell, .timeout = 120)
{
    /* The same estimator with and without the light paths through the
     * mirror and glass balls: the same image within the error bars, and
     * far less variance with them (2.2× at this size, 3× on the benchmark's
     * 256×256 image; 1/0.7 is asked here). */
    pixel_stats s[2];
    for (int caustics = 0; caustics < 2; caustics++) {
        rt_scene scene;
        cornell(&scene, 32, 32);
        scene.integrator.caustics = caustics;
        rt_renderer *r;
        rt_error err;
        cr_assert_eq(rt_renderer_create(&scene, 1, &r, &err), RT_OK, "%s", err.message);
        rt_render_plan plan;
        rt_renderer_plan_get(r, &plan);
        cr_expect_eq(plan.caustic_pairs, caustics ? 2 : 0, "light × {mirror, glass}");
        cr_expect_eq(plan.caustic_splats, (bool)caustics);
        rt_renderer_free(r);
        render_stats(&scene, 128, &s[caustics]);
        rt_scene_free(&scene);
    }
    expect_regions_agree(s, 4, K_SIGMA, (const char *const[]){"eye paths", "with light paths"});
    double without = relative_variance(&s[0]), with = relative_variance(&s[1]);
    cr_expect_lt(with, 0.7 * without, "relative variance per sample %.4g with light paths, %.4g without",
                 with, without);
    printf("caustic connections on cornell 32x32: relative variance per sample %.4g, without %.4g\n",
           with, without);
    pixel_stats_free(&s[0]);
    pixel_stats_free(&s[1]);
}

/* smallpt at 48×36: the ceiling's rows, less the light's cap (rows 4–6,
 * columns 18–29) and the columns around it. */
static bool smallpt_ceiling(int x, int y) { return y < 4 || (y < 9 && (x < 16 || x >= 32)); }

/* Over the pixels `in` selects, channel 1: the relative difference of the
 * two renders' sums, its standard deviation, and each render's relative
 * variance per sample (as relative_variance). */
static void compare_ceiling(const pixel_stats s[2], double *difference, double *sigma,
                            double relative_variance_of[2])
{
    double d = 0.0, v = 0.0, base = 0.0, rel[2] = {0.0, 0.0};
    int n = 0;
    for (int y = 0; y < s[0].height; y++)
        for (int x = 0; x < s[0].width; x++) {
            if (!smallpt_ceiling(x, y))
                continue;
            int i = 3 * (y * s[0].width + x) + 1;
            d += s[1].mean[i] - s[0].mean[i];
            base += s[0].mean[i];
            v += (s[0].variance[i] + s[1].variance[i]) / s[0].samples;
            for (int k = 0; k < 2; k++)
                rel[k] += s[k].variance[i] / (s[k].mean[i] * s[k].mean[i] + 1e-2);
            n++;
        }
    *difference = d / base;
    *sigma = sqrt(v) / base;
    relative_variance_of[0] = rel[0] / n;
    relative_variance_of[1] = rel[1] / n;
}

Test(transport, second_chain_light_paths_agree_with_eye_paths_alone_on_smallpt, .timeout = 300)
{
    /* smallpt's ceiling sees the glass ball's floor caustic through the
     * ball (paths x z2 S S z1 S S L): only the eye path and the light path
     * extended through z1 make them, and they are a few % of the ceiling's
     * light. Measured when wrong (one light path per sample, 1024 spp): with
     * the eye paths' weight left at 1 (both count the paths) the ceiling
     * reads +4.9 % (6.3σ); with the extended light paths dropped but their
     * share taken from the eye paths, −4.9 % (7.5σ); right, −0.14 % (0.2σ).
     * The grid checks the rest of the image. The ceiling's variance must fall
     * well below the eye paths' (0.20× measured, 0.65× asked). */
    pixel_stats s[2];
    for (int caustics = 0; caustics < 2; caustics++) {
        rt_scene scene;
        load(&scene, "scenes/smallpt.json");
        scene.width = 48;
        scene.height = 36;
        scene.integrator.caustics = caustics;
        scene.integrator.caustic_paths = 1.0; /* the light paths' largest share */
        render_stats(&scene, 1024, &s[caustics]);
        rt_scene_free(&scene);
    }
    expect_regions_agree(s, 3, K_SIGMA, (const char *const[]){"eye paths", "with light paths"});
    double difference, sigma, variance[2];
    compare_ceiling(s, &difference, &sigma, variance);
    cr_expect_lt(fabs(difference), K_SIGMA * sigma, "ceiling: with light paths %+.4f of the eye paths' (σ %.4f)",
                 difference, sigma);
    cr_expect_lt(variance[1], 0.65 * variance[0],
                 "ceiling: relative variance per sample %.4g with light paths, %.4g without", variance[1],
                 variance[0]);
    printf("light paths on smallpt 48x36: ceiling %+.4f (σ %.4f) of the eye paths', relative variance per "
           "sample %.4g, without %.4g\n",
           difference, sigma, variance[1], variance[0]);
    pixel_stats_free(&s[0]);
    pixel_stats_free(&s[1]);
}

static rt_renderer *renderer_for(const rt_scene *scene, int threads)
{
    rt_renderer *r;
    rt_error err;
    cr_assert_eq(rt_renderer_create(scene, threads, &r, &err), RT_OK, "%s", err.message);
    return r;
}

static void expect_same_sums(const rt_renderer *a, const rt_renderer *b, size_t pixels,
                             const char *what)
{
    cr_expect_eq(memcmp(rt_renderer_counts(a), rt_renderer_counts(b), pixels * sizeof(uint32_t)), 0,
                 "%s: counts differ", what);
    cr_expect_eq(memcmp(rt_renderer_sums(a), rt_renderer_sums(b), pixels * 3 * sizeof(double)), 0,
                 "%s: sums differ", what);
}

/* The render splats light paths, so what follows tests their order too. */
static void expect_splats(const rt_renderer *r)
{
    rt_render_plan plan;
    rt_renderer_plan_get(r, &plan);
    cr_expect(plan.caustic_splats, "the plan traces light paths into the image");
}

Test(transport, cornell_sums_do_not_depend_on_threads_or_passes)
{
    /* 40×24: partial 16×16 tiles on both axes. */
    rt_scene scene;
    cornell(&scene, 40, 24);
    size_t n = (size_t)scene.width * scene.height;
    rt_renderer *one = renderer_for(&scene, 1), *two = renderer_for(&scene, 2);
    rt_renderer *passes = renderer_for(&scene, 2);
    expect_splats(one);
    rt_renderer_render(one, 8);
    rt_renderer_render(two, 8);
    rt_renderer_render(passes, 1);
    rt_renderer_render(passes, 3);
    rt_renderer_render(passes, 4);
    expect_same_sums(one, two, n, "1 vs 2 threads");
    expect_same_sums(one, passes, n, "8 vs 1+3+4");
    cr_expect_eq(rt_renderer_counts(one)[0], 8u);
    double total = 0.0;
    for (size_t i = 0; i < 3 * n; i++)
        total += rt_renderer_sums(one)[i];
    cr_expect_gt(total, 0.0, "the render is not black");
    rt_renderer_free(one);
    rt_renderer_free(two);
    rt_renderer_free(passes);
    rt_scene_free(&scene);
}

/* ------------------------------------------------------------ NaN / Inf */

Test(transport, no_shipped_scene_gives_nan_or_inf)
{
    DIR *dir = opendir("scenes");
    cr_assert_not_null(dir, "run the tests from the repository root");
    int scenes = 0;
    for (struct dirent *e; (e = readdir(dir));) {
        size_t length = strlen(e->d_name);
        if (length < 6 || strcmp(e->d_name + length - 5, ".json") != 0)
            continue;
        char path[512];
        snprintf(path, sizeof path, "scenes/%s", e->d_name);
        rt_scene scene;
        load(&scene, path);
        scene.width = 24;
        scene.height = 16;
        scene.integrator.spp = 4;
        rt_renderer *r = renderer_for(&scene, 1);
        rt_renderer_render(r, 4);
        /* The renderer drops a non-finite sample (one would poison its pixel
         * forever) and counts it: the count is what must be zero. */
        rt_render_stats stats;
        rt_renderer_stats_get(r, &stats);
        cr_expect_eq(stats.nonfinite_samples, 0, "%s: %llu NaN/Inf samples of %llu", path,
                     (unsigned long long)stats.nonfinite_samples,
                     (unsigned long long)stats.samples_total);
        cr_expect_gt(stats.samples_total, 0);
        float *rgb = malloc(sizeof(float) * 3 * 24 * 16);
        rt_renderer_copy_radiance(r, rgb);
        for (int i = 0; i < 3 * 24 * 16; i++)
            cr_assert(isfinite(rgb[i]), "%s: pixel value %g", path, rgb[i]);
        free(rgb);
        rt_renderer_free(r);
        rt_scene_free(&scene);
        scenes++;
    }
    closedir(dir);
    cr_expect_geq(scenes, 3, "found %d scenes", scenes);
}
