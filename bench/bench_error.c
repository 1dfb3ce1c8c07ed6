/* bench_error.c — image error against run time for a stochastic scene.
 *
 *   bench_error SCENE.json --make-ref REF.pfm --size WxH --spp N
 *       renders the converged reference (two halves with their own seeds,
 *       averaged) and prints its own estimated relMSE;
 *   bench_error SCENE.json --ref REF.pfm --size WxH --max-spp N --out DIR --name NAME
 *               [--variants independent,bsdf,adaptive,power,distance,denoised] [--nee-target X]
 *       renders the estimator variants at doubling sample counts and writes
 *       DIR/NAME_<variant>.csv and DIR/NAME_ratios.txt.
 *
 * "denoised" is the "full" render with the denoiser's feature buffers
 * (RT_DENOISE_AOVS) and each of the two renders of a point denoised
 * (rt_renderer_denoise); its time is the render's plus the denoise's CPU
 * time, and it runs to the same sample count as "full" (and no further), so
 * that the two compare at equal samples (4, 16, 64, 256 spp) and at equal
 * time.
 *
 * Every variant is rendered twice, with seeds 1 and 2 (independent Owen
 * scrambles or independent streams); below 16 spp the error of a point is
 * averaged over 16/spp such pairs (seeds 3 and 4, …), its time is the first
 * pair's. The measured error is the mean of the
 * two renders' errors against the reference, less the reference's own
 * variance (E[(x−ref)²] = MSE(x) + Var(ref) for an independent reference,
 * whose per-pixel variance REF.var.pfm holds). The estimated error comes from
 * the two renders alone: for independent unbiased renders A and B of a pixel,
 * E[(A−B)²]/2 is the variance of either; it is divided by ref² + 1e-2 like the
 * measured relMSE so that the two compare (dividing by the noisy estimate
 * itself would hide fireflies). It misses bias, which the measured error
 * shows. Time is process CPU time spent in rt_renderer_render (core-seconds),
 * which other jobs on a shared machine do not inflate; wall time is in the
 * CSV too. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "core/rt.h"
#include "bench_pfm.h"

#define REL_EPSILON 1e-2  /* relMSE denominator: ref² + this */
#define MAX_POINTS 64
#define RATIO_SAMPLES 9   /* log-spaced times at which curves are compared */
#define ADAPTIVE_MIN_SPP 16
#define ADAPTIVE_PASS 16
/* Below this many samples per pixel a point's error is averaged over
 * SEED_SAMPLES / spp pairs of renders: at 1–4 spp two renders leave ±40 %
 * of noise in the measured relMSE itself (fireflies). */
#define SEED_SAMPLES 16


/* The reference and its own noise: per pixel and channel, the variance of
 * the reference value, and the means that it adds to MSE and relMSE. */
typedef struct reference {
    image mean, variance;
    double mse_floor, relmse_floor;
} reference;

typedef struct variant {
    const char *name, *label;
    rt_sampler_type sampler;
    bool light_sampling;
    bool adaptive;
    bool by_power; /* NEE picks lights by power whatever the scene says */
    bool distance_only; /* media: no equiangular samples (README "Media") */
    bool denoise;  /* the renders are denoised before they are measured */
} variant;

/* "power" runs only on scenes whose light_selection is "tree": the light
 * BVH against power-only selection (issue 12). */
static const variant VARIANTS[] = {
    {"full", "Sobol, NEE+MIS", RT_SAMPLER_SOBOL, true, false, false, false, false},
    {"independent", "independent, NEE+MIS", RT_SAMPLER_INDEPENDENT, true, false, false, false, false},
    {"bsdf", "Sobol, BSDF only", RT_SAMPLER_SOBOL, false, false, false, false, false},
    {"adaptive", "Sobol, NEE+MIS, adaptive", RT_SAMPLER_SOBOL, true, true, false, false, false},
    {"power", "Sobol, NEE+MIS, lights by power", RT_SAMPLER_SOBOL, true, false, true, false, false},
    /* Only on scenes with media: distance sampling alone against
     * equiangular + distance MIS (issue 14). */
    {"distance", "Sobol, NEE+MIS, media by distance sampling alone", RT_SAMPLER_SOBOL, true, false, false, true, false},
    {"denoised", "Sobol, NEE+MIS, denoised", RT_SAMPLER_SOBOL, true, false, false, false, true},
};
#define EQUIANGULAR_TARGET 5.0
#define DISTANCE_VARIANT 5
#define DENOISED_VARIANT 6
/* Light BVH against power-only selection on lights.json (issue 12). */
#define TREE_TARGET 3.0
#define VARIANT_COUNT (int)(sizeof VARIANTS / sizeof VARIANTS[0])

typedef struct point {
    int spp;              /* samples per pixel asked (the cap, for adaptive) */
    double mean_spp;      /* samples actually taken per pixel */
    double target_error;  /* adaptive threshold, 0 for uniform */
    double cpu_s, wall_s; /* per render (mean of the two seeds) */
    double rmse, relmse;         /* against the reference, less its own noise */
    double relmse_raw;           /* against the reference as it is */
    double est_rmse, est_relmse; /* from the two seeds alone */
    /* The image's mean luminance against the reference's, relative, mean of
     * the two seeds, and its standard error (the renders' variance from
     * the two seeds, plus the reference's): adaptive sampling's bias. */
    double bias, bias_se;
} point;

typedef struct curve {
    const variant *v;
    point p[MAX_POINTS];
    int n;
} curve;

/* Two renders of one scene that differ only in their seed. */
typedef struct pair {
    rt_scene scene[2]; /* [1] is a shallow copy of [0]: never freed */
    rt_renderer *r[2];
    double cpu_s[2];
    float *denoised[2];     /* the denoised renders (denoise variant), else NULL */
    double denoise_cpu_s;   /* the last denoise's CPU time, mean of the two */
} pair;

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ------------------------------------------------------------ renders */

static bool pair_create(pair *pr, const rt_scene *base, const variant *v, int spp, double target,
                        int threads, uint32_t seed0)
{
    memset(pr, 0, sizeof *pr);
    for (int k = 0; k < 2; k++) {
        pr->scene[k] = *base;
        rt_integrator *in = &pr->scene[k].integrator;
        in->sampler = v->sampler;
        in->light_sampling = v->light_sampling;
        if (v->by_power)
            in->light_selection = RT_LIGHT_SELECT_POWER;
        if (v->distance_only)
            in->equiangular = false;
        in->spp = spp;
        in->target_error = target;
        in->min_spp = ADAPTIVE_MIN_SPP;
        in->seed = seed0 + (uint32_t)k;
        rt_error err;
        if (rt_renderer_create(&pr->scene[k], threads, &pr->r[k], &err) != RT_OK) {
            fprintf(stderr, "bench_error: %s\n", err.message);
            return false;
        }
        if (v->denoise) {
            size_t n = 3 * (size_t)base->width * (size_t)base->height;
            pr->denoised[k] = malloc(n * sizeof(float));
            if (!pr->denoised[k] ||
                rt_renderer_set_aovs(pr->r[k], RT_DENOISE_AOVS, &err) != RT_OK) {
                fprintf(stderr, "bench_error: %s\n", pr->denoised[k] ? err.message : "out of memory");
                return false;
            }
        }
    }
    return true;
}

/* Denoises both renders of a denoised pair (a no-op for the others). */
static bool pair_denoise(pair *pr, int threads)
{
    if (!pr->denoised[0])
        return true;
    double t0 = cpu_seconds();
    for (int k = 0; k < 2; k++) {
        rt_denoise_options o = {threads, NULL, NULL, NULL, NULL};
        rt_error err;
        if (rt_renderer_denoise(pr->r[k], &o, pr->denoised[k], &err) != RT_OK) {
            fprintf(stderr, "bench_error: %s\n", err.message);
            return false;
        }
    }
    pr->denoise_cpu_s = 0.5 * (cpu_seconds() - t0);
    return true;
}

static void pair_free(pair *pr)
{
    rt_renderer_free(pr->r[0]);
    rt_renderer_free(pr->r[1]);
    free(pr->denoised[0]);
    free(pr->denoised[1]);
}

static bool pair_render(pair *pr, int count)
{
    for (int k = 0; k < 2; k++) {
        double t0 = cpu_seconds();
        rt_status status = rt_renderer_render(pr->r[k], count);
        pr->cpu_s[k] += cpu_seconds() - t0;
        if (status != RT_OK)
            return false;
    }
    return true;
}

static double pixel_value(const pair *pr, int k, size_t p, int c)
{
    if (pr->denoised[k])
        return pr->denoised[k][3 * p + (size_t)c];
    const rt_renderer *r = pr->r[k];
    uint32_t n = rt_renderer_counts(r)[p];
    return n ? rt_renderer_sums(r)[3 * p + c] / n : 0.0;
}

/* Errors of the pair against the reference and against each other. Returns
 * false if a pixel is not finite (which the tests forbid for shipped scenes). */
static bool pair_measure(const pair *pr, const reference *rf, point *pt)
{
    const image *ref = &rf->mean;
    size_t n = (size_t)ref->width * ref->height;
    double se[2] = {0, 0}, rel[2] = {0, 0}, est_se = 0, est_rel = 0;
    double lum_sum = 0, lum_ref = 0, lum_variance = 0;
    static const double weight[3] = {0.2126, 0.7152, 0.0722};
    for (size_t p = 0; p < n; p++) {
        double la = 0, lb = 0, lr = 0, sd = 0;
        for (int c = 0; c < 3; c++) {
            la += weight[c] * pixel_value(pr, 0, p, c);
            lb += weight[c] * pixel_value(pr, 1, p, c);
            lr += weight[c] * ref->rgb[3 * p + c];
            sd += weight[c] * sqrt(rf->variance.rgb[3 * p + c]);
        }
        lum_sum += 0.5 * (la + lb);
        lum_ref += lr;
        /* Var of the seeds' mean, (A−B)²/4, plus the reference's. */
        lum_variance += 0.25 * (la - lb) * (la - lb) + sd * sd; /* channels at worst correlated */
        for (int c = 0; c < 3; c++) {
            double a = pixel_value(pr, 0, p, c), b = pixel_value(pr, 1, p, c);
            if (!isfinite(a) || !isfinite(b))
                return false;
            double y = ref->rgb[3 * p + c], denom = y * y + REL_EPSILON;
            se[0] += (a - y) * (a - y);
            se[1] += (b - y) * (b - y);
            rel[0] += (a - y) * (a - y) / denom;
            rel[1] += (b - y) * (b - y) / denom;
            double variance = 0.5 * (a - b) * (a - b);
            est_se += variance;
            est_rel += variance / denom;
        }
    }
    pt->bias = lum_ref > 0.0 ? (lum_sum - lum_ref) / lum_ref : 0.0;
    pt->bias_se = lum_ref > 0.0 ? sqrt(lum_variance) / lum_ref : 0.0;
    double count = 3.0 * (double)n;
    rt_render_stats st[2];
    rt_renderer_stats_get(pr->r[0], &st[0]);
    rt_renderer_stats_get(pr->r[1], &st[1]);
    pt->mean_spp = 0.5 * (double)(st[0].samples_total + st[1].samples_total) / (double)n;
    pt->wall_s = 0.5 * (st[0].seconds + st[1].seconds);
    pt->cpu_s = 0.5 * (pr->cpu_s[0] + pr->cpu_s[1]) + pr->denoise_cpu_s;
    /* Past the reference's noise floor the corrected error means nothing:
     * keep it positive for the log axes, and keep max_spp far below the
     * reference's sample count. */
    pt->relmse_raw = 0.5 * (rel[0] + rel[1]) / count;
    pt->relmse = fmax(pt->relmse_raw - rf->relmse_floor, 1e-3 * pt->relmse_raw);
    pt->rmse = sqrt(fmax(0.5 * (se[0] + se[1]) / count - rf->mse_floor, 0.0));
    pt->est_rmse = sqrt(est_se / count);
    pt->est_relmse = est_rel / count;
    return true;
}

/* Averages the errors of more seed pairs into pt (its time stays the
 * progressive pair's): pairs 2…, seeds 3 and 4, 5 and 6, … */
static bool add_seed_pairs(const rt_scene *base, const variant *v, const reference *ref,
                           int threads, int spp, point *pt)
{
    int pairs = SEED_SAMPLES / spp;
    double relmse_raw = pt->relmse_raw, mse = pt->rmse * pt->rmse, est_relmse = pt->est_relmse,
           est_mse = pt->est_rmse * pt->est_rmse;
    for (int g = 1; g < pairs; g++) {
        pair pr;
        point extra;
        bool ok = pair_create(&pr, base, v, spp, 0.0, threads, 1 + 2 * (uint32_t)g) &&
                  pair_render(&pr, spp) && pair_denoise(&pr, threads) &&
                  pair_measure(&pr, ref, &extra);
        pair_free(&pr);
        if (!ok)
            return false;
        relmse_raw += extra.relmse_raw;
        mse += extra.rmse * extra.rmse;
        est_relmse += extra.est_relmse;
        est_mse += extra.est_rmse * extra.est_rmse;
    }
    if (pairs > 1) {
        pt->relmse_raw = relmse_raw / pairs;
        pt->relmse = fmax(pt->relmse_raw - ref->relmse_floor, 1e-3 * pt->relmse_raw);
        pt->rmse = sqrt(mse / pairs);
        pt->est_relmse = est_relmse / pairs;
        pt->est_rmse = sqrt(est_mse / pairs);
    }
    return true;
}

static void print_point(const curve *cv, const point *pt)
{
    printf("  %-12s %6d %8.1f %7.4f %9.3f %9.3f %11.4e %11.4e %11.4e %11.4e %+8.3f%% ±%.3f%%\n",
           cv->v->name, pt->spp, pt->mean_spp, pt->target_error, pt->cpu_s, pt->wall_s, pt->rmse,
           pt->relmse, pt->est_rmse, pt->est_relmse, 100 * pt->bias, 100 * pt->bias_se);
    fflush(stdout);
}

/* Uniform sampling at 1, 2, 4, … spp, continued progressively: until
 * max_spp, or (budget > 0) until the CPU time reaches the budget. */
/* The uniform variants, rendered point by point in turn (1 spp of each,
 * then 2, …) so that a change in the shared host's load between the first
 * and the last variant does not tilt their comparison. The first curve
 * stops at max_spp; the others go on doubling until they have spent as
 * much CPU time as it did. */
static bool run_uniform(curve *const *cvs, int count, const rt_scene *base, const reference *ref,
                        int max_spp, int threads)
{
    pair pairs[VARIANT_COUNT];
    bool active[VARIANT_COUNT];
    int limit = 16 * max_spp;
    bool ok = true;
    for (int i = 0; i < count; i++) {
        active[i] = ok = ok && pair_create(&pairs[i], base, cvs[i]->v,
                                           i == 0 || cvs[i]->v->denoise ? max_spp : limit, 0.0,
                                           threads, 1);
        if (!ok)
            count = i + 1; /* free what exists */
    }
    /* A warm-up render, not timed: the run's first render otherwise pays
     * for cold caches and clocks (up to 60 % of a 1-spp point). */
    if (ok) {
        pair warm;
        ok = pair_create(&warm, base, cvs[0]->v, 4, 0.0, threads, 1) && pair_render(&warm, 4);
        pair_free(&warm);
    }
    double budget = 0.0;
    for (int spp = 1, done = 0, level = 0; ok && spp <= limit; done = spp, spp *= 2, level++) {
        bool any = false;
        /* Forward at even levels, backward at odd ones: no variant is always
         * the one that follows the others' extra seed pairs. */
        for (int step = 0; ok && step < count; step++) {
            int i = level % 2 == 0 ? step : count - 1 - step;
            curve *cv = cvs[i];
            if (!active[i])
                continue;
            ok = pair_render(&pairs[i], spp - done) && pair_denoise(&pairs[i], threads);
            point *pt = &cv->p[cv->n];
            *pt = (point){.spp = spp};
            if (ok && !(ok = pair_measure(&pairs[i], ref, pt) &&
                             add_seed_pairs(base, cv->v, ref, threads, spp, pt)))
                fprintf(stderr, "bench_error: a pixel is NaN or infinite at %d spp\n", spp);
            if (!ok)
                break;
            print_point(cv, pt);
            cv->n++;
            if (i == 0 && spp == max_spp)
                budget = pt->cpu_s;
            active[i] = cv->n < MAX_POINTS && (i == 0 || cv->v->denoise
                                                   ? spp < max_spp
                                                   : budget == 0.0 || pt->cpu_s < budget);
            any = any || active[i];
        }
        if (!any)
            break;
    }
    for (int i = 0; i < count; i++)
        pair_free(&pairs[i]);
    return ok;
}

/* Adaptive sampling: one render to completion per threshold, with a
 * per-pixel cap of 2·max_spp, until the CPU time reaches the budget. The
 * threshold starts loose (1.0) and halves while nearly every pixel stops at
 * min_spp (those points all cost what min_spp uniform samples cost), then
 * falls by √2, so that scenes of any noise level get points in range. */
static bool run_adaptive(curve *cv, const rt_scene *base, const reference *ref, int max_spp,
                         double budget, int threads)
{
    bool ok = true;
    double target = 1.0;
    while (ok && target > 1e-4 && cv->n < MAX_POINTS) {
        pair pr;
        ok = pair_create(&pr, base, cv->v, 2 * max_spp, target, threads, 1);
        while (ok && !(rt_renderer_done(pr.r[0]) && rt_renderer_done(pr.r[1])))
            ok = pair_render(&pr, ADAPTIVE_PASS);
        point *pt = &cv->p[cv->n];
        *pt = (point){.spp = 2 * max_spp, .target_error = target};
        ok = ok && pair_measure(&pr, ref, pt);
        pair_free(&pr);
        if (!ok)
            break;
        print_point(cv, pt);
        cv->n++;
        if (pt->cpu_s >= budget || pt->mean_spp >= 2.0 * max_spp - 0.5)
            break;
        target /= pt->mean_spp < 1.25 * ADAPTIVE_MIN_SPP ? 2.0 : sqrt(2.0);
    }
    return ok;
}

/* ------------------------------------------------------------ outputs */

static bool write_csv(const char *path, const curve *cv)
{
    char tmp[4200];
    int length = snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid());
    FILE *f = length > 0 && (size_t)length < sizeof tmp ? fopen(tmp, "w") : NULL;
    if (!f) {
        fprintf(stderr, "bench_error: %s: %s\n", tmp, strerror(errno));
        return false;
    }
    fprintf(f, "variant,spp,mean_spp,target_error,cpu_s,wall_s,rmse,relmse,est_rmse,est_relmse,"
               "relmse_raw,bias,bias_se\n");
    for (int i = 0; i < cv->n; i++) {
        const point *p = &cv->p[i];
        fprintf(f, "%s,%d,%.3f,%.6f,%.6f,%.6f,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e\n", cv->v->name,
                p->spp, p->mean_spp, p->target_error, p->cpu_s, p->wall_s, p->rmse, p->relmse,
                p->est_rmse, p->est_relmse, p->relmse_raw, p->bias, p->bias_se);
    }
    if (fclose(f) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "bench_error: %s: write failed\n", path);
        remove(tmp);
        return false;
    }
    return true;
}

/* The abscissa the curves are compared on. */
typedef enum axis { AXIS_TIME, AXIS_SAMPLES } axis;

static double abscissa(const point *p, axis x) { return x == AXIS_TIME ? p->cpu_s : p->mean_spp; }

/* log relMSE at log x, linear between the curve's points (sorted by x: more
 * samples take longer); the curve must cover x. */
static double interpolate_log(const curve *cv, axis ax, double x)
{
    for (int i = 1; i < cv->n; i++) {
        const point *a = &cv->p[i - 1], *b = &cv->p[i];
        double xa = abscissa(a, ax), xb = abscissa(b, ax);
        if (x <= xb) {
            double s = xb > xa ? (log(x) - log(xa)) / (log(xb) - log(xa)) : 1.0;
            return (1.0 - s) * log(a->relmse) + s * log(b->relmse);
        }
    }
    return log(cv->p[cv->n - 1].relmse);
}

typedef struct ratio {
    bool valid;
    double x0, x1;           /* common range */
    double geo_mean, lo, hi; /* baseline relMSE / better relMSE over it */
    double at_end;           /* at the largest common x */
} ratio;

static ratio compare_curves(const curve *baseline, const curve *better, axis ax)
{
    ratio q = {0};
    if (baseline->n < 2 || better->n < 2)
        return q;
    q.x0 = fmax(abscissa(&baseline->p[0], ax), abscissa(&better->p[0], ax));
    q.x1 = fmin(abscissa(&baseline->p[baseline->n - 1], ax),
                abscissa(&better->p[better->n - 1], ax));
    if (!(q.x1 > q.x0))
        return q;
    double sum = 0.0;
    q.lo = INFINITY;
    q.hi = 0.0;
    for (int i = 0; i < RATIO_SAMPLES; i++) {
        double x = exp(log(q.x0) + (log(q.x1) - log(q.x0)) * i / (RATIO_SAMPLES - 1));
        double r = exp(interpolate_log(baseline, ax, x) - interpolate_log(better, ax, x));
        sum += log(r);
        q.lo = fmin(q.lo, r);
        q.hi = fmax(q.hi, r);
        q.at_end = r;
    }
    q.geo_mean = exp(sum / RATIO_SAMPLES);
    q.valid = true;
    return q;
}

static void report_ratio(FILE *out, const char *what, const curve *baseline, const curve *better,
                         double target)
{
    ratio q = compare_curves(baseline, better, AXIS_TIME);
    if (!q.valid) {
        fprintf(out, "  %-28s %s\n", what,
                baseline->n && better->n ? "no common time range" : "not run");
        return;
    }
    fprintf(out,
            "  %-28s %7.2fx at %.3g CPU s; geometric mean %.2fx over %.3g..%.3g s (%.2f..%.2f)",
            what, q.at_end, q.x1, q.geo_mean, q.x0, q.x1, q.lo, q.hi);
    if (target > 0.0)
        fprintf(out, "; target > %gx: %s", target,
                q.lo > target ? "met" : q.hi > target ? "met only in part of the range" : "MISSED");
    ratio s = compare_curves(baseline, better, AXIS_SAMPLES);
    if (s.valid)
        fprintf(out, "; at equal samples (%.0f spp) %.2fx", s.x1, s.at_end);
    fputc('\n', out);
}

/* The denoised curve against the raw one at equal samples, its relMSE ×
 * seconds, and whether it keeps falling (a denoiser whose error plateaus is
 * biased) to below the raw error at the longest budget. */
static void report_denoised(FILE *out, const curve *raw, const curve *den)
{
    fprintf(out, "  raw / denoised relMSE at equal samples:");
    for (int i = 0; i < den->n; i++)
        for (int k = 0; k < raw->n; k++)
            if (raw->p[k].spp == den->p[i].spp &&
                (den->p[i].spp == 4 || den->p[i].spp == 16 || den->p[i].spp == 64 ||
                 den->p[i].spp == 256))
                fprintf(out, " %d spp %.2fx", den->p[i].spp, raw->p[k].relmse / den->p[i].relmse);
    fputc('\n', out);
    fprintf(out, "  relMSE × CPU seconds (raw | denoised):");
    for (int i = 0; i < den->n; i++) {
        const point *d = &den->p[i];
        for (int k = 0; k < raw->n; k++)
            if (raw->p[k].spp == d->spp)
                fprintf(out, "%s %d spp %.3g | %.3g (%.3g s)", i ? "," : "", d->spp,
                        raw->p[k].relmse * raw->p[k].cpu_s, d->relmse * d->cpu_s, d->cpu_s);
    }
    fputc('\n', out);
    bool falling = true;
    for (int i = 1; i < den->n; i++)
        falling = falling && den->p[i].relmse < den->p[i - 1].relmse;
    const point *last = &den->p[den->n - 1];
    double raw_at_end = exp(interpolate_log(raw, AXIS_TIME, last->cpu_s));
    fprintf(out, "  denoised error %s with samples; at its longest budget (%.3g s) %.3g against "
                 "raw %.3g at that time: %s\n",
            falling ? "keeps falling" : "does NOT keep falling", last->cpu_s, last->relmse,
            raw_at_end, last->relmse < raw_at_end ? "below" : "NOT below");
}

static void report_ratios(FILE *out, const char *name, const curve *cv, const reference *ref,
                          double nee_target)
{
    fprintf(out,
            "%s: equal-time relMSE ratios, worse / better (CPU seconds per render, log-log\n"
            "interpolation; the reference's own relMSE %.2e is subtracted):\n",
            name, ref->relmse_floor);
    report_ratio(out, "independent / Sobol (QMC):", &cv[1], &cv[0], 1.0);
    report_ratio(out, "BSDF-only / NEE+MIS:", &cv[2], &cv[0], nee_target);
    report_ratio(out, "uniform / adaptive:", &cv[0], &cv[3], 1.0);
    if (cv[4].n)
        report_ratio(out, "power / light tree:", &cv[4], &cv[0], TREE_TARGET);
    if (cv[DISTANCE_VARIANT].n)
        report_ratio(out, "distance / equiangular:", &cv[DISTANCE_VARIANT], &cv[0], EQUIANGULAR_TARGET);
    if (cv[DENOISED_VARIANT].n) {
        report_ratio(out, "raw / denoised:", &cv[0], &cv[DENOISED_VARIANT], 1.0);
        report_denoised(out, &cv[0], &cv[DENOISED_VARIANT]);
    }
    for (int k = 0; k < VARIANT_COUNT; k++) {
        if (!cv[k].n || k == 1 || k == 2)
            continue;
        fprintf(out, "  image mean against the reference, %s:", cv[k].v->name);
        for (int i = 0; i < cv[k].n; i++) {
            const point *p = &cv[k].p[i];
            if (k == 3)
                fprintf(out, "%s target %.3g: %+.2f%% ±%.2f%%", i ? "," : "", p->target_error,
                        100 * p->bias, 100 * p->bias_se);
            else if (i == cv[k].n - 1)
                fprintf(out, " %d spp: %+.3f%% ±%.3f%%", p->spp, 100 * p->bias, 100 * p->bias_se);
        }
        fputc('\n', out);
    }
}

/* ------------------------------------------------------------ references */

static bool reference_load(const char *path, int width, int height, reference *rf)
{
    memset(rf, 0, sizeof *rf);
    if (!reference_read("bench_error", path, width, height, &rf->mean, &rf->variance))
        return false;
    size_t n = 3 * (size_t)width * height;
    for (size_t i = 0; i < n; i++) {
        double y = rf->mean.rgb[i], v = rf->variance.rgb[i];
        rf->mse_floor += v;
        rf->relmse_floor += v / (y * y + REL_EPSILON);
    }
    rf->mse_floor /= (double)n;
    rf->relmse_floor /= (double)n;
    return true;
}

static void reference_free(reference *rf)
{
    free(rf->mean.rgb);
    free(rf->variance.rgb);
}

/* The reference: two halves with seeds 101 and 102 (never the measured
 * renders' seeds), averaged; (A−B)²/4 estimates the variance of the average.
 * The independent sampler: unbiased like the rest, and today the cheapest
 * per sample. */
static int make_reference(rt_scene *scene, const char *path, int spp, int threads)
{
    static const variant ref_variant = {"reference", "reference", RT_SAMPLER_INDEPENDENT, true,
                                        false, false, false, false};
    pair pr;
    int half = (spp + 1) / 2;
    bool ok = pair_create(&pr, scene, &ref_variant, half, 0.0, threads, 101);
    for (int done = 0, pass = 1; ok && done < half; pass = pass < 64 ? 2 * pass : pass) {
        int count = pass < half - done ? pass : half - done;
        ok = pair_render(&pr, count);
        done += count;
        fprintf(stderr, "\rreference %s: %d/%d spp, %.0f CPU s ", path, 2 * done, 2 * half,
                pr.cpu_s[0] + pr.cpu_s[1]);
    }
    fputc('\n', stderr);
    size_t n = (size_t)scene->width * scene->height;
    float *mean = malloc(n * 3 * sizeof *mean), *variance = malloc(n * 3 * sizeof *variance);
    ok = ok && mean && variance;
    double relmse = 0.0;
    for (size_t p = 0; ok && p < n; p++)
        for (int c = 0; c < 3 && ok; c++) {
            double a = pixel_value(&pr, 0, p, c), b = pixel_value(&pr, 1, p, c);
            double m = 0.5 * (a + b), v = 0.25 * (a - b) * (a - b);
            ok = isfinite(m) && isfinite(v);
            mean[3 * p + c] = (float)m;
            variance[3 * p + c] = (float)v;
            relmse += v / (m * m + REL_EPSILON);
        }
    char var_path[4096];
    variance_path(path, var_path, sizeof var_path);
    rt_error err;
    if (ok && (rt_image_write(var_path, RT_IMAGE_PFM, variance, scene->width, scene->height, 1.0f,
                              &err) != RT_OK ||
               rt_image_write(path, RT_IMAGE_PFM, mean, scene->width, scene->height, 1.0f,
                              &err) != RT_OK)) {
        fprintf(stderr, "bench_error: %s\n", err.message);
        ok = false;
    } else if (ok) {
        printf("reference %s: %d×%d, %d spp, %.1f CPU s, its own relMSE %.3e\n", path,
               scene->width, scene->height, 2 * half, pr.cpu_s[0] + pr.cpu_s[1],
               relmse / (3.0 * (double)n));
    } else {
        fprintf(stderr, "bench_error: out of memory or a non-finite pixel in the reference\n");
    }
    free(mean);
    free(variance);
    pair_free(&pr);
    return ok ? 0 : 1;
}

/* ------------------------------------------------------------ main */

typedef struct options {
    const char *scene, *ref, *make_ref, *out_dir, *name;
    const char *variants; /* comma-separated names, NULL for all */
    int width, height, spp, max_spp, threads;
    double nee_target;
} options;

/* `full` always runs: it is the baseline and sets the time budget. */
static bool variant_selected(const char *list, const char *name)
{
    if (!list)
        return true;
    size_t n = strlen(name);
    for (const char *p = list; *p;) {
        size_t k = strcspn(p, ",");
        if (k == n && strncmp(p, name, n) == 0)
            return true;
        p += k + (p[k] == ',');
    }
    return false;
}

static bool write_ratios(const options *o, const curve *curves, const reference *ref)
{
    char path[4096], tmp[4200];
    int length = snprintf(path, sizeof path, "%s/%s_ratios.txt", o->out_dir, o->name);
    length = length > 0 && (size_t)length < sizeof path
                 ? snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid())
                 : -1;
    FILE *f = length > 0 && (size_t)length < sizeof tmp ? fopen(tmp, "w") : NULL;
    if (f)
        report_ratios(f, o->name, curves, ref, o->nee_target);
    if (!f || fclose(f) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "bench_error: %s: write failed\n", path);
        remove(tmp);
        return false;
    }
    return true;
}

static int measure_variants(rt_scene *scene, const options *o)
{
    reference ref;
    if (!reference_load(o->ref, scene->width, scene->height, &ref)) {
        reference_free(&ref);
        return 1;
    }
    static curve curves[VARIANT_COUNT];
    printf("%s (%s), %d×%d, two seeds per point (errors over 2·16/spp below 16 spp); reference relMSE %.2e:\n", o->name, o->scene,
           scene->width, scene->height, ref.relmse_floor);
    printf("  %-12s %6s %8s %7s %9s %9s %11s %11s %11s %11s %s\n", "variant", "spp", "mean spp",
           "target", "CPU s", "wall s", "RMSE", "relMSE", "est RMSE", "est relMSE",
           "image mean vs reference");
    curve *uniform[VARIANT_COUNT];
    int uniform_count = 0;
    for (int i = 0; i < VARIANT_COUNT; i++) {
        curves[i].v = &VARIANTS[i];
        curves[i].n = 0;
        if (VARIANTS[i].by_power && scene->integrator.light_selection != RT_LIGHT_SELECT_TREE)
            continue;
        if (VARIANTS[i].distance_only && scene->medium_count == 0)
            continue;
        if (!VARIANTS[i].adaptive && (i == 0 || variant_selected(o->variants, VARIANTS[i].name)))
            uniform[uniform_count++] = &curves[i];
    }
    bool ok = run_uniform(uniform, uniform_count, scene, &ref, o->max_spp, o->threads);
    double budget = ok ? curves[0].p[curves[0].n - 1].cpu_s : 0.0; /* the others' time range */
    for (int i = 0; ok && i < VARIANT_COUNT; i++) {
        curve *cv = &curves[i];
        if (i > 0 && !variant_selected(o->variants, cv->v->name))
            continue;
        if (cv->v->by_power && scene->integrator.light_selection != RT_LIGHT_SELECT_TREE)
            continue;
        if (cv->v->distance_only && scene->medium_count == 0)
            continue;
        if (cv->v->adaptive)
            ok = run_adaptive(cv, scene, &ref, o->max_spp, budget, o->threads);
        char path[4096];
        snprintf(path, sizeof path, "%s/%s_%s.csv", o->out_dir, o->name, cv->v->name);
        ok = ok && write_csv(path, cv);
    }
    if (ok) {
        report_ratios(stdout, o->name, curves, &ref, o->nee_target);
        ok = write_ratios(o, curves, &ref);
    }
    reference_free(&ref);
    return ok ? 0 : 1;
}

static bool parse_positive(const char *text, int hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < 1 || v > hi)
        return false;
    *out = (int)v;
    return true;
}

static int usage(void)
{
    fputs("usage: bench_error SCENE.json --make-ref REF.pfm --size WxH --spp N [--threads N]\n"
          "       bench_error SCENE.json --ref REF.pfm --size WxH --max-spp N --out DIR\n"
          "                   --name NAME [--nee-target X] [--threads N]\n"
          "                   [--variants independent,bsdf,adaptive,power,denoised]  (full always runs; power\n"
          "                   only where the scene's light_selection is tree)\n",
          stderr);
    return 2;
}

static bool parse_options(int argc, char **argv, options *o)
{
    *o = (options){.spp = 4096, .max_spp = 64};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        bool ok = true;
        if (a[0] != '-') {
            if (o->scene)
                return false;
            o->scene = a;
            continue;
        }
        if (!v)
            return false;
        i++;
        if (strcmp(a, "--ref") == 0)
            o->ref = v;
        else if (strcmp(a, "--make-ref") == 0)
            o->make_ref = v;
        else if (strcmp(a, "--out") == 0)
            o->out_dir = v;
        else if (strcmp(a, "--name") == 0)
            o->name = v;
        else if (strcmp(a, "--variants") == 0)
            o->variants = v;
        else if (strcmp(a, "--size") == 0)
            ok = sscanf(v, "%dx%d", &o->width, &o->height) == 2 && o->width > 0 &&
                 o->height > 0 && o->width <= RT_MAX_IMAGE_SIDE && o->height <= RT_MAX_IMAGE_SIDE;
        else if (strcmp(a, "--spp") == 0)
            ok = parse_positive(v, RT_MAX_SPP, &o->spp);
        else if (strcmp(a, "--max-spp") == 0)
            ok = parse_positive(v, RT_MAX_SPP / 16, &o->max_spp);
        else if (strcmp(a, "--threads") == 0)
            ok = parse_positive(v, RT_MAX_THREADS, &o->threads);
        else if (strcmp(a, "--nee-target") == 0)
            ok = sscanf(v, "%lf", &o->nee_target) == 1;
        else
            ok = false;
        if (!ok)
            return false;
    }
    return o->scene && o->width > 0 && (o->make_ref ? !o->ref : o->ref && o->out_dir && o->name);
}

int main(int argc, char **argv)
{
    options o;
    if (!parse_options(argc, argv, &o))
        return usage();
    rt_scene scene;
    rt_error err;
    if (rt_scene_load_file(&scene, o.scene, &err) != RT_OK) {
        fprintf(stderr, "bench_error: %s\n", err.message);
        return 2;
    }
    scene.width = o.width;
    scene.height = o.height;
    int status = o.make_ref ? make_reference(&scene, o.make_ref, o.spp, o.threads)
                            : measure_variants(&scene, &o);
    rt_scene_free(&scene);
    return status;
}
