/* bench_denoise.c — the speed of rt_denoise: a synthetic 512×512 image
 * (noisy halves, albedo with edges, normals, depth) denoised on 1 and on 2
 * threads; best and median wall time of --reps runs, milliseconds per
 * megapixel, and the median CPU time of a run (all threads: on a loaded
 * host the wall time says little).
 *   bench_denoise [--size N] [--reps R] [--threads a,b,...] */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/rt.h"

static double clock_seconds(clockid_t clock)
{
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now_seconds(void) { return clock_seconds(CLOCK_MONOTONIC); }

static float noise(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return (float)((double)(z >> 11) * 0x1.0p-53) - 0.5f;
}

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    int size = 512, reps = 5;
    const char *thread_list = "1,2";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--size") && i + 1 < argc)
            size = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--reps") && i + 1 < argc)
            reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            thread_list = argv[++i];
        else {
            fprintf(stderr, "usage: bench_denoise [--size N] [--reps R] [--threads a,b,...]\n");
            return 2;
        }
    }
    if (size < 8 || size > 8192 || reps < 1 || reps > 100) {
        fprintf(stderr, "bench_denoise: size 8..8192, reps 1..100\n");
        return 2;
    }
    size_t n = (size_t)size * (size_t)size;
    float *buf = malloc(n * sizeof(float) * (3 * 6 + 1));
    if (!buf)
        return 1;
    float *color = buf, *half0 = buf + 3 * n, *half1 = buf + 6 * n, *albedo = buf + 9 * n,
          *normal = buf + 12 * n, *out = buf + 15 * n, *depth = buf + 18 * n;
    for (int y = 0; y < size; y++)
        for (int x = 0; x < size; x++) {
            size_t p = (size_t)y * (size_t)size + (size_t)x;
            bool inside = (x - size / 2) * (x - size / 2) + (y - size / 2) * (y - size / 2) <
                          size * size / 9;
            for (int c = 0; c < 3; c++) {
                float a = inside ? 0.7f : 0.2f + 0.1f * (float)c;
                float t = a * (0.5f + (float)y / (float)size);
                half0[3 * p + c] = t * (1.0f + 1.5f * noise(6 * p + 2 * (size_t)c));
                half1[3 * p + c] = t * (1.0f + 1.5f * noise(6 * p + 2 * (size_t)c + 1));
                color[3 * p + c] = 0.5f * (half0[3 * p + c] + half1[3 * p + c]);
                albedo[3 * p + c] = a;
                normal[3 * p + c] = inside ? (c == 2 ? 0.8f : 0.42f) : (c == 1 ? 1.0f : 0.0f);
            }
            depth[p] = inside ? 2.0f : 5.0f + 0.01f * (float)y;
        }
    rt_denoise_input in = {size, size, color, {half0, half1}, albedo, normal, depth};
    printf("rt_denoise, %d×%d synthetic image, wall time over %d runs\n", size, size, reps);
    printf("%8s %10s %10s %14s %14s\n", "threads", "best ms", "median ms", "ms/megapixel",
           "median CPU ms");
    for (const char *t = thread_list; *t;) {
        int threads = atoi(t);
        double *times = malloc(sizeof(double) * 2 * (size_t)reps), *cpu = times + reps;
        for (int r = 0; r < reps; r++) {
            rt_denoise_options o = {threads, NULL, NULL, NULL, NULL};
            rt_error err;
            double t0 = now_seconds(), c0 = clock_seconds(CLOCK_PROCESS_CPUTIME_ID);
            if (rt_denoise(&in, &o, out, &err) != RT_OK) {
                fprintf(stderr, "bench_denoise: %s\n", err.message);
                return 1;
            }
            times[r] = now_seconds() - t0;
            cpu[r] = clock_seconds(CLOCK_PROCESS_CPUTIME_ID) - c0;
        }
        qsort(times, (size_t)reps, sizeof(double), compare_double);
        qsort(cpu, (size_t)reps, sizeof(double), compare_double);
        double mp = (double)n * 1e-6;
        printf("%8d %10.1f %10.1f %14.1f %14.1f\n", threads, times[0] * 1e3,
               times[reps / 2] * 1e3, times[0] * 1e3 / mp, cpu[reps / 2] * 1e3);
        free(times);
        while (*t && *t != ',')
            t++;
        if (*t == ',')
            t++;
    }
    free(buf);
    return 0;
}
