/* bvh.h — a bounding volume hierarchy over boxes: binned-SAH build on all
 * cores, deterministic for any thread count, stored as 32-byte nodes in
 * depth-first order, and the slab test its traversals use. */
#ifndef RT_BVH_H
#define RT_BVH_H

#include <float.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "ray.h"

/* bounds[0] is the low corner, bounds[1] the high one. An inner node
 * (count == 0) has its first child right after it and its second at
 * `index`; a leaf holds primitives order[index .. index + count). */
typedef struct bvh_node {
    float bounds[2][3];
    uint32_t index;
    uint32_t count;
} bvh_node;

typedef struct bvh_box {
    float lo[3], hi[3];
} bvh_box;

typedef struct bvh {
    bvh_node *nodes;
    uint32_t node_count;
    uint32_t *order; /* primitive index of each leaf slot */
    uint32_t prim_count;
    int depth;       /* longest root-to-leaf path, in nodes */
} bvh;

#define BVH_MAX_LEAF 8
/* Deep enough for any tree: the build falls back to index-median splits
 * below depth BVH_SAH_DEPTH, which halve the count at every level. */
#define BVH_SAH_DEPTH 64
#define BVH_STACK (BVH_SAH_DEPTH + 40)

/* The traversal forms of the tree, four- and eight-wide: each node holds
 * the boxes of up to W children (bounds[axis][low/high][child]; an empty
 * slot has an inverted box that no ray enters), tested at once by one
 * single-precision SIMD slab test per plane (bvh_quad_hit with SSE,
 * bvh_oct_hit with AVX2). A child is an inner node (count 0: `index` is
 * its node) or a leaf of `count` primitives from order[index]. Collapsing
 * the binary tree this way halves (W = 4) or thirds (W = 8) the steps of a
 * traversal. 32·W bytes: two or four cache lines, 64-byte aligned. */
typedef struct bvh_quad {
    float bounds[3][2][4];
    uint32_t index[4];
    uint32_t count[4];
} bvh_quad;

typedef struct bvh_oct {
    float bounds[3][2][8];
    uint32_t index[8];
    uint32_t count[8];
} bvh_oct;

/* The W-wide nodes (W = 4 or 8) of a tree with at least one inner node,
 * the root's first, as an array of bvh_quad or bvh_oct; NULL when out of
 * memory. *count receives their number. Released with free(). */
void *bvh_wide_make(const bvh *b, int width, uint32_t *count);

/* Builds over `count` ≥ 1 boxes with `threads` ≥ 1 workers. */
rt_status bvh_build(bvh *b, const bvh_box *boxes, uint32_t count, int threads);
void bvh_free(bvh *b);

/* The ray as the slab test wants it: reciprocal direction and, per axis,
 * which corner the ray enters by. */
typedef struct bvh_ray {
    double origin[3];
    double inv[3];
    int sign[3];
} bvh_ray;

static inline bvh_ray bvh_ray_make(const rt_ray *r)
{
    bvh_ray br;
    const double d[3] = {r->direction.x, r->direction.y, r->direction.z};
    br.origin[0] = r->origin.x;
    br.origin[1] = r->origin.y;
    br.origin[2] = r->origin.z;
    for (int a = 0; a < 3; a++) {
        br.inv[a] = 1.0 / d[a];
        br.sign[a] = d[a] < 0.0 || (d[a] == 0.0 && signbit(d[a]));
    }
    return br;
}

/* Slab test (Kay–Kajiya, in Williams et al.'s sign-indexed form): true when
 * the ray's [tmin, tmax] overlaps the box, with *entry its entry distance.
 * A NaN slab (origin on a face of a box the ray runs parallel to) is
 * ignored, so the test errs toward overlap; the far distance is widened by
 * 1 + 2γ(3) so rounding never culls a box the ray touches (Ize 2013,
 * "Robust BVH Ray Traversal"). */
static inline bool bvh_box_hit(const float bounds[2][3], const bvh_ray *r, double tmin,
                               double tmax, double *entry)
{
    for (int a = 0; a < 3; a++) {
        double t0 = (bounds[r->sign[a]][a] - r->origin[a]) * r->inv[a];
        double t1 = (bounds[1 - r->sign[a]][a] - r->origin[a]) * r->inv[a] * (1.0 + 0x1p-50);
        tmin = t0 > tmin ? t0 : tmin;
        tmax = t1 < tmax ? t1 : tmax;
    }
    *entry = tmin;
    return tmin <= tmax;
}

#ifdef __SSE2__
#include <emmintrin.h>

/* The quad test runs in single precision, four children per SSE register,
 * and stays conservative: the origin is rounded toward the entry plane for
 * the entry distances and away from it for the exit ones (so the rounding
 * of the origin only ever widens the slab), the subtraction, the float
 * reciprocal and the product then err by at most γ(4) = 4·2⁻²⁴ relative
 * each way, and the exit distance is widened by QUAD_WIDEN > (1+γ)/(1−γ)
 * after clipping to tmax, so a box the exact ray touches is never culled
 * (for distances above 2⁻¹⁰⁰, where float products stay normal). */
#define QUAD_WIDEN (1.0f + 0x1p-20f)

typedef struct quad_ray {
    __m128 org_near[3], org_far[3], inv[3];
    /* Byte offsets in a quad's bounds of each axis's entry and exit planes. */
    intptr_t near[3], far[3];
} quad_ray;

/* The origin's coordinate f = (float)o is within half an ulp of o, and
 * |f|·2⁻²³ is at least an ulp of f, so f ± (|f|·2⁻²³ + 2⁻¹²⁶) rounds to a
 * float at or beyond o on that side (2⁻¹²⁶ covers o that round to zero or
 * to subnormals). The float reciprocal 1/(float)d carries two roundings;
 * with the subtraction and the product that is γ(4), still inside
 * QUAD_WIDEN. An axis with |o| > 2⁶⁴, or with a direction component d ≠ 0
 * outside [2⁻⁶⁴, 2⁶⁴], does not cull (there float products could leave the
 * normal range); d = ±0 gives an infinite reciprocal of the right sign, and
 * the NaN of 0·∞ for an origin on the plane is ignored by the test.
 *
 * The three axes are set up at once, one per SSE lane (x, y, z, and a
 * fourth that is never used), without a branch but for the rare axis that
 * does not cull: the per-axis scalar form cost a fifth of a coherent ray's
 * instructions, and most such rays miss the mesh after a node or two. The
 * lanes do the scalar form's operations, so the values are the same. */
static inline __m128 quad_float3(__m128d xy, __m128d z)
{
    return _mm_movelh_ps(_mm_cvtpd_ps(xy), _mm_cvtpd_ps(z));
}

static inline __m128 quad_select(__m128 mask, __m128 a, __m128 b)
{
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

/* Lane `lane` of v in all four (one instruction, where shufps needs a copy). */
#define QUAD_SPLAT(v, lane) _mm_castsi128_ps(_mm_shuffle_epi32(_mm_castps_si128(v), (lane) * 0x55))

/* Lanes whose axis culls: |o| ≤ 2⁶⁴ and d ±0 or within [2⁻⁶⁴, 2⁶⁴] (NaN fails). */
static inline __m128d quad_axis_culls(__m128d o, __m128d d)
{
    const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(INT64_MAX));
    const __m128d big = _mm_set1_pd(0x1p64), abs_d = _mm_and_pd(d, magnitude);
    return _mm_and_pd(_mm_cmple_pd(_mm_and_pd(o, magnitude), big),
                      _mm_or_pd(_mm_cmpeq_pd(d, _mm_setzero_pd()),
                                _mm_and_pd(_mm_cmpge_pd(abs_d, _mm_set1_pd(0x1p-64)),
                                           _mm_cmple_pd(abs_d, big))));
}

/* The per-axis values of the wide box tests, one SSE lane per axis: the
 * origin rounded toward the entry planes (near) and away from them (far),
 * the reciprocal direction, and in bit a of *signs whether axis a is
 * entered by its high plane. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void wide_ray_setup(const rt_ray *r, __m128 *near_out, __m128 *far_out, __m128 *inv_out,
                                  int *signs)
{
    /* z in both lanes, so the unused fourth lane is z too: zeroing the
     * upper lane (_mm_set_sd) compiles under AVX to a register vmovq form
     * that Valgrind 3.19 cannot decode. */
    const __m128d o_xy = _mm_set_pd(r->origin.y, r->origin.x), o_z = _mm_set1_pd(r->origin.z);
    const __m128d d_xy = _mm_set_pd(r->direction.y, r->direction.x);
    const __m128d d_z = _mm_set1_pd(r->direction.z);
    const __m128 f = quad_float3(o_xy, o_z), d = quad_float3(d_xy, d_z);
    const __m128 abs_f = _mm_andnot_ps(_mm_set1_ps(-0.0f), f);
    const __m128 pad = _mm_add_ps(_mm_mul_ps(abs_f, _mm_set1_ps(0x1p-23f)), _mm_set1_ps(0x1p-126f));
    __m128 below = _mm_sub_ps(f, pad), above = _mm_add_ps(f, pad);
    __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), d);
    /* The float conversion keeps d's sign, also for d that round to ±0. */
    __m128 negative = _mm_castsi128_ps(_mm_srai_epi32(_mm_castps_si128(d), 31));
    /* Of each double mask's lanes the low halves, one float lane per axis. */
    const __m128 culls = _mm_shuffle_ps(_mm_castpd_ps(quad_axis_culls(o_xy, d_xy)),
                                        _mm_castpd_ps(quad_axis_culls(o_z, d_z)),
                                        _MM_SHUFFLE(2, 0, 2, 0));
    if ((_mm_movemask_ps(culls) & 7) != 7) {
        /* An axis that does not cull: (lo − FLT_MAX)·∞ = −∞ and (hi +
         * FLT_MAX)·∞ = +∞ (or NaN, ignored): every box spans the axis, but
         * an empty slot's (+∞, −∞) box still gives +∞ and −∞, so a ray that
         * culls on no axis (a NaN direction) still skips empty slots. */
        below = quad_select(culls, below, _mm_set1_ps(-FLT_MAX));
        above = quad_select(culls, above, _mm_set1_ps(FLT_MAX));
        inv = quad_select(culls, inv, _mm_set1_ps(INFINITY));
        negative = _mm_and_ps(culls, negative);
    }
    /* The entry plane's distance is made smaller by moving the origin away
     * from the ray's direction, the exit plane's larger. */
    *near_out = quad_select(negative, below, above);
    *far_out = quad_select(negative, above, below);
    *inv_out = inv;
    *signs = _mm_movemask_ps(negative);
}

/* Byte offsets in a W-wide node's bounds of each axis's entry and exit
 * planes: bounds[a][0] is 8·W·a bytes in, bounds[a][1] 4·W more. */
static inline void wide_plane_offsets(int signs, int width, intptr_t near[3], intptr_t far[3])
{
    /* Written out: GCC keeps the loop of three. */
    near[0] = (signs & 1) * 4 * width;
    near[1] = 8 * width + ((signs >> 1) & 1) * 4 * width;
    near[2] = 16 * width + ((signs >> 2) & 1) * 4 * width;
    far[0] = near[0] ^ (4 * width);
    far[1] = near[1] ^ (4 * width);
    far[2] = near[2] ^ (4 * width);
}

/* Fills a wide ray (quad_ray, or traverse8.c's eight-wide one) from
 * wide_ray_setup's lanes; splat(v, a) broadcasts lane a of v to a register
 * of the width. Written out: GCC keeps a loop of three in memory. */
#define WIDE_RAY_FILL(w, splat, near, far, inv)                                                    \
    do {                                                                                           \
        (w).org_near[0] = splat(near, 0);                                                          \
        (w).org_near[1] = splat(near, 1);                                                          \
        (w).org_near[2] = splat(near, 2);                                                          \
        (w).org_far[0] = splat(far, 0);                                                            \
        (w).org_far[1] = splat(far, 1);                                                            \
        (w).org_far[2] = splat(far, 2);                                                            \
        (w).inv[0] = splat(inv, 0);                                                                \
        (w).inv[1] = splat(inv, 1);                                                                \
        (w).inv[2] = splat(inv, 2);                                                                \
    } while (0)

#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline quad_ray quad_ray_make(const rt_ray *r)
{
    __m128 near, far, inv;
    int signs;
    wide_ray_setup(r, &near, &far, &inv, &signs);
    quad_ray q;
    WIDE_RAY_FILL(q, QUAD_SPLAT, near, far, inv);
    wide_plane_offsets(signs, 4, q.near, q.far);
    return q;
}

/* One axis of a wide box test over the bounds at byte pointer b, for
 * `vec` __m128 with `op` _mm (four children) or __m256 with _mm256
 * (eight): the entry and exit distances of every child, folded into the
 * running lo and hi. max and min return their second operand when the
 * first is NaN (SSE and AVX alike), which ignores NaN slabs as the scalar
 * test does. */
#define WIDE_SLAB(vec, op, a)                                                                      \
    do {                                                                                           \
        vec near = op##_load_ps((const float *)(b + r->near[a]));                                  \
        vec far = op##_load_ps((const float *)(b + r->far[a]));                                    \
        vec t0 = op##_mul_ps(op##_sub_ps(near, r->org_near[a]), r->inv[a]);                        \
        vec t1 = op##_mul_ps(op##_sub_ps(far, r->org_far[a]), r->inv[a]);                          \
        lo = op##_max_ps(t0, lo);                                                                  \
        hi = op##_min_ps(t1, hi);                                                                  \
    } while (0)

/* bvh_box_hit for four children at once: bit k of the result is set when
 * child k may overlap [tmin, tmax], entry[k] a lower bound (within γ) of
 * its entry distance. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline int bvh_quad_hit(const bvh_quad *q, const quad_ray *r, float tmin, float tmax,
                               float entry[4])
{
    const char *b = (const char *)q->bounds;
    __m128 lo = _mm_set1_ps(tmin), hi = _mm_set1_ps(tmax);
    /* Unrolled by hand: GCC's -O2 keeps the loop and reloads the offsets. */
    WIDE_SLAB(__m128, _mm, 0);
    WIDE_SLAB(__m128, _mm, 1);
    WIDE_SLAB(__m128, _mm, 2);
    hi = _mm_mul_ps(hi, _mm_set1_ps(QUAD_WIDEN));
    _mm_storeu_ps(entry, lo);
    return _mm_movemask_ps(_mm_cmple_ps(lo, hi));
}

/* The float bound a traversal compares entry distances with: an entry
 * beyond it is beyond tmax. */
static inline float quad_limit(double tmax) { return (float)tmax * QUAD_WIDEN; }
#endif

#endif
