/* bench_estimate.c — the error estimate (rt_estimate_relmse) against the
 * true relMSE (issue 13, "Validate the estimator").
 *
 *   bench_estimate SCENE.json --ref REF.pfm --size WxH --max-spp N --out DIR --name NAME
 *                  [--threads N] [--halves seeds|aov] [--seed N] [--denoised yes|no]
 *                  [--standin-lag 1|2|4]
 *
 * renders the scene at 4, 8, …, N spp and prints, per sample count, the
 * true relMSE of the image against the reference (bench_error --make-ref:
 * REF.pfm and REF.var.pfm), less the reference's own noise exactly as
 * bench_error does (E[(x−ref)²] = MSE(x) + Var(ref)), and the estimate from
 * the image's two halves alone, with the core's denominator and with the
 * stand-ins it was chosen from (error_estimate.c says why), as ratios
 * estimate / true:
 *   value    (a−b)²/4 / (m² + ε),        m = (a+b)/2, the pixel's value
 *   product  (a−b)²/4 / (max(a·b,0) + ε), unbiased for y² (independent halves)
 *   box      (a−b)²/4 / (box3(m)² + ε),   the value smoothed over 3×3 pixels
 *   ring8    (a−b)²/4 / (ring8(m)² + ε),  the 8 neighbours' mean (the core's)
 *   minhalf  (a−b)²/4 / (min(box3(a), box3(b))² + ε)
 *   core     rt_estimate_relmse (ring8); with aov halves rt_renderer_estimate_relmse
 *            with the render denoised as its stand-in, as `rt render` has it:
 *            (a−b)²/4 / (max(ring8(m), denoised)² + ε)
 * and diagnostics:
 *   oracle   (a−b)²/4 / (ref² + ε): the numerator alone (1 if it is unbiased)
 *   ring24, ring48   the 24 and 48 neighbours' means (5×5, 7×7 rings)
 *   maxmin   (a−b)²/4 / (max(ring8(m), min(a, b))² + ε)
 * The halves are two renders with seeds 1 and 2, N/2 spp each ("seeds"),
 * or, with --halves aov, one render's even and odd samples (RT_AOV_HALF_*,
 * what the core uses). --seed moves every seed by the same offset. Below 64
 * spp a point averages 64/spp renders (other seeds). --denoised yes (with
 * aov halves) also denoises each render and prints the denoised image's
 * true relMSE (per channel and of the luminance) and the estimate `rt
 * render` shows for it. --standin-lag K takes the core's stand-in from the
 * render denoised at spp/K (at least 4) instead of at spp: `rt render`
 * denoises for it only when the samples have doubled, so between two
 * refreshes its stand-in is up to 2× older. Writes DIR/estimate_NAME.csv;
 * bench/plot_estimate.gp plots it. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rt.h"
#include "bench_pfm.h"

#define REL_EPSILON 1e-2 /* as bench_error.c and error_estimate.c */
#define MIN_SPP 4

typedef struct options {
    const char *scene, *ref, *out_dir, *name;
    int width, height, max_spp, threads;
    uint32_t seed; /* the first render's seed (1); the others follow it */
    bool aov_halves, denoised;
    int standin_lag; /* the stand-in is the render denoised at spp / this */
} options;

/* The estimates of one sample count. */
typedef struct point {
    int spp;
    double truth, value, product, box, ring, median, core;
    double oracle, ring24, ring48; /* diagnostics: the reference², wider rings */
    double maxmin; /* max(ring8, min(a, b)) */
    /* --denoised: the denoised image's true relMSE (per channel, and of the
     * luminance) and its estimate as `rt render` makes it (progress.c). */
    double dn_truth, dn_truth_lum, dn_estimate, dn_shown;
} point;

static double box3(const float *m, int w, int h, int x, int y, int c)
{
    double sum = 0.0;
    int count = 0;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h)
                continue;
            sum += m[3 * ((size_t)yy * w + xx) + c];
            count++;
        }
    return sum / count;
}

/* The true relMSE of m and the stand-in estimates from a and b. */
static void measure(const image *ref, const image *var, const float *a, const float *b,
                    const float *m, point *pt)
{
    int w = ref->width, h = ref->height;
    double truth = 0, floor = 0, value = 0, product = 0, box = 0, ring = 0, median = 0;
    double oracle = 0, ring24 = 0, ring48 = 0, maxmin = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < 3; c++) {
                size_t i = 3 * ((size_t)y * w + x) + c;
                double r = ref->rgb[i], denom = r * r + REL_EPSILON, e = m[i] - r;
                truth += e * e / denom;
                floor += var->rgb[i] / denom;
                double d2 = 0.25 * (double)(a[i] - b[i]) * (a[i] - b[i]);
                double s = box3(m, w, h, x, y, c);
                double ba = box3(a, w, h, x, y, c), bb = box3(b, w, h, x, y, c);
                value += d2 / ((double)m[i] * m[i] + REL_EPSILON);
                product += d2 / (fmax((double)a[i] * b[i], 0.0) + REL_EPSILON);
                box += d2 / (s * s + REL_EPSILON);
                double g = neighbours_mean(m, w, h, x, y, c, 1);
                ring += d2 / (g * g + REL_EPSILON);
                double mm = fmax(g, fmin((double)a[i], (double)b[i]));
                maxmin += d2 / (mm * mm + REL_EPSILON);
                median += d2 / (fmin(ba, bb) * fmin(ba, bb) + REL_EPSILON);
                oracle += d2 / denom;
                double g2 = neighbours_mean(m, w, h, x, y, c, 2);
                ring24 += d2 / (g2 * g2 + REL_EPSILON);
                double g3 = neighbours_mean(m, w, h, x, y, c, 3);
                ring48 += d2 / (g3 * g3 + REL_EPSILON);
            }
    double n = 3.0 * w * h;
    pt->truth = (truth - floor) / n;
    pt->value = value / n;
    pt->product = product / n;
    pt->box = box / n;
    pt->ring = ring / n;
    pt->median = median / n;
    pt->oracle = oracle / n;
    pt->ring24 = ring24 / n;
    pt->ring48 = ring48 / n;
    pt->maxmin = maxmin / n;
}

static void print_point(const point *pt, bool denoised)
{
    printf("  %6d %11.4e %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f | %7.3f %7.3f %7.3f", pt->spp,
           pt->truth, pt->value / pt->truth, pt->product / pt->truth, pt->box / pt->truth,
           pt->ring / pt->truth, pt->median / pt->truth, pt->core / pt->truth,
           pt->oracle / pt->truth, pt->ring24 / pt->truth, pt->ring48 / pt->truth);
    printf(" %7.3f", pt->maxmin / pt->truth);
    if (denoised)
        printf(" | %11.4e %11.4e %11.4e %11.4e %7.3f", pt->dn_truth, pt->dn_truth_lum,
               pt->dn_estimate, pt->dn_shown, pt->dn_shown / pt->dn_truth);
    putchar('\n');
    fflush(stdout);
}

/* Adds `w` times b's fields to a's. */
static void point_add(point *a, const point *b, double w)
{
    a->truth += w * b->truth;
    a->value += w * b->value;
    a->product += w * b->product;
    a->box += w * b->box;
    a->ring += w * b->ring;
    a->median += w * b->median;
    a->core += w * b->core;
    a->oracle += w * b->oracle;
    a->ring24 += w * b->ring24;
    a->ring48 += w * b->ring48;
    a->maxmin += w * b->maxmin;
    a->dn_truth += w * b->dn_truth;
    a->dn_truth_lum += w * b->dn_truth_lum;
    a->dn_estimate += w * b->dn_estimate;
    a->dn_shown += w * b->dn_shown;
}

static rt_renderer *make_renderer(rt_scene *scene, uint32_t seed, int spp, const options *o,
                                  unsigned aovs)
{
    scene->integrator.seed = o->seed - 1u + seed;
    scene->integrator.spp = spp;
    rt_renderer *r = NULL;
    rt_error err;
    if (rt_renderer_create(scene, o->threads, &r, &err) != RT_OK ||
        (aovs && rt_renderer_set_aovs(r, aovs, &err) != RT_OK)) {
        fprintf(stderr, "bench_estimate: %s\n", err.message);
        rt_renderer_free(r);
        return NULL;
    }
    return r;
}

/* Measures a pair of renders (the halves) as they are now. */
static void measure_pair(rt_renderer *const r[2], const options *o, const image *ref,
                         const image *var, float *a, float *b, float *m, point *pt)
{
    size_t n = (size_t)o->width * o->height * 3;
    rt_renderer_copy_radiance(r[0], a);
    rt_renderer_copy_radiance(r[1], b);
    for (size_t i = 0; i < n; i++)
        m[i] = 0.5f * (a[i] + b[i]);
    measure(ref, var, a, b, m, pt);
    pt->core = rt_estimate_relmse(a, b, NULL, o->width, o->height, NULL);
}

/* Two renders with seeds 1 and 2 are the halves, each at spp/2, rendered
 * progressively; below AVERAGE_SPP a point is the mean over AVERAGE_SPP/spp
 * pairs (seeds 3 and 4, …): one render's relMSE at 4 spp is itself a noisy
 * number (fireflies), and the estimator's bias is what is measured. */
#define AVERAGE_SPP 64
static bool run_seed_halves(rt_scene *scene, const options *o, const image *ref,
                            const image *var, point *pts, int *count)
{
    size_t n = (size_t)o->width * o->height * 3;
    float *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *m = malloc(n * sizeof *m);
    rt_renderer *r[2] = {make_renderer(scene, 1, o->max_spp / 2, o, 0),
                         make_renderer(scene, 2, o->max_spp / 2, o, 0)};
    bool ok = a && b && m && r[0] && r[1];
    int done = 0;
    for (int spp = MIN_SPP; ok && spp <= o->max_spp; spp *= 2) {
        int half = spp / 2;
        ok = rt_renderer_render(r[0], half - done) == RT_OK &&
             rt_renderer_render(r[1], half - done) == RT_OK;
        done = half;
        if (!ok)
            break;
        point one, *pt = &pts[(*count)++];
        measure_pair(r, o, ref, var, a, b, m, &one);
        int pairs = spp < AVERAGE_SPP ? AVERAGE_SPP / spp : 1;
        *pt = (point){.spp = spp};
        point_add(pt, &one, 1.0 / pairs);
        for (int g = 1; ok && g < pairs; g++) {
            rt_renderer *extra[2] = {make_renderer(scene, 1 + 2 * (uint32_t)g, half, o, 0),
                                     make_renderer(scene, 2 + 2 * (uint32_t)g, half, o, 0)};
            ok = extra[0] && extra[1] && rt_renderer_render(extra[0], half) == RT_OK &&
                 rt_renderer_render(extra[1], half) == RT_OK;
            if (ok) {
                measure_pair(extra, o, ref, var, a, b, m, &one);
                point_add(pt, &one, 1.0 / pairs);
            }
            rt_renderer_free(extra[0]);
            rt_renderer_free(extra[1]);
        }
        print_point(pt, false);
    }
    rt_renderer_free(r[0]);
    rt_renderer_free(r[1]);
    free(a);
    free(b);
    free(m);
    return ok;
}

static double luminance(const float *rgb)
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

/* The render denoised (rt_renderer_denoise) against the reference: its
 * true relMSE per channel, less the reference's noise as for the raw image;
 * of the luminance (the reference's luminance variance taken at its upper
 * bound, channels fully correlated); and the estimate `rt render` shows
 * (src/cli/progress.c estimate_denoise: rt_denoised_relmse, the
 * denoiser's estimated squared error of each channel over the 8
 * neighbours' denoised value² + ε; it is not negative, but the raw
 * estimate stands in if it ever is, as progress.c does). */
static bool measure_denoised(rt_renderer *r, const image *ref, const image *var,
                             const float *standin, float *out, float *error, point *pt)
{
    rt_denoise_options d = {.threads = 0, .error = error};
    rt_error err;
    if (rt_renderer_denoise(r, &d, out, &err) != RT_OK) {
        fprintf(stderr, "bench_estimate: %s\n", err.message);
        return false;
    }
    size_t pixels = (size_t)ref->width * ref->height;
    double truth = 0, floor = 0, lum = 0, lum_floor = 0;
    for (size_t p = 0; p < pixels; p++) {
        double sd = 0.0;
        for (int c = 0; c < 3; c++) {
            size_t i = 3 * p + c;
            double y = ref->rgb[i], denom = y * y + REL_EPSILON, e = out[i] - y;
            truth += e * e / denom;
            floor += var->rgb[i] / denom;
            static const double weight[3] = {0.2126, 0.7152, 0.0722};
            sd += weight[c] * sqrt(var->rgb[i]);
        }
        double ly = luminance(&ref->rgb[3 * p]), le = luminance(&out[3 * p]) - ly;
        lum += le * le / (ly * ly + REL_EPSILON);
        lum_floor += sd * sd / (ly * ly + REL_EPSILON);
    }
    pt->dn_truth = (truth - floor) / (3.0 * pixels);
    pt->dn_truth_lum = (lum - lum_floor) / pixels;
    /* Over the stand-in's values, as `rt render` divides (progress.c: its
     * denoise for the estimates returns the energy within a box). */
    pt->dn_estimate = rt_denoised_relmse(standin, error, ref->width, ref->height);
    pt->dn_shown = pt->dn_estimate >= 0.0 ? pt->dn_estimate : pt->core;
    return true;
}

/* Measures one render with halves as it is now (and denoised, with
 * --denoised: out and error are its buffers). */
/* The render denoised: the core's stand-in for y, as `rt render` makes it
 * (src/cli/progress.c). */
static bool denoise_standin(const rt_renderer *r, float *standin)
{
    rt_error err;
    int width, height;
    rt_renderer_size(r, &width, &height);
    float *scratch = malloc(3 * (size_t)width * (size_t)height * sizeof *scratch);
    rt_denoise_options o = {.standin = standin};
    bool ok = scratch && rt_renderer_denoise(r, &o, scratch, &err) == RT_OK;
    if (!ok)
        fprintf(stderr, "bench_estimate: %s\n", scratch ? err.message : "out of memory");
    free(scratch);
    return ok;
}

/* Measures one render with halves as it is now, the core's estimate with
 * `standin` (the render denoised now or earlier), and denoised, with
 * --denoised: out and error are its buffers. */
static bool measure_render(rt_renderer *r, const options *o, const image *ref, const image *var,
                           const float *standin, float *a, float *b, float *m, point *pt)
{
    if (!rt_renderer_copy_aov(r, RT_AOV_HALF_EVEN, a) ||
        !rt_renderer_copy_aov(r, RT_AOV_HALF_ODD, b))
        return false;
    rt_renderer_copy_radiance(r, m);
    measure(ref, var, a, b, m, pt);
    pt->core = rt_renderer_estimate_relmse(r, standin);
    if (!o->denoised)
        return true;
    /* a and b are free again: the denoised image and its error. */
    return measure_denoised(r, ref, var, standin, a, b, pt);
}

/* The sample count whose denoised image stands in at `spp` with
 * --standin-lag: spp/lag, but never below MIN_SPP (nor above spp). */
static int standin_spp(const options *o, int spp)
{
    int s = spp / o->standin_lag;
    return s < MIN_SPP ? (spp < MIN_SPP ? spp : MIN_SPP) : s;
}

/* A fresh render of `seed` at spp samples, its stand-in denoised at
 * standin_spp on the way; measured into *pt. */
static bool measure_fresh(rt_scene *scene, uint32_t seed, int spp, const options *o,
                          const image *ref, const image *var, float *standin, float *a, float *b,
                          float *m, point *pt)
{
    rt_renderer *r = make_renderer(scene, seed, spp, o, RT_DENOISE_AOVS);
    int first = standin_spp(o, spp);
    bool ok = r && rt_renderer_render(r, first) == RT_OK && denoise_standin(r, standin) &&
              (spp == first || rt_renderer_render(r, spp - first) == RT_OK) &&
              measure_render(r, o, ref, var, standin, a, b, m, pt);
    rt_renderer_free(r);
    return ok;
}

/* One render (seed 1), progressive; its even and odd samples are the
 * halves, and its denoised image at standin_spp (each point's, kept) the
 * stand-in. Below AVERAGE_SPP a point is averaged over fresh renders with
 * seeds 2, 3, … as in run_seed_halves. */
#define MAX_POINTS 32
static bool run_aov_halves(rt_scene *scene, const options *o, const image *ref,
                           const image *var, point *pts, int *count)
{
    size_t n = (size_t)o->width * o->height * 3;
    float *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *m = malloc(n * sizeof *m);
    float *saved[MAX_POINTS] = {0}; /* the main render denoised at each point */
    int saved_spp[MAX_POINTS] = {0}, saved_count = 0;
    rt_renderer *r = make_renderer(scene, 1, o->max_spp, o, RT_DENOISE_AOVS);
    bool ok = a && b && m && r;
    int done = 0;
    for (int spp = MIN_SPP; ok && spp <= o->max_spp && saved_count < MAX_POINTS; spp *= 2) {
        ok = rt_renderer_render(r, spp - done) == RT_OK;
        done = spp;
        float *now = malloc(n * sizeof *now);
        ok = ok && now && denoise_standin(r, now);
        saved[saved_count] = now;
        saved_spp[saved_count++] = spp;
        const float *standin = now;
        for (int k = 0; k < saved_count; k++)
            if (saved_spp[k] == standin_spp(o, spp))
                standin = saved[k];
        point one, *pt = &pts[*count];
        ok = ok && measure_render(r, o, ref, var, standin, a, b, m, &one);
        if (!ok)
            break;
        (*count)++;
        int renders = spp < AVERAGE_SPP ? AVERAGE_SPP / spp : 1;
        *pt = (point){.spp = spp};
        point_add(pt, &one, 1.0 / renders);
        float *fresh = malloc(n * sizeof *fresh);
        ok = fresh != NULL;
        for (int g = 1; ok && g < renders; g++) {
            ok = measure_fresh(scene, 1 + (uint32_t)g, spp, o, ref, var, fresh, a, b, m, &one);
            if (ok)
                point_add(pt, &one, 1.0 / renders);
        }
        free(fresh);
        print_point(pt, o->denoised);
    }
    rt_renderer_free(r);
    for (int k = 0; k < saved_count; k++)
        free(saved[k]);
    free(a);
    free(b);
    free(m);
    return ok;
}

static bool write_csv(const options *o, const point *pts, int count)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/estimate_%s.csv", o->out_dir, o->name);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "bench_estimate: %s: %s\n", path, strerror(errno));
        return false;
    }
    fprintf(f, "spp,true_relmse,est_value,est_product,est_box,est_ring8,est_minhalf,est_core,"
               "ratio_core,est_oracle,est_ring24,est_ring48,est_maxmin%s\n",
            o->denoised ? ",denoised_true,denoised_true_lum,denoised_est,denoised_shown" : "");
    for (int i = 0; i < count; i++) {
        const point *p = &pts[i];
        fprintf(f, "%d,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.4f,%.6e,%.6e,%.6e,%.6e", p->spp,
                p->truth, p->value, p->product, p->box, p->ring, p->median, p->core,
                p->core / p->truth, p->oracle, p->ring24, p->ring48, p->maxmin);
        if (o->denoised)
            fprintf(f, ",%.6e,%.6e,%.6e,%.6e", p->dn_truth, p->dn_truth_lum, p->dn_estimate,
                    p->dn_shown);
        fputc('\n', f);
    }
    return fclose(f) == 0;
}

static void report_worst(const point *pts, int count)
{
    static const char *const names[] = {"value", "product", "box", "ring8", "minhalf", "core"};
    for (int k = 0; k < 6; k++) {
        double lo = INFINITY, hi = 0.0;
        for (int i = 0; i < count; i++) {
            const double est[6] = {pts[i].value, pts[i].product, pts[i].box,
                                   pts[i].ring,  pts[i].median,  pts[i].core};
            double ratio = est[k] / pts[i].truth;
            lo = fmin(lo, ratio);
            hi = fmax(hi, ratio);
        }
        printf("  %-8s estimate/true from %.3f to %.3f\n", names[k], lo, hi);
    }
}

static bool parse_options(int argc, char **argv, options *o)
{
    *o = (options){.max_spp = 1024, .seed = 1, .standin_lag = 1};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (a[0] != '-') {
            o->scene = a;
            continue;
        }
        if (!v)
            return false;
        i++;
        if (strcmp(a, "--ref") == 0)
            o->ref = v;
        else if (strcmp(a, "--out") == 0)
            o->out_dir = v;
        else if (strcmp(a, "--name") == 0)
            o->name = v;
        else if (strcmp(a, "--size") == 0) {
            if (sscanf(v, "%dx%d", &o->width, &o->height) != 2 || o->width < 1 ||
                o->height < 1 || o->width > RT_MAX_IMAGE_SIDE || o->height > RT_MAX_IMAGE_SIDE)
                return false;
        } else if (strcmp(a, "--max-spp") == 0)
            o->max_spp = atoi(v);
        else if (strcmp(a, "--threads") == 0)
            o->threads = atoi(v);
        else if (strcmp(a, "--denoised") == 0 && (strcmp(v, "yes") == 0 || strcmp(v, "no") == 0))
            o->denoised = strcmp(v, "yes") == 0;
        else if (strcmp(a, "--standin-lag") == 0 && (strcmp(v, "1") == 0 || strcmp(v, "2") == 0 ||
                                                      strcmp(v, "4") == 0))
            o->standin_lag = atoi(v);
        else if (strcmp(a, "--seed") == 0)
            o->seed = (uint32_t)strtoul(v, NULL, 10);
        else if (strcmp(a, "--halves") == 0 && (strcmp(v, "seeds") == 0 || strcmp(v, "aov") == 0))
            o->aov_halves = strcmp(v, "aov") == 0;
        else
            return false;
    }
    return o->scene && o->ref && o->out_dir && o->name && o->width > 0 &&
           o->max_spp >= MIN_SPP && o->max_spp <= RT_MAX_SPP && o->threads >= 0 &&
           (!o->denoised || o->aov_halves);
}

int main(int argc, char **argv)
{
    options o;
    if (!parse_options(argc, argv, &o)) {
        fputs("usage: bench_estimate SCENE.json --ref REF.pfm --size WxH --max-spp N --out DIR\n"
              "                      --name NAME [--threads N] [--halves seeds|aov]\n"
              "                      [--seed N] [--denoised yes|no (with --halves aov)]\n"
              "                      [--standin-lag 1|2|4 (with --halves aov)]\n",
              stderr);
        return 2;
    }
    image ref, var;
    if (!reference_read("bench_estimate", o.ref, o.width, o.height, &ref, &var))
        return 1;
    rt_scene scene;
    rt_error err;
    if (rt_scene_load_file(&scene, o.scene, &err) != RT_OK) {
        fprintf(stderr, "bench_estimate: %s\n", err.message);
        return 2;
    }
    scene.width = o.width;
    scene.height = o.height;
    point pts[32];
    int count = 0;
    printf("%s (%s), %d×%d, halves from %s; estimate/true per denominator:\n"
           "  %6s %11s %7s %7s %7s %7s %7s %7s | %7s %7s %7s %7s\n",
           o.name, o.scene, o.width, o.height, o.aov_halves ? "even/odd samples" : "seeds",
           "spp", "true", "value", "product", "box", "ring8", "minhalf", "core", "oracle",
           "ring24", "ring48", "maxmin");
    if (o.denoised)
        printf("  (then, denoised: true relMSE, true of the luminance, estimate, shown, shown/true)\n");
    bool ok = o.aov_halves ? run_aov_halves(&scene, &o, &ref, &var, pts, &count)
                           : run_seed_halves(&scene, &o, &ref, &var, pts, &count);
    if (ok) {
        report_worst(pts, count);
        ok = write_csv(&o, pts, count);
    }
    rt_scene_free(&scene);
    free(ref.rgb);
    free(var.rgb);
    return ok ? 0 : 1;
}
