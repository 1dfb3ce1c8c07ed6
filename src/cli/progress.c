/* progress.c — `rt render`'s progress line and error estimate (progress.h).
 * The raw estimate is the core's (rt_renderer_estimate_relmse: the halves'
 * (a−b)²/4 over y² + 1e-2, y's stand-in the render denoised, anew each time
 * the samples per pixel double, so that the denoiser's share of the time
 * falls as the render goes on; with the progress line alone, the cheaper
 * neighbours' mean); the denoised one is the core's
 * rt_denoised_relmse of the denoiser's own error estimate
 * (rt_denoise_options.error). How close both come to the truth:
 * bench/README.md "Error estimate". */
#include <math.h>
#include <stdlib.h>

#include "progress.h"

/* Below this many samples per pixel the raw estimate's stand-in is the
 * neighbours' mean alone: the denoiser's halves have a sample or two. */
#define STANDIN_MIN_SPP 4

unsigned estimate_aovs(bool progress, bool stats, double target, bool denoise)
{
    if (stats || target > 0.0 || denoise)
        return RT_DENOISE_AOVS;
    return progress ? RT_AOV_BIT(RT_AOV_HALF_EVEN) | RT_AOV_BIT(RT_AOV_HALF_ODD) : 0u;
}

void estimate_free(render_estimate *e)
{
    free(e->standin);
    e->standin = NULL;
}

/* The stand-in buffer, allocated on first use. */
static float *standin_buffer(render_estimate *e, const rt_renderer *renderer, rt_error *err)
{
    if (!e->standin) {
        int width, height;
        rt_renderer_size(renderer, &width, &height);
        e->standin = malloc(3 * (size_t)width * (size_t)height * sizeof *e->standin);
        if (!e->standin)
            snprintf(err->message, sizeof err->message, "out of memory for the error estimate");
    }
    return e->standin;
}

/* Samples per pixel on average (adaptive renders differ per pixel). */
static int mean_spp(const rt_renderer *renderer)
{
    rt_render_stats st;
    rt_renderer_stats_get(renderer, &st);
    int width, height;
    rt_renderer_size(renderer, &width, &height);
    return (int)(st.samples_total / ((uint64_t)width * (uint64_t)height));
}

bool estimate_denoise(render_estimate *e, const rt_renderer *renderer, float *out, rt_error *err)
{
    int width, height;
    rt_renderer_size(renderer, &width, &height);
    size_t n = (size_t)width * (size_t)height;
    float *standin = standin_buffer(e, renderer, err);
    if (!standin)
        return false;
    float *error = malloc(3 * n * sizeof *error);
    float *scratch = out ? NULL : malloc(3 * n * sizeof *scratch);
    if (!error || (!out && !scratch)) {
        snprintf(err->message, sizeof err->message, "out of memory for the denoiser's error");
        free(error);
        return false;
    }
    /* The image gets what the filter moved back over the whole image; the
     * estimates divide by the stand-in, which keeps it near where it was
     * (rt_denoise_options.standin; README "Error estimate"). */
    rt_denoise_options options = {.threads = 0, .error = error, .standin = standin};
    bool ok = rt_renderer_denoise(renderer, &options, out ? out : scratch, err) == RT_OK;
    double denoised = ok ? rt_denoised_relmse(standin, error, width, height) : -1.0;
    if (ok && e->wanted)
        e->raw = rt_renderer_estimate_relmse(renderer, standin);
    /* −1 only if the denoiser failed; the raw image's estimate stands in
     * then, so that --target-relmse never stops on a negative number. */
    e->denoised = !ok ? -1.0 : denoised >= 0.0 ? denoised : e->raw;
    free(error);
    free(scratch);
    return ok;
}

void estimate_print_stats(FILE *out, const render_estimate *e)
{
    if (e->raw >= 0.0)
        fprintf(out, "estimated relMSE: %.4e raw", e->raw);
    else
        fprintf(out, "estimated relMSE: unknown (fewer than 2 samples per pixel)");
    if (e->denoise && e->denoised >= 0.0)
        fprintf(out, ", %.4e denoised", e->denoised);
    if (e->target > 0.0)
        fprintf(out, " (target %.4e %s)", e->target,
                estimate_reached(e) ? "reached" : "not reached");
    fputc('\n', out);
}

bool estimate_update(render_estimate *e, const rt_renderer *renderer, rt_error *err)
{
    if (!e->wanted)
        return true;
    e->raw = rt_renderer_estimate_relmse(renderer, e->standin);
    if (e->raw < 0.0)
        return true; /* a pixel has an empty half: nothing to estimate or denoise yet */
    int spp = mean_spp(renderer);
    bool target_denoised = e->denoise && e->target > 0.0;
    if (!target_denoised &&
        (!e->denoised_standin || spp < STANDIN_MIN_SPP || spp < 2 * e->standin_spp))
        return true;
    /* The denoised stand-in is the raw estimate's from now on. */
    if (target_denoised) {
        if (!estimate_denoise(e, renderer, NULL, err))
            return false;
    } else {
        float *standin = standin_buffer(e, renderer, err);
        int width, height;
        rt_renderer_size(renderer, &width, &height);
        size_t n = (size_t)width * (size_t)height;
        float *scratch = standin ? malloc(3 * n * sizeof *scratch) : NULL;
        if (standin && !scratch)
            snprintf(err->message, sizeof err->message, "out of memory for the error estimate");
        rt_denoise_options options = {.standin = standin};
        bool ok = scratch && rt_renderer_denoise(renderer, &options, scratch, err) == RT_OK;
        free(scratch);
        if (!ok)
            return false;
        e->raw = rt_renderer_estimate_relmse(renderer, standin);
    }
    e->standin_spp = spp;
    return true;
}

static double aimed(const render_estimate *e)
{
    return e->denoise ? e->denoised : e->raw;
}

bool estimate_reached(const render_estimate *e)
{
    return e->target > 0.0 && aimed(e) >= 0.0 && aimed(e) < e->target;
}

double estimate_eta(const render_estimate *e, double elapsed)
{
    double now = aimed(e);
    if (e->target <= 0.0 || now < 0.0)
        return -1.0;
    return now <= e->target ? 0.0 : elapsed * (now / e->target - 1.0);
}

void progress_show(FILE *out, int done, int total, double elapsed, double budget,
                   const render_estimate *e, bool finished)
{
    double fraction = (double)done / total;
    if (budget > 0.0 && elapsed / budget > fraction)
        fraction = elapsed / budget;
    double eta = fraction > 0.0 ? elapsed / fraction - elapsed : 0.0;
    double to_target = estimate_eta(e, elapsed);
    /* The target's ETA is what the user waits for, unless the cap comes first. */
    if (to_target >= 0.0 && to_target < eta)
        eta = to_target;
    fprintf(out, "\r\033[Krt: %d/%d spp  %.1f s elapsed", done, total, elapsed);
    if (e->wanted && e->raw >= 0.0)
        fprintf(out, "  relMSE ≈ %.2e", e->raw);
    if (e->denoise && e->denoised >= 0.0)
        fprintf(out, " (denoised %.2e)", e->denoised);
    if (e->target > 0.0)
        fprintf(out, "  target %.2e", e->target);
    fprintf(out, "  ETA %.1f s%s", finished ? 0.0 : eta, finished ? "\n" : "");
}
