/* denoised_relmse.c — rt_denoised_relmse: the denoised image's relMSE from
 * the denoiser's per-pixel, per-channel error (rt_denoise_options.error). */
#include <math.h>
#include <stddef.h>

#include "../rt.h"

#define RELMSE_EPSILON 1e-2 /* as the raw estimate's and the benchmarks' relMSE */

/* The mean of channel c over the (up to) 8 neighbours of (x, y), without
 * the pixel itself: where the denoiser kept a firefly (both halves saw the
 * rare path, so nothing was cut) the pixel's own value is far above the
 * true one and would divide its error away (materials at 16 spp: a pixel
 * of value 12 against 1.9); the neighbours are what the raw estimate uses
 * too (error_estimate.c). On bunny 96² at 4–256 spp the estimate / true
 * with the pixel's own value 1.04–2.48, with the neighbours' 0.60–1.37. */
static double neighbours_value(const float *rgb, int width, int height, int x, int y, int c)
{
    double sum = 0.0;
    int count = 0;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            int qx = x + dx, qy = y + dy;
            if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= width || qy >= height)
                continue;
            sum += rgb[3 * ((size_t)qy * (size_t)width + (size_t)qx) + (size_t)c];
            count++;
        }
    return count ? sum / count : rgb[3 * ((size_t)y * (size_t)width + (size_t)x) + (size_t)c];
}

/* Per channel, as the true relMSE is measured (bench/bench_error.c): the
 * luminance's relative error is smaller where the image is coloured (on
 * cornell the RGB relMSE is 1.08–1.24× the luminance's), so an estimate of
 * the luminance read low there. */
double rt_denoised_relmse(const float *rgb, const float *error, int width, int height)
{
    if (!rgb || !error || width <= 0 || height <= 0)
        return -1.0;
    double total = 0.0, squares = 0.0;
    for (int y = 0; y < height; y++)
        for (int x = 0; x < width; x++)
            for (int c = 0; c < 3; c++) {
                double m = neighbours_value(rgb, width, height, x, y, c);
                size_t i = 3 * ((size_t)y * (size_t)width + (size_t)x) + (size_t)c;
                double e = error[i] / (m * m + RELMSE_EPSILON);
                total += e;
                squares += e * e;
            }
    /* The per-pixel errors are noisy and may be negative. Where their mean
     * is not above 0 the estimate cannot tell the error from 0, and the
     * mean's standard error √(Σ e²)/n (values taken as independent) stands
     * in: so --target-relmse never stops on a mean that noise took to 0 or
     * below. Some of smallpt 128×96's renders at 4 spp come out below 0:
     * with the raw image's estimate in their place (as before) the shown
     * estimate read 7.8× the truth there, with the positive terms' mean
     * 1.6×, with the standard error 1.25× (and the positive terms took a
     * nearly exact denoise at σ = 1, tests/test_denoise.c, from 0.95× to
     * 3.0×). */
    double n = 3.0 * (double)width * (double)height;
    return total > 0.0 ? total / n : sqrt(squares) / n;
}
