/* bench_split.c — the denoised image's error measured on samples its
 * denoise never saw (issue 13, "Validate the estimator": where the denoised
 * estimate errs, bench/README.md "Error estimate").
 *
 *   bench_split SCENE.json --ref REF.pfm --size WxH --max-spp N [--threads N]
 *
 * At 4, 8, …, N spp, renders two independent renders A and B (seeds 2g+1,
 * 2g+2) at spp/2 each, with the denoiser's buffers, and:
 *  - denoises their combination (colour and features averaged, halves
 *    (A_even + B_even)/2 and (A_odd + B_odd)/2: statistically one render
 *    of spp samples) as `rt render --denoise` would: D, stand-in S;
 *  - denoises A alone and B alone (D_A, D_B: spp/2 each);
 *  - measures every image against the reference (bench_error --make-ref:
 *    REF.pfm, REF.var.pfm), less the reference's own noise;
 *  - estimates D_A's squared error from B alone, which D_A never saw:
 *        E[(D_A − B)²] = MSE(D_A) + Var(B),  Var(B) ≈ (B_even − B_odd)²/4,
 *    per pixel and channel (and D_B's from A), over ref² + ε ("oracle":
 *    the numerator alone, 1 if it is unbiased) and over the 8 neighbours'
 *    mean of S² + ε (what rt_denoised_relmse divides by).
 * A firefly Z in one of B's halves enters (D_A − B)² and (B_even −
 * B_odd)²/4 alike, so that their Z²/4 cancel and only a term linear in Z
 * is left; the denoiser's own estimate (options->error) compares each
 * filtered half with the other half, both of which chose the filter.
 * Also the mean of the two half-denoises, M = (D_A + D_B)/2, whose MSE is
 * (MSE(D_A) + MSE(D_B))/2 − E[(D_A − D_B)²]/4 for independent D_A, D_B of
 * one distribution. Prints, per sample count: the true relMSE of D and of
 * D_A, D_B; the split estimate over the truth of D_A, D_B (oracle,
 * stand-in); the denoiser's own estimate of D (rt_denoised_relmse, as `rt
 * render` shows it) over D's truth; D's truth over D_A's; M's truth, M's
 * estimate (oracle) over it, and D's truth over M's. Below 64 spp a point
 * averages 64/spp pairs. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rt.h"
#include "bench_pfm.h"

#define REL_EPSILON 1e-2 /* as bench_error.c and the core's estimates */
#define MIN_SPP 4
#define AVERAGE_SPP 64

/* One render's buffers, as rt_denoise reads them. */
enum { COLOR, EVEN, ODD, ALBEDO, NORMAL, DEPTH, BUFFERS };

typedef struct render_buffers {
    float *b[BUFFERS];
} render_buffers;

typedef struct point {
    double full_truth, half_truth, split_oracle, split_standin, own_estimate;
    double mean_truth, mean_oracle; /* of (D_A + D_B)/2 */
} point;

#define WORK 6 /* D, its error, its stand-in, a scratch stand-in, D_A, D_B */

/* The true relMSE of `img` per channel, less the reference's noise. */
static double true_relmse(const float *img, const image *ref, const image *var)
{
    size_t n = 3 * (size_t)ref->width * (size_t)ref->height;
    double sum = 0.0, floor = 0.0;
    for (size_t i = 0; i < n; i++) {
        double y = ref->rgb[i], denom = y * y + REL_EPSILON, e = img[i] - y;
        sum += e * e / denom;
        floor += var->rgb[i] / denom;
    }
    return (sum - floor) / (double)n;
}

/* The split estimate of `denoised`'s relMSE from the independent render
 * `other`, over ref² + ε (*oracle) and over the stand-in's neighbours
 * (*standin_est). */
static void split_estimate(const float *denoised, const render_buffers *other, const float *standin,
                           const image *ref, double *oracle, double *standin_est)
{
    int w = ref->width, h = ref->height;
    double sum_oracle = 0.0, sum_standin = 0.0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < 3; c++) {
                size_t i = 3 * ((size_t)y * (size_t)w + (size_t)x) + (size_t)c;
                double d = denoised[i] - other->b[COLOR][i];
                double halves = other->b[EVEN][i] - other->b[ODD][i];
                double e = d * d - 0.25 * halves * halves;
                double r = ref->rgb[i], s = neighbours_mean(standin, w, h, x, y, c, 1);
                sum_oracle += e / (r * r + REL_EPSILON);
                sum_standin += e / (s * s + REL_EPSILON);
            }
    *oracle = sum_oracle / (3.0 * w * h);
    *standin_est = sum_standin / (3.0 * w * h);
}

static bool render_into(rt_scene *scene, uint32_t seed, int spp, int threads, render_buffers *out)
{
    scene->integrator.seed = seed;
    scene->integrator.spp = spp;
    rt_renderer *r = NULL;
    rt_error err;
    bool ok = rt_renderer_create(scene, threads, &r, &err) == RT_OK &&
              rt_renderer_set_aovs(r, RT_DENOISE_AOVS, &err) == RT_OK &&
              rt_renderer_render(r, spp) == RT_OK;
    if (!ok) {
        fprintf(stderr, "bench_split: %s\n", err.message);
        rt_renderer_free(r);
        return false;
    }
    static const rt_aov aovs[BUFFERS] = {
        0, RT_AOV_HALF_EVEN, RT_AOV_HALF_ODD, RT_AOV_ALBEDO, RT_AOV_NORMAL, RT_AOV_DEPTH};
    rt_renderer_copy_radiance(r, out->b[COLOR]);
    for (int k = EVEN; k < BUFFERS; k++)
        ok = ok && rt_renderer_copy_aov(r, aovs[k], out->b[k]);
    rt_renderer_free(r);
    return ok;
}

static bool denoise(const render_buffers *in, int w, int h, float *out, float *error,
                    float *standin)
{
    rt_denoise_input input = {.width = w,
                              .height = h,
                              .color = in->b[COLOR],
                              .half = {in->b[EVEN], in->b[ODD]},
                              .albedo = in->b[ALBEDO],
                              .normal = in->b[NORMAL],
                              .depth = in->b[DEPTH]};
    rt_denoise_options o = {.error = error, .standin = standin};
    rt_error err;
    if (rt_denoise(&input, &o, out, &err) != RT_OK) {
        fprintf(stderr, "bench_split: %s\n", err.message);
        return false;
    }
    return true;
}

/* The combination of A and B: every buffer averaged. */
static void combine(const render_buffers *a, const render_buffers *b, size_t pixels,
                    render_buffers *out)
{
    for (int k = 0; k < BUFFERS; k++) {
        size_t n = (k == DEPTH ? 1 : 3) * pixels;
        for (size_t i = 0; i < n; i++)
            out->b[k][i] = 0.5f * (a->b[k][i] + b->b[k][i]);
    }
}

/* One pair (seeds 2g+1, 2g+2) at spp measured into *pt. */
static bool measure_pair(rt_scene *scene, int spp, int g, int threads, const image *ref,
                         const image *var, render_buffers *r, float *const *work, point *pt)
{
    int w = ref->width, h = ref->height;
    float *out = work[0], *error = work[1], *standin = work[2], *scratch = work[3];
    float *const halves_denoised[2] = {work[4], work[5]};
    for (int k = 0; k < 2; k++)
        if (!render_into(scene, 2u * (uint32_t)g + 1u + (uint32_t)k, spp / 2, threads, &r[k]))
            return false;
    combine(&r[0], &r[1], (size_t)w * (size_t)h, &r[2]);
    if (!denoise(&r[2], w, h, out, error, standin))
        return false;
    *pt = (point){.full_truth = true_relmse(out, ref, var),
                  .own_estimate = rt_denoised_relmse(standin, error, w, h)};
    for (int k = 0; k < 2; k++) {
        float *d = halves_denoised[k];
        if (!denoise(&r[k], w, h, d, NULL, scratch))
            return false;
        double oracle, standin_est;
        split_estimate(d, &r[1 - k], standin, ref, &oracle, &standin_est);
        pt->half_truth += 0.5 * true_relmse(d, ref, var);
        pt->split_oracle += 0.5 * oracle;
        pt->split_standin += 0.5 * standin_est;
    }
    /* (D_A + D_B)/2: MSE = (MSE(D_A) + MSE(D_B))/2 − E[(D_A − D_B)²]/4 for
     * independent D_A, D_B of the same distribution. */
    size_t n = 3 * (size_t)w * (size_t)h;
    double spread = 0.0;
    for (size_t i = 0; i < n; i++) {
        float a = halves_denoised[0][i], b = halves_denoised[1][i];
        out[i] = 0.5f * (a + b);
        double r2 = (double)ref->rgb[i] * ref->rgb[i] + REL_EPSILON;
        spread += 0.25 * (double)(a - b) * (a - b) / r2;
    }
    pt->mean_truth = true_relmse(out, ref, var);
    pt->mean_oracle = pt->split_oracle - spread / (double)n;
    return true;
}

static bool parse(int argc, char **argv, const char **scene, const char **ref, int *w, int *h,
                  int *max_spp, int *threads)
{
    *scene = *ref = NULL;
    *w = *h = *max_spp = 0;
    *threads = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (a[0] != '-') {
            *scene = a;
            continue;
        }
        if (!v)
            return false;
        i++;
        if (strcmp(a, "--ref") == 0)
            *ref = v;
        else if (strcmp(a, "--size") == 0) {
            if (sscanf(v, "%dx%d", w, h) != 2)
                return false;
        } else if (strcmp(a, "--max-spp") == 0)
            *max_spp = atoi(v);
        else if (strcmp(a, "--threads") == 0)
            *threads = atoi(v);
        else
            return false;
    }
    return *scene && *ref && *w > 0 && *h > 0 && *w <= RT_MAX_IMAGE_SIDE &&
           *h <= RT_MAX_IMAGE_SIDE && *max_spp >= MIN_SPP && *max_spp <= RT_MAX_SPP &&
           *threads >= 0;
}

int main(int argc, char **argv)
{
    const char *scene_path, *ref_path;
    int w, h, max_spp, threads;
    if (!parse(argc, argv, &scene_path, &ref_path, &w, &h, &max_spp, &threads)) {
        fputs("usage: bench_split SCENE.json --ref REF.pfm --size WxH --max-spp N "
              "[--threads N]\n",
              stderr);
        return 2;
    }
    image ref, var;
    if (!reference_read("bench_split", ref_path, w, h, &ref, &var))
        return 1;
    rt_scene scene;
    rt_error err;
    if (rt_scene_load_file(&scene, scene_path, &err) != RT_OK) {
        fprintf(stderr, "bench_split: %s\n", err.message);
        return 2;
    }
    scene.width = w;
    scene.height = h;
    size_t pixels = (size_t)w * (size_t)h;
    render_buffers r[3];
    float *work[WORK];
    bool ok = true;
    for (int k = 0; k < 3; k++)
        for (int b = 0; b < BUFFERS; b++)
            ok = (r[k].b[b] = malloc(3 * pixels * sizeof(float))) && ok;
    for (int k = 0; k < WORK; k++)
        ok = (work[k] = malloc(3 * pixels * sizeof(float))) && ok;
    printf("%s, %d×%d: D (spp) and D_A, D_B (spp/2) against the reference\n"
           "  %6s %11s %11s %9s %9s %9s %9s | %11s %9s %9s\n",
           scene_path, w, h, "spp", "true D", "true D_A", "oracle", "stand-in", "own(D)", "D/D_A",
           "true mean", "oracle", "D/mean");
    for (int spp = MIN_SPP; ok && spp <= max_spp; spp *= 2) {
        int pairs = spp < AVERAGE_SPP ? AVERAGE_SPP / spp : 1;
        point sum = {0}, one = {0};
        for (int g = 0; ok && g < pairs; g++) {
            ok = measure_pair(&scene, spp, g, threads, &ref, &var, r, work, &one);
            sum.full_truth += one.full_truth / pairs;
            sum.half_truth += one.half_truth / pairs;
            sum.split_oracle += one.split_oracle / pairs;
            sum.split_standin += one.split_standin / pairs;
            sum.own_estimate += one.own_estimate / pairs;
            sum.mean_truth += one.mean_truth / pairs;
            sum.mean_oracle += one.mean_oracle / pairs;
        }
        if (ok)
            printf("  %6d %11.4e %11.4e %9.3f %9.3f %9.3f %9.3f | %11.4e %9.3f %9.3f\n", spp,
                   sum.full_truth, sum.half_truth, sum.split_oracle / sum.half_truth,
                   sum.split_standin / sum.half_truth, sum.own_estimate / sum.full_truth,
                   sum.full_truth / sum.half_truth, sum.mean_truth,
                   sum.mean_oracle / sum.mean_truth, sum.full_truth / sum.mean_truth);
        fflush(stdout);
    }
    for (int k = 0; k < 3; k++)
        for (int b = 0; b < BUFFERS; b++)
            free(r[k].b[b]);
    for (int k = 0; k < WORK; k++)
        free(work[k]);
    rt_scene_free(&scene);
    free(ref.rgb);
    free(var.rgb);
    return ok ? 0 : 1;
}
