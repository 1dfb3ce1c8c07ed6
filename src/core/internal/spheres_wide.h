/* spheres_wide.h — the linear sphere loop of a scene without a sphere BVH,
 * several spheres per instruction: the spheres in a structure-of-arrays
 * layout, tested two at a time with SSE2, which every x86-64 CPU runs, or
 * four at a time with AVX2 (compiled with -mavx2 on its own, used only
 * where the CPU has it, as the eight-wide triangle traversal is:
 * internal/traverse.h). The tests are sphere.h's, the same IEEE operations
 * in the same order (internal/spheres_wide_body.h says how the hit stays
 * the sequential loop's), so every image is the scalar loop's bit for bit. */
#ifndef RT_SPHERES_WIDE_H
#define RT_SPHERES_WIDE_H

#include "triangle_leaf.h"

/* The first `count` spheres of the geometry's `spheres` in blocks of four:
 * per block the centres' x, y and z, the radii and the squared radii
 * (radius · radius, as sphere.h rounds it), four doubles each, a block
 * 32-byte aligned; the last block's unused lanes are zero and never report
 * a hit. `count` is a multiple of the width (two, or four with AVX2) or,
 * with AVX2, one less: the one or two spheres after it, fewer than a
 * group, cost less in the scalar loop, which tests them after these at the
 * tmax these leave (the loop's order, so its hit). */
#define SPHERE_LANES 4
#define SPHERE_BLOCK (5 * SPHERE_LANES)
typedef struct sphere_kernels sphere_kernels;
typedef struct sphere_lanes {
    double *blocks;
    int count;
    const sphere_kernels *kernels; /* the widest loops this build and CPU run */
} sphere_lanes;

/* The layout of spheres[0 … count − 1], or of as many as fill groups; NULL
 * when that is none, when out of memory, or where there is no SSE2 (the
 * scalar loop then runs). */
sphere_lanes *sphere_lanes_build(const rt_sphere *spheres, int count);
void sphere_lanes_free(sphere_lanes *lanes);

/* A width's loops: the linear loop's nearest hit over the lanes' spheres
 * with tmax = best->t into *best (the loop of sphere_intersect, ties to the
 * lowest index), and its occlusion answer (sphere_blocks_segment over
 * 0 < t < tmax). */
struct sphere_kernels {
    void (*nearest)(const sphere_lanes *lanes, const rt_ray *r, double tmin, nearest *best);
    bool (*occluded)(const sphere_lanes *lanes, const rt_ray *r, double tmax);
};

/* The two-wide loops (spheres_wide.c) and the four-wide ones
 * (spheres_avx2.c), or NULL where the file was compiled without SSE2 or
 * AVX2: there is then nothing to call, rather than a stub. The four-wide
 * ones also need a CPU with AVX2 (sphere_lanes_build asks it). */
const sphere_kernels *spheres2_kernels(void);
const sphere_kernels *spheres4_kernels(void);

#endif
