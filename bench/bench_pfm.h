/* bench_pfm.h — the colour PFM reader, the reference loader and the
 * neighbours' mean that the error benchmarks share (bench_error.c,
 * bench_estimate.c, bench_split.c). Each bench source is its own binary, so
 * the shared lines are static inline functions of a header. */
#ifndef BENCH_PFM_H
#define BENCH_PFM_H

#include <errno.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rt.h"

typedef struct image {
    int width, height;
    float *rgb; /* row 0 at the top */
} image;

static inline bool host_little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

/* Reads the PFM that rt_image_write makes (and any colour PFM in the host's
 * byte order): "PF", width, height, a negative scale for little-endian, one
 * whitespace byte, then rows of RGB floats from the bottom up. stb_image
 * reads no PFM, hence these lines. PROG names the benchmark in messages. */
static inline bool pfm_read(const char *prog, const char *path, image *out)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "%s: %s: %s\n", prog, path, strerror(errno));
        return false;
    }
    int w = 0, h = 0;
    double scale = 0.0;
    bool ok = fscanf(f, "PF %d %d %lf", &w, &h, &scale) == 3 && w > 0 && h > 0 &&
              w <= RT_MAX_IMAGE_SIDE && h <= RT_MAX_IMAGE_SIDE && fgetc(f) != EOF;
    if (!ok || (scale < 0.0) != host_little_endian()) {
        fprintf(stderr, "%s: %s: not a colour PFM in this machine's byte order\n", prog, path);
        fclose(f);
        return false;
    }
    size_t row = (size_t)w * 3;
    out->rgb = malloc(row * (size_t)h * sizeof *out->rgb);
    for (int y = h - 1; out->rgb && y >= 0 && ok; y--)
        ok = fread(out->rgb + (size_t)y * row, sizeof(float), row, f) == row;
    fclose(f);
    if (!out->rgb || !ok) {
        fprintf(stderr, "%s: %s: truncated PFM\n", prog, path);
        free(out->rgb);
        out->rgb = NULL;
        return false;
    }
    out->width = w;
    out->height = h;
    return true;
}

/* REF.var.pfm beside REF.pfm (or beside REF, without the extension). */
static inline void variance_path(const char *ref_path, char *out, size_t size)
{
    size_t n = strlen(ref_path);
    if (n > 4 && strcmp(ref_path + n - 4, ".pfm") == 0)
        n -= 4;
    snprintf(out, size, "%.*s.var.pfm", (int)n, ref_path);
}

/* A reference (bench_error --make-ref): REF.pfm, its mean, and REF.var.pfm,
 * its per-pixel variance, both width×height; false with a message naming
 * PROG otherwise (the images are freed then). */
static inline bool reference_read(const char *prog, const char *path, int width, int height,
                                  image *mean, image *variance)
{
    *mean = *variance = (image){0};
    char var_path[4096];
    variance_path(path, var_path, sizeof var_path);
    if (!pfm_read(prog, path, mean) || !pfm_read(prog, var_path, variance)) {
        free(mean->rgb);
        mean->rgb = NULL;
        return false;
    }
    if (mean->width == width && mean->height == height && variance->width == width &&
        variance->height == height)
        return true;
    fprintf(stderr, "%s: %s is %d×%d, the benchmark renders %d×%d: run make bench-refs\n", prog,
            path, mean->width, mean->height, width, height);
    free(mean->rgb);
    free(variance->rgb);
    mean->rgb = variance->rgb = NULL;
    return false;
}

/* The mean of channel c of m (RGB, w×h) over the (2r+1)² − 1 neighbours of
 * (x, y) inside the image, without the pixel itself: independent of the
 * pixel's own samples. */
static inline double neighbours_mean(const float *m, int w, int h, int x, int y, int c, int r)
{
    double sum = 0.0;
    int count = 0;
    for (int dy = -r; dy <= r; dy++)
        for (int dx = -r; dx <= r; dx++) {
            int qx = x + dx, qy = y + dy;
            if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= w || qy >= h)
                continue;
            sum += m[3 * ((size_t)qy * (size_t)w + (size_t)qx) + (size_t)c];
            count++;
        }
    return sum / count;
}

#endif
