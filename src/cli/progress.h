/* progress.h — `rt render`'s progress line and its error estimate: what
 * the image's two halves say of its relMSE as it converges, the ETA to
 * --target-relmse, and the final numbers of --stats (README "Error
 * estimate"). */
#ifndef RT_CLI_PROGRESS_H
#define RT_CLI_PROGRESS_H

#include <stdbool.h>
#include <stdio.h>

#include "../core/rt.h"

/* What the render estimates of its own error, and what it aims at. */
typedef struct render_estimate {
    bool wanted;     /* the halves are on: progress, --stats, --target-relmse or --denoise */
    bool denoised_standin; /* --stats or --target-relmse: the raw estimate's stand-in is the
                              render denoised (the progress line alone takes the neighbours) */
    bool denoise;    /* --denoise: the target is the denoised image's */
    double target;   /* --target-relmse, 0: none */
    double raw;      /* the raw image's estimated relMSE, −1 until known */
    double denoised; /* the denoised image's, −1 until known */
    /* The raw estimate's stand-in for the true image (rt_renderer_estimate_relmse's
     * `denoised`): the render denoised at standin_spp samples per pixel, NULL
     * until then; owned, estimate_free frees it. */
    float *standin;
    int standin_spp;
} render_estimate;

/* The feature buffers a render must ask for (rt_renderer_set_aovs) to
 * estimate its error and denoise: none unless something reads them; the
 * halves alone for the progress line, the denoiser's features too for
 * --stats, --target-relmse (whose estimate's stand-in is the render
 * denoised) and --denoise. */
unsigned estimate_aovs(bool progress, bool stats, double target, bool denoise);

/* Re-estimates the raw image's relMSE (and the denoised one's when the
 * target is the denoised image's), denoising anew for the stand-in
 * (e->denoised_standin) each time the samples per pixel have doubled.
 * False (err says why) if the denoiser failed or memory ran out. */
bool estimate_update(render_estimate *e, const rt_renderer *renderer, rt_error *err);

/* Frees what the estimate holds. */
void estimate_free(render_estimate *e);

/* True once the target is reached (never without a target). */
bool estimate_reached(const render_estimate *e);

/* Seconds until the target is reached, from relMSE ∝ 1/spp: the samples
 * still needed are done·(relMSE/target − 1), at the rate so far; 0 once
 * reached, −1 unknown. */
double estimate_eta(const render_estimate *e, double elapsed);

/* The renderer's image denoised into out (width×height×3; NULL: only the
 * estimates), its stand-in (rt_denoise_options.standin) into e->standin,
 * its error estimate kept in e->denoised and the raw estimate made again
 * with the stand-in; false (err says why) if the denoiser failed. */
bool estimate_denoise(render_estimate *e, const rt_renderer *renderer, float *out, rt_error *err);

/* --stats' line: the final estimated relMSE, raw and denoised. */
void estimate_print_stats(FILE *out, const render_estimate *e);

/* One progress line on `out` (a terminal): samples, elapsed, the
 * estimated relMSE and the ETA (to the target if there is one, else to the
 * sample count or time budget); `finished` ends the line. */
void progress_show(FILE *out, int done, int total, double elapsed, double budget,
                   const render_estimate *e, bool finished);

#endif
