/* make_million.c — build tool: writes the scaling mesh of scenes/million.json
 * and the BVH benchmarks, a bumpy torus of NU × NV quads (default 1024 × 512
 * = 1,048,576 triangles), as binary little-endian PLY. Deterministic: the
 * same doubles, rounded to float, as the Python script it replaces
 * (scripts/make-million.py, removed so that the build needs no Python).
 * usage: make_million OUT.ply [NU NV] */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Little-endian bytes whatever the host's order. */
static void put_u32(unsigned char *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[k] = (unsigned char)(v >> (8 * k));
}

static void put_float(unsigned char *p, double value)
{
    float f = (float)value;
    uint32_t bits;
    memcpy(&bits, &f, sizeof bits);
    put_u32(p, bits);
}

static int write_vertices(FILE *out, long nu, long nv)
{
    const double R = 1.0, r = 0.35;
    unsigned char v12[12];
    for (long j = 0; j < nv; j++) {
        double v = 2 * M_PI * (double)j / (double)nv;
        for (long i = 0; i < nu; i++) {
            double u = 2 * M_PI * (double)i / (double)nu;
            double rr = r * (1 + 0.08 * sin(9 * u) * sin(7 * v) + 0.03 * sin(41 * u + 3 * v));
            put_float(v12, (R + rr * cos(v)) * cos(u));
            put_float(v12 + 4, (R + rr * cos(v)) * sin(u));
            put_float(v12 + 8, rr * sin(v));
            if (fwrite(v12, sizeof v12, 1, out) != 1)
                return -1;
        }
    }
    return 0;
}

static int write_faces(FILE *out, long nu, long nv)
{
    unsigned char f13[13];
    f13[0] = 3;
    for (long j = 0; j < nv; j++) {
        long j1 = (j + 1) % nv;
        for (long i = 0; i < nu; i++) {
            long i1 = (i + 1) % nu;
            uint32_t a = (uint32_t)(j * nu + i), b = (uint32_t)(j * nu + i1);
            uint32_t c = (uint32_t)(j1 * nu + i1), d = (uint32_t)(j1 * nu + i);
            const uint32_t tri[2][3] = {{a, b, c}, {a, c, d}};
            for (int t = 0; t < 2; t++) {
                for (int k = 0; k < 3; k++)
                    put_u32(f13 + 1 + 4 * k, tri[t][k]);
                if (fwrite(f13, sizeof f13, 1, out) != 1)
                    return -1;
            }
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2 && argc != 4) {
        fprintf(stderr, "usage: make_million OUT.ply [NU NV]\n");
        return 2;
    }
    long nu = argc == 4 ? atol(argv[2]) : 1024, nv = argc == 4 ? atol(argv[3]) : 512;
    if (nu < 3 || nv < 3 || nu > 1 << 14 || nv > 1 << 14) {
        fprintf(stderr, "make_million: NU and NV must be 3..16384\n");
        return 2;
    }
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", argv[1]) >= (int)sizeof tmp) {
        fprintf(stderr, "make_million: path too long\n");
        return 2;
    }
    FILE *out = fopen(tmp, "wb");
    if (!out) {
        perror(tmp);
        return 1;
    }
    fprintf(out,
            "ply\nformat binary_little_endian 1.0\ncomment rt scaling mesh: bumpy torus\n"
            "element vertex %ld\nproperty float x\nproperty float y\nproperty float z\n"
            "element face %ld\nproperty list uchar int vertex_indices\nend_header\n",
            nu * nv, 2 * nu * nv);
    int failed = write_vertices(out, nu, nv) != 0 || write_faces(out, nu, nv) != 0;
    failed |= fclose(out) != 0;
    if (failed || rename(tmp, argv[1]) != 0) {
        perror(argv[1]);
        remove(tmp);
        return 1;
    }
    printf("make_million: %s (%ld triangles)\n", argv[1], 2 * nu * nv);
    return 0;
}
