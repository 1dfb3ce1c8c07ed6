/* test_sampling.c — the warps of sampling.c, the sphere-light sampling of
 * light.c and the samplers of sampler.c against what their headers state.
 *
 * Each warp gets a chi-square goodness-of-fit test in the style of pbrt-v4's
 * and Mitsuba's: N i.i.d. inputs (fixed seed), the outputs binned over a
 * parameterisation of the whole space (so samples that leave the support
 * land in bins the pdf gives zero, which fails outright), expected counts
 * from Gauss–Legendre integration of the stated pdf over each bin, bins expecting
 * fewer than 5 pooled, and the p-value compared with 1e-4. With N = 2e5 and
 * a few hundred bins this detects a pdf that is off by about 2% anywhere. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/internal/light.h"
#include "core/internal/sampler.h"
#include "core/internal/sampling.h"
#include "reference/stats.h"

#define SAMPLES 200000
#define SIGNIFICANCE 1e-4

/* A histogram over [a0,a1]×[b0,b1] in na×nb bins plus one overflow bin for
 * anything outside (whose expected count is zero). */
typedef struct histogram {
    int na, nb;
    double a0, a1, b0, b1;
    double *observed, *expected;
} histogram;

static histogram histogram_make(int na, double a0, double a1, int nb, double b0, double b1)
{
    histogram h = {na, nb, a0, a1, b0, b1, NULL, NULL};
    h.observed = calloc((size_t)(na * nb + 1), sizeof(double));
    h.expected = calloc((size_t)(na * nb + 1), sizeof(double));
    return h;
}

static void histogram_add(histogram *h, double a, double b)
{
    int i = (int)floor((a - h->a0) / (h->a1 - h->a0) * h->na);
    int j = (int)floor((b - h->b0) / (h->b1 - h->b0) * h->nb);
    if (!(i >= 0 && i < h->na && j >= 0 && j < h->nb)) {
        h->observed[h->na * h->nb]++; /* outside the domain (or NaN) */
        return;
    }
    h->observed[i * h->nb + j]++;
}

/* Expected counts: N × ∫ density over each bin, density given in (a, b). */
static void histogram_expect(histogram *h, double (*density)(double, double, const void *),
                             const void *ctx, double n)
{
    double da = (h->a1 - h->a0) / h->na, db = (h->b1 - h->b0) / h->nb;
    for (int i = 0; i < h->na; i++)
        for (int j = 0; j < h->nb; j++)
            h->expected[i * h->nb + j] =
                n * integrate_2d(density, ctx, h->a0 + i * da, h->a0 + (i + 1) * da,
                               h->b0 + j * db, h->b0 + (j + 1) * db, 2);
}

static void histogram_check(histogram *h, const char *what)
{
    chi2_result r = chi2_test(h->observed, h->expected, h->na * h->nb + 1);
    cr_expect_eq(r.zero_expected_hits, 0, "%s: %d bins the pdf gives zero received samples", what,
                 r.zero_expected_hits);
    cr_expect_gt(r.p_value, SIGNIFICANCE, "%s: chi-square %.1f with %d dof, p = %.3g < %g", what,
                 r.statistic, r.dof, r.p_value, SIGNIFICANCE);
    free(h->observed);
    free(h->expected);
}

/* Spherical coordinates of a unit vector around +z. */
static void to_spherical(rt_vec3 w, double *theta, double *phi)
{
    *theta = atan2(sqrt(w.x * w.x + w.y * w.y), w.z);
    *phi = atan2(w.y, w.x);
    if (*phi < 0.0)
        *phi += 2.0 * M_PI;
}

/* ------------------------------------------------------------ hemisphere */

/* Density in (θ, φ) of the stated pdf cosθ/π: pdf · sinθ. */
static double cosine_density(double theta, double phi, const void *ctx)
{
    (void)phi;
    (void)ctx;
    return fmax(0.0, cos(theta)) / M_PI * sin(theta);
}

Test(sampling, cosine_hemisphere_matches_its_pdf)
{
    /* The whole sphere is binned: a sample below the horizon is a failure. */
    histogram h = histogram_make(20, 0.0, M_PI, 40, 0.0, 2.0 * M_PI);
    test_rng rng;
    test_rng_seed(&rng, 1);
    for (int k = 0; k < SAMPLES; k++) {
        double u = test_rng_uniform(&rng), v = test_rng_uniform(&rng);
        rt_vec3 w = sample_cosine_hemisphere(u, v);
        cr_assert(fabs(vec3_norm(w) - 1.0) < 1e-12, "not unit: (%g, %g, %g)", w.x, w.y, w.z);
        double theta, phi;
        to_spherical(w, &theta, &phi);
        histogram_add(&h, theta, phi);
    }
    histogram_expect(&h, cosine_density, NULL, SAMPLES);
    histogram_check(&h, "cosine hemisphere");
}

/* ------------------------------------------------------------ cone */

typedef struct cone {
    double one_minus_cos_max;
    double pdf; /* the pdf the code states for a direction inside the cone */
} cone;

/* Bins run over t = (1 − cosθ)/(1 − cosθmax), which is uniform in [0, 1]
 * for the stated pdf whatever the cone's size; dω = (1 − cosθmax) dt dφ. */
static double cone_density(double t, double phi, const void *ctx)
{
    (void)phi;
    const cone *c = ctx;
    return t <= 1.0 ? c->pdf * c->one_minus_cos_max : 0.0;
}

/* 1 − cos of the angle between unit vectors, without cancellation. */
static double one_minus_cos_between(rt_vec3 a, rt_vec3 b) { return 0.5 * vec3_norm2(vec3_sub(a, b)); }

Test(sampling, cone_matches_its_pdf_for_every_size)
{
    /* From the whole sphere down to a cone 1.4e-7 rad wide, where 1 − cosθ
     * is 1e-14 and sinθ from 1 − cos²θ would keep only ~90 distinct values. */
    const double sizes[] = {2.0, 1.0, 0.3, 1e-3, 5e-11, 1e-14};
    for (int s = 0; s < 6; s++) {
        cone c = {sizes[s], 1.0 / (2.0 * M_PI * sizes[s])};
        histogram h = histogram_make(20, 0.0, 1.5, 32, 0.0, 2.0 * M_PI);
        test_rng rng;
        test_rng_seed(&rng, 2 + (uint64_t)s);
        for (int k = 0; k < SAMPLES / 4; k++) {
            rt_vec3 w = sample_cone(test_rng_uniform(&rng), test_rng_uniform(&rng), sizes[s]);
            cr_assert(fabs(vec3_norm(w) - 1.0) < 1e-12);
            double theta, phi;
            to_spherical(w, &theta, &phi);
            histogram_add(&h, one_minus_cos_between(w, vec3(0, 0, 1)) / sizes[s], phi);
        }
        histogram_expect(&h, cone_density, &c, SAMPLES / 4);
        char what[64];
        snprintf(what, sizeof what, "cone 1 - cos = %g", sizes[s]);
        histogram_check(&h, what);
    }
}

Test(sampling, sphere_light_samples_its_cone_with_its_pdf)
{
    /* A light of radius R seen from distance d subtends the cone
     * sin θmax = R/d, solid angle 2π(1 − cosθmax); inside it every direction
     * sees the light. The pdf must be 1 over that solid angle, every sample
     * must lie in the cone and hit the sphere at the distance returned. */
    const double ratios[] = {0.0 /* inside */, 0.9, 0.5, 0.1, 1e-3, 1e-7};
    rt_vec3 p = vec3(0.3, -0.2, 0.1);
    for (int s = 0; s < 6; s++) {
        double radius = 2.0;
        double distance = ratios[s] > 0.0 ? radius / ratios[s] : 0.5;
        rt_vec3 axis = vec3_normalize(vec3(1, 2, -2));
        area_light light = {.sphere = 7, .center = vec3_madd(p, axis, distance), .radius = radius,
                            .radiance = vec3(1, 1, 1)};
        double sin2 = ratios[s] * ratios[s];
        double solid_omc = ratios[s] > 0.0 ? sin2 / (1.0 + sqrt(1.0 - sin2)) : 2.0;
        cone c = {solid_omc, 0.0};
        histogram h = histogram_make(20, 0.0, 1.5, 32, 0.0, 2.0 * M_PI);
        rt_vec3 t, b;
        vec3_basis(axis, &t, &b);
        test_rng rng;
        test_rng_seed(&rng, 10 + (uint64_t)s);
        for (int k = 0; k < SAMPLES / 4; k++) {
            light_sample ls;
            cr_assert(area_light_sample(&light, p, 0, test_rng_uniform(&rng),
                                        test_rng_uniform(&rng), &ls));
            double pdf = area_light_pdf(&light, p, 0, ls.direction);
            cr_assert_eq(ls.pdf, pdf, "sample pdf %.17g, area_light_pdf %.17g", ls.pdf, pdf);
            c.pdf = pdf;
            rt_vec3 q = vec3_madd(p, ls.direction, ls.distance);
            cr_assert(fabs(vec3_norm(vec3_sub(q, light.center)) - radius) < 1e-9 * distance,
                      "sample at distance %.17g is not on the light", ls.distance);
            rt_vec3 w = ls.direction;
            double phi = atan2(vec3_dot(w, b), vec3_dot(w, t));
            histogram_add(&h, one_minus_cos_between(w, axis) / solid_omc,
                          phi < 0.0 ? phi + 2.0 * M_PI : phi);
        }
        /* The pdf integrates to 1 over the cone: exact maths, so 1e-9 (the
         * cancelling 1 − √(1 − sin²) is 1% off at R/d = 1e-7). */
        cr_expect(fabs(c.pdf * 2.0 * M_PI * solid_omc - 1.0) < 1e-9,
                  "R/d = %g: pdf × solid angle = %.15g", ratios[s], c.pdf * 2.0 * M_PI * solid_omc);
        histogram_expect(&h, cone_density, &c, SAMPLES / 4);
        char what[64];
        snprintf(what, sizeof what, "sphere light R/d = %g", ratios[s]);
        histogram_check(&h, what);
    }
}

Test(sampling, sphere_light_is_not_sampled_from_itself)
{
    area_light light = {.sphere = 3, .center = vec3(0, 0, 0), .radius = 1.0, .radiance = vec3(1, 1, 1)};
    light_sample ls;
    cr_expect_not(area_light_sample(&light, vec3(1, 0, 0), 3, 0.5, 0.5, &ls));
    cr_expect_eq(area_light_pdf(&light, vec3(1, 0, 0), 3, vec3(-1, 0, 0)), 0.0);
}

/* ------------------------------------------------------------ lens disk */

/* Bins over (r, φ) out to r = 1.2: dA = r dr dφ, stated pdf 1/π inside. */
static double disk_density(double r, double phi, const void *ctx)
{
    (void)phi;
    (void)ctx;
    return r <= 1.0 ? r / M_PI : 0.0;
}

Test(sampling, concentric_disk_is_uniform_on_the_disk)
{
    histogram h = histogram_make(12, 0.0, 1.2, 32, 0.0, 2.0 * M_PI);
    test_rng rng;
    test_rng_seed(&rng, 3);
    for (int k = 0; k < SAMPLES; k++) {
        double x, y;
        sample_concentric_disk(test_rng_uniform(&rng), test_rng_uniform(&rng), &x, &y);
        double phi = atan2(y, x);
        histogram_add(&h, sqrt(x * x + y * y), phi < 0.0 ? phi + 2.0 * M_PI : phi);
    }
    histogram_expect(&h, disk_density, NULL, SAMPLES);
    histogram_check(&h, "concentric disk");
}

Test(sampling, concentric_disk_maps_the_square_corners_and_centre)
{
    double x, y;
    sample_concentric_disk(0.5, 0.5, &x, &y);
    cr_expect(x == 0.0 && y == 0.0);
    sample_concentric_disk(1.0, 0.5, &x, &y);
    cr_expect(fabs(x - 1.0) < 1e-15 && fabs(y) < 1e-15);
    sample_concentric_disk(0.0, 0.0, &x, &y); /* corner → radius 1 at 225° */
    cr_expect(fabs(x * x + y * y - 1.0) < 1e-15 && x < 0.0 && y < 0.0);
}

/* ------------------------------------------------------------ pixel filters */

typedef struct filter_1d {
    double (*pdf)(double x, int sub);
    int sub;
} filter_1d;

static double filter_density(double x, double unused, const void *ctx)
{
    (void)unused;
    const filter_1d *f = ctx;
    return f->pdf(x, f->sub);
}

static double tent_of(double x, int sub)
{
    (void)sub;
    return tent_pdf(x);
}

static double gaussian_of(double x, int sub)
{
    (void)sub;
    return gaussian_pdf(x);
}

/* smallpt: dx = (sx + 0.5 + t)/2 from the pixel's corner with t a tent on
 * [−1, 1], so the offset from the centre x = dx − 0.5 has the density
 * 2 · tent(2(x + 0.5) − sx − 0.5): a tent of half-width ½ pixel centred on
 * the sub-pixel's centre, ∓¼. Derived from smallpt's source, not from
 * sampling.c. */
static double smallpt_of(double x, int sub)
{
    double t = 2.0 * (x + 0.5) - sub - 0.5;
    return fabs(t) < 1.0 ? 2.0 * (1.0 - fabs(t)) : 0.0;
}

static void check_filter(double (*warp)(double, int), filter_1d f, double lo, double hi, int bins,
                         int samples, const char *what)
{
    histogram h = histogram_make(bins, lo, hi, 1, 0.0, 1.0);
    test_rng rng;
    test_rng_seed(&rng, 4 + (uint64_t)f.sub);
    for (int k = 0; k < samples; k++)
        histogram_add(&h, warp(test_rng_uniform(&rng), f.sub), 0.5);
    histogram_expect(&h, filter_density, &f, samples);
    histogram_check(&h, what);
}

static double tent_warp(double u, int sub)
{
    (void)sub;
    return sample_tent(u);
}

static double gaussian_warp(double u, int sub)
{
    (void)sub;
    return sample_gaussian(u);
}

Test(sampling, pixel_filters_match_their_pdfs)
{
    /* Bin edges fall on the kinks (0, ±1) and the truncation (±1.5). */
    check_filter(tent_warp, (filter_1d){tent_of, 0}, -1.25, 1.25, 50, SAMPLES, "tent");
    /* sample_gaussian bisects erf 60 times: fewer samples keep ASan fast. */
    check_filter(gaussian_warp, (filter_1d){gaussian_of, 0}, -1.75, 1.75, 70, SAMPLES / 4,
                 "gaussian");
    check_filter(sample_smallpt, (filter_1d){smallpt_of, 0}, -1.0, 1.0, 40, SAMPLES,
                 "smallpt sub-pixel 0");
    check_filter(sample_smallpt, (filter_1d){smallpt_of, 1}, -1.0, 1.0, 40, SAMPLES,
                 "smallpt sub-pixel 1");
}

Test(sampling, filter_pdfs_integrate_to_one)
{
    filter_1d tent = {tent_of, 0}, gauss = {gaussian_of, 0};
    double t = 0.0, g = 0.0;
    for (int i = 0; i < 40; i++) /* the kinks on interval edges */
        t += integrate_2d(filter_density, &tent, -1.0 + i * 0.05, -1.0 + (i + 1) * 0.05, 0, 1, 2);
    for (int i = 0; i < 60; i++)
        g += integrate_2d(filter_density, &gauss, -1.5 + i * 0.05, -1.5 + (i + 1) * 0.05, 0, 1, 2);
    cr_expect(fabs(t - 1.0) < 1e-12, "tent integrates to %.15g", t);
    cr_expect(fabs(g - 1.0) < 1e-9, "gaussian integrates to %.15g", g);
    cr_expect_eq(gaussian_pdf(1.6), 0.0);
    cr_expect_eq(tent_pdf(-1.0), 0.0);
}

/* Light tracing splats with pixel_filter_pdf: it must be the density the
 * camera's offsets are drawn from (smallpt: both sub-pixels' mean), 1 in
 * total, and 0 past pixel_filter_radius. */
Test(sampling, splat_filter_pdfs_are_the_sampled_densities)
{
    const rt_filter_type filters[] = {RT_FILTER_BOX, RT_FILTER_TENT, RT_FILTER_GAUSSIAN,
                                      RT_FILTER_SMALLPT};
    const char *names[] = {"box", "tent", "gaussian", "smallpt"};
    for (int f = 0; f < 4; f++) {
        double radius = pixel_filter_radius(filters[f]), total = 0.0;
        const int steps = 120000;
        for (int i = 0; i < steps; i++) { /* midpoints: exact at every kink */
            double x = -radius + (i + 0.5) * (2.0 * radius / steps);
            total += pixel_filter_pdf(filters[f], x) * (2.0 * radius / steps);
        }
        cr_expect(fabs(total - 1.0) < 1e-6, "%s: integrates to %.9g", names[f], total);
        cr_expect_eq(pixel_filter_pdf(filters[f], radius + 1e-9), 0.0, "%s", names[f]);
        cr_expect_eq(pixel_filter_pdf(filters[f], -radius - 1e-9), 0.0, "%s", names[f]);
    }
    for (double x = -0.8; x <= 0.8; x += 0.01)
        cr_expect(fabs(pixel_filter_pdf(RT_FILTER_SMALLPT, x) -
                       0.5 * (smallpt_of(x, 0) + smallpt_of(x, 1))) < 1e-12,
                  "smallpt at %g", x);
    for (double x = -1.2; x <= 1.2; x += 0.01)
        cr_expect_eq(pixel_filter_pdf(RT_FILTER_TENT, x), tent_pdf(x));
}

/* ------------------------------------------------------------ samplers */

Test(sampler, values_are_in_the_unit_interval_and_deterministic)
{
    const rt_sampler_type types[] = {RT_SAMPLER_SOBOL, RT_SAMPLER_INDEPENDENT};
    for (int t = 0; t < 2; t++)
        for (uint32_t pixel = 0; pixel < 64; pixel += 7)
            for (uint32_t index = 0; index < 300; index += 13)
                for (uint32_t dim = 0; dim < 40; dim++) {
                    sampler a, b;
                    sampler_start(&a, types[t], pixel, index, 99);
                    double v = sampler_get(&a, dim);
                    cr_assert(v >= 0.0 && v < 1.0, "value %.17g", v);
                    sampler_start(&b, types[t], pixel, index, 99);
                    (void)sampler_get(&b, dim + 1); /* no hidden state */
                    cr_assert_eq(sampler_get(&b, dim), v);
                }
    /* The extreme index and seed stay in range too. */
    sampler s;
    sampler_start(&s, RT_SAMPLER_SOBOL, UINT32_MAX, UINT32_MAX, UINT32_MAX);
    for (uint32_t dim = 0; dim < 8; dim++)
        cr_assert(sampler_get(&s, dim) < 1.0);
}

Test(sampler, seed_and_pixel_change_the_sequence)
{
    sampler a, b, c;
    sampler_start(&a, RT_SAMPLER_SOBOL, 5, 3, 1);
    sampler_start(&b, RT_SAMPLER_SOBOL, 5, 3, 2);
    sampler_start(&c, RT_SAMPLER_SOBOL, 6, 3, 1);
    cr_expect_neq(sampler_get(&a, 0), sampler_get(&b, 0));
    cr_expect_neq(sampler_get(&a, 0), sampler_get(&c, 0));
}

/* One point of the first 2^k of a half (the even or the odd samples, each
 * its own Sobol sequence, sampler.c) in every elementary interval of area
 * 2^-k: for every split a + b = k, each cell of the 2^a × 2^b grid holds
 * exactly one point (a (0, k, 2)-net). Owen scrambling and Burley's index
 * shuffle both preserve this, so it must hold per pixel, for any seed. */
static void check_net(uint32_t pixel, uint32_t seed, uint32_t dim_x, int k, uint32_t half)
{
    uint32_t n = 1u << k;
    double *x = malloc(sizeof(double) * n), *y = malloc(sizeof(double) * n);
    for (uint32_t i = 0; i < n; i++) {
        sampler s;
        sampler_start(&s, RT_SAMPLER_SOBOL, pixel, 2 * i + half, seed);
        x[i] = sampler_get(&s, dim_x);
        y[i] = sampler_get(&s, dim_x + 1);
    }
    int *cells = malloc(sizeof(int) * n);
    for (int a = 0; a <= k; a++) {
        for (uint32_t c = 0; c < n; c++)
            cells[c] = 0;
        for (uint32_t i = 0; i < n; i++) {
            uint32_t cx = (uint32_t)(x[i] * (double)(1u << a));
            uint32_t cy = (uint32_t)(y[i] * (double)(1u << (k - a)));
            cells[cx * (1u << (k - a)) + cy]++;
        }
        for (uint32_t c = 0; c < n; c++)
            cr_assert_eq(cells[c], 1,
                         "pixel %u seed %u half %u dims (%u,%u): %u points, %d in cell %u of %d×%d",
                         pixel, seed, half, dim_x, dim_x + 1, n, cells[c], c, 1 << a, 1 << (k - a));
    }
    free(cells);
    free(x);
    free(y);
}

Test(sampler, sobol_first_points_are_stratified_per_pixel)
{
    const uint32_t pixels[] = {0, 1, 777, 123456};
    for (int p = 0; p < 4; p++)
        for (uint32_t seed = 0; seed < 3; seed++)
            for (int k = 1; k <= 10; k++)
                for (uint32_t half = 0; half < 2; half++) {
                    check_net(pixels[p], seed, DIM_FILTER_X, k, half); /* the pixel filter */
                    check_net(pixels[p], seed, (uint32_t)bounce_dim(0, DIM_BSDF_U), k, half);
                    check_net(pixels[p], seed, (uint32_t)bounce_dim(0, DIM_LIGHT_U), k, half);
                }
    /* (Only the first two coordinates of a 4-D block form a net, so every
     * 2-D draw sits there: filter, BSDF and light samples.) */
}

/* The even and the odd half of a pixel's samples are independent, so that
 * (a − b)²/4 estimates the variance of their mean without bias (the film's
 * error estimate, the denoiser). Per pixel, the means A and B of 8 points
 * of each half of a discontinuous integrand (the indicator of a disc, the
 * shape of an edge or a light's silhouette): their correlation over 20000
 * pixels has a standard error of 1/√20000 = 0.007 if they are independent;
 * halves taken from one Sobol net (one point of every consecutive pair in
 * each) are anti-correlated, about −0.5 here. And the estimate itself:
 * the mean of (A − B)²/4 is the variance of (A + B)/2 over the pixels. */
Test(sampler, sobol_halves_are_independent)
{
    enum { PIXELS = 20000, N = 8 };
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, est = 0, sm = 0, smm = 0;
    for (uint32_t p = 0; p < PIXELS; p++) {
        double mean[2] = {0, 0};
        for (uint32_t i = 0; i < 2 * N; i++) {
            sampler s;
            sampler_start(&s, RT_SAMPLER_SOBOL, p, i, 7);
            double u, v;
            sampler_get2(&s, (uint32_t)bounce_dim(0, DIM_BSDF_U), &u, &v);
            mean[i & 1u] += ((u - 0.4) * (u - 0.4) + (v - 0.55) * (v - 0.55) < 0.09) / (double)N;
        }
        double a = mean[0], b = mean[1], m = 0.5 * (a + b);
        sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b;
        est += 0.25 * (a - b) * (a - b), sm += m, smm += m * m;
    }
    double n = PIXELS, cov = sab / n - (sa / n) * (sb / n);
    double corr = cov / sqrt((saa / n - (sa / n) * (sa / n)) * (sbb / n - (sb / n) * (sb / n)));
    double var_mean = smm / n - (sm / n) * (sm / n);
    cr_log_info("Sobol halves, disc indicator, 8 points each: correlation %.4f, "
                "estimated variance of the mean %.4g, measured %.4g",
                corr, est / n, var_mean);
    cr_assert(fabs(corr) < 0.03, "even and odd halves correlated: %.4f", corr);
    /* est/n and var_mean are both means over 20000 pixels of a bounded
     * quantity: a few per cent apart when the halves are independent. */
    cr_assert(fabs(est / n / var_mean - 1.0) < 0.1, "estimated %.4g, measured %.4g", est / n,
              var_mean);
}

Test(sampler, sobol_hands_deep_dimensions_to_the_hash)
{
    /* Past SOBOL_DIMENSIONS the Sobol sampler returns the independent
     * numbers (sampler.c: stratifying deep bounces does not pay its cost). */
    for (uint32_t index = 0; index < 64; index++) {
        sampler sobol, independent;
        sampler_start(&sobol, RT_SAMPLER_SOBOL, 42, index, 5);
        sampler_start(&independent, RT_SAMPLER_INDEPENDENT, 42, index, 5);
        for (uint32_t dim = 0; dim < 40; dim++) {
            bool same = sampler_get(&sobol, dim) == sampler_get(&independent, dim);
            cr_expect_eq(same, dim >= SOBOL_DIMENSIONS, "index %u dim %u", index, dim);
        }
    }
}

static double uniform_density(double a, double b, const void *ctx)
{
    (void)a;
    (void)b;
    (void)ctx;
    return 1.0;
}

Test(sampler, independent_values_are_uniform_in_2d)
{
    /* Across pixels and indices, pairs of dimensions fill the square evenly. */
    histogram h = histogram_make(20, 0.0, 1.0, 20, 0.0, 1.0);
    int n = 0;
    for (uint32_t pixel = 0; pixel < 400; pixel++)
        for (uint32_t index = 0; index < 100; index++, n++) {
            sampler s;
            sampler_start(&s, RT_SAMPLER_INDEPENDENT, pixel, index, 3);
            histogram_add(&h, sampler_get(&s, 6), sampler_get(&s, 7));
        }
    histogram_expect(&h, uniform_density, NULL, n);
    histogram_check(&h, "independent sampler dims (6,7)");
}
