/* smallpt_reference.c — Kevin Beason's smallpt ("smallpt: Global
 * Illumination in 99 lines of C++", 2008, http://www.kevinbeason.com/smallpt/,
 * MIT licence) rewritten in C as a reference for the tests: the same nine
 * spheres, the same intersection (with its eps = 1e-4), the same radiance()
 * with its diffuse, mirror and glass cases, Russian roulette after depth 5 on
 * the surface colour's largest channel, Schlick's Fresnel with its
 * reflect/refract choice (both branches below depth 3, then one picked with
 * P = .25 + .5 Re), its camera with rays starting 140 units out and its 2×2
 * sub-pixel tent filter. Two changes, neither of which moves the expected
 * value: the result is linear (no clamp, no gamma), and the random numbers
 * come from splitmix64 seeded per pixel instead of erand48. */
#include "smallpt_reference.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct vec {
    double x, y, z;
} vec;

static vec v(double x, double y, double z) { return (vec){x, y, z}; }
static vec add(vec a, vec b) { return v(a.x + b.x, a.y + b.y, a.z + b.z); }
static vec sub(vec a, vec b) { return v(a.x - b.x, a.y - b.y, a.z - b.z); }
static vec scale(vec a, double s) { return v(a.x * s, a.y * s, a.z * s); }
static vec mult(vec a, vec b) { return v(a.x * b.x, a.y * b.y, a.z * b.z); }
static double dot(vec a, vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static vec cross(vec a, vec b) { return v(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
static vec norm(vec a) { return scale(a, 1.0 / sqrt(dot(a, a))); }

typedef enum refl { DIFF, SPEC, REFR } refl;

typedef struct sphere {
    double rad;
    vec p, e, c;
    refl refl;
} sphere;

/* smallpt's scene, verbatim: radius, position, emission, colour, material. */
static const sphere spheres[] = {
    {1e5, {1e5 + 1, 40.8, 81.6}, {0, 0, 0}, {.75, .25, .25}, DIFF},   /* left */
    {1e5, {-1e5 + 99, 40.8, 81.6}, {0, 0, 0}, {.25, .25, .75}, DIFF}, /* right */
    {1e5, {50, 40.8, 1e5}, {0, 0, 0}, {.75, .75, .75}, DIFF},         /* back */
    {1e5, {50, 40.8, -1e5 + 170}, {0, 0, 0}, {0, 0, 0}, DIFF},        /* front */
    {1e5, {50, 1e5, 81.6}, {0, 0, 0}, {.75, .75, .75}, DIFF},         /* bottom */
    {1e5, {50, -1e5 + 81.6, 81.6}, {0, 0, 0}, {.75, .75, .75}, DIFF}, /* top */
    {16.5, {27, 16.5, 47}, {0, 0, 0}, {.999, .999, .999}, SPEC},      /* mirror */
    {16.5, {73, 16.5, 78}, {0, 0, 0}, {.999, .999, .999}, REFR},      /* glass */
    {600, {50, 681.6 - .27, 81.6}, {12, 12, 12}, {0, 0, 0}, DIFF},    /* light */
};
#define SPHERE_COUNT ((int)(sizeof spheres / sizeof spheres[0]))

typedef struct rng {
    uint64_t state;
} rng;

static double uniform(rng *r)
{
    uint64_t z = (r->state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1p-53;
}

static double sphere_intersect(const sphere *s, vec o, vec d)
{
    vec op = sub(s->p, o);
    double t, eps = 1e-4, b = dot(op, d), det = b * b - dot(op, op) + s->rad * s->rad;
    if (det < 0)
        return 0;
    det = sqrt(det);
    return (t = b - det) > eps ? t : ((t = b + det) > eps ? t : 0);
}

static int intersect(vec o, vec d, double *t, int *id)
{
    double inf = *t = 1e20;
    for (int i = SPHERE_COUNT; i--;) {
        double di = sphere_intersect(&spheres[i], o, d);
        if (di != 0.0 && di < *t) {
            *t = di;
            *id = i;
        }
    }
    return *t < inf;
}

static vec radiance(vec o, vec d, int depth, rng *r)
{
    double t;
    int id = 0;
    if (!intersect(o, d, &t, &id))
        return v(0, 0, 0);
    const sphere *obj = &spheres[id];
    vec x = add(o, scale(d, t)), n = norm(sub(x, obj->p));
    vec nl = dot(n, d) < 0 ? n : scale(n, -1), f = obj->c;
    double p = f.x > f.y && f.x > f.z ? f.x : f.y > f.z ? f.y : f.z;
    if (++depth > 5) {
        if (uniform(r) < p)
            f = scale(f, 1 / p);
        else
            return obj->e;
    }
    if (obj->refl == DIFF) {
        double r1 = 2 * M_PI * uniform(r), r2 = uniform(r), r2s = sqrt(r2);
        vec w = nl, u = norm(cross(fabs(w.x) > .1 ? v(0, 1, 0) : v(1, 0, 0), w)), vv = cross(w, u);
        vec dd = norm(add(add(scale(u, cos(r1) * r2s), scale(vv, sin(r1) * r2s)), scale(w, sqrt(1 - r2))));
        return add(obj->e, mult(f, radiance(x, dd, depth, r)));
    }
    vec reflected = sub(d, scale(n, 2 * dot(n, d)));
    if (obj->refl == SPEC)
        return add(obj->e, mult(f, radiance(x, reflected, depth, r)));
    int into = dot(n, nl) > 0;
    double nc = 1, nt = 1.5, nnt = into ? nc / nt : nt / nc, ddn = dot(d, nl), cos2t;
    if ((cos2t = 1 - nnt * nnt * (1 - ddn * ddn)) < 0)
        return add(obj->e, mult(f, radiance(x, reflected, depth, r)));
    vec tdir = norm(sub(scale(d, nnt), scale(n, (into ? 1 : -1) * (ddn * nnt + sqrt(cos2t)))));
    double a = nt - nc, b = nt + nc, R0 = a * a / (b * b), c = 1 - (into ? -ddn : dot(tdir, n));
    double Re = R0 + (1 - R0) * c * c * c * c * c, Tr = 1 - Re, P = .25 + .5 * Re, RP = Re / P,
           TP = Tr / (1 - P);
    vec in;
    if (depth > 2)
        in = uniform(r) < P ? scale(radiance(x, reflected, depth, r), RP)
                            : scale(radiance(x, tdir, depth, r), TP);
    else
        in = add(scale(radiance(x, reflected, depth, r), Re), scale(radiance(x, tdir, depth, r), Tr));
    return add(obj->e, mult(f, in));
}

/* smallpt's camera: cx spans the width with the same scale per pixel as cy,
 * |cy| = .5135 spans the height, and d's component along cam.d is 1.
 * smallpt writes Ray(cam.o + d*140, d.norm()), and its norm() normalises d
 * in place; GCC evaluates the second argument first, so the smallpt that
 * made the published images starts its rays on the sphere of radius 140
 * around cam.o (at distance 140 along each ray), not on a plane. */
static void camera(int w, int h, double sx, double sy, vec *origin, vec *direction)
{
    vec cam_o = v(50, 52, 295.6), cam_d = norm(v(0, -0.042612, -1));
    vec cx = v(w * .5135 / h, 0, 0), cy = scale(norm(cross(cx, cam_d)), .5135);
    vec d = add(add(scale(cx, sx / w - .5), scale(cy, sy / h - .5)), cam_d);
    *direction = norm(d);
    *origin = add(cam_o, scale(*direction, 140));
}

void smallpt_camera_ray(int width, int height, double sx, double sy, double origin[3],
                        double direction[3])
{
    vec o, d;
    camera(width, height, sx, sy, &o, &d);
    origin[0] = o.x, origin[1] = o.y, origin[2] = o.z;
    direction[0] = d.x, direction[1] = d.y, direction[2] = d.z;
}

void smallpt_pixel(int width, int height, int x, int row, int samples, uint64_t seed,
                   double mean[3], double variance[3])
{
    int y = height - 1 - row; /* smallpt counts rows from the bottom */
    rng r = {seed * 0x2545f4914f6cdd1dull + (uint64_t)(y * width + x) * 0x9e3779b97f4a7c15ull};
    double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
    for (int sy = 0; sy < 2; sy++)
        for (int sx = 0; sx < 2; sx++)
            for (int s = 0; s < samples; s++) {
                double r1 = 2 * uniform(&r), dx = r1 < 1 ? sqrt(r1) - 1 : 1 - sqrt(2 - r1);
                double r2 = 2 * uniform(&r), dy = r2 < 1 ? sqrt(r2) - 1 : 1 - sqrt(2 - r2);
                vec o, d;
                camera(width, height, (sx + .5 + dx) / 2 + x, (sy + .5 + dy) / 2 + y, &o, &d);
                vec L = radiance(o, d, 0, &r);
                double c[3] = {L.x, L.y, L.z};
                for (int k = 0; k < 3; k++) {
                    sum[k] += c[k];
                    sum2[k] += c[k] * c[k];
                }
            }
    /* smallpt averages the four sub-pixel means, which with equal counts is
     * the mean of all 4·samples values. */
    double n = 4.0 * samples;
    for (int k = 0; k < 3; k++) {
        mean[k] = sum[k] / n;
        variance[k] = n > 1 ? fmax(0.0, sum2[k] / n - mean[k] * mean[k]) / (n - 1) : 0.0;
    }
}
