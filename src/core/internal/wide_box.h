/* wide_box.h — the box test of a W-wide BVH node (internal/bvh.h says why
 * it is conservative), written once for both widths. Not a header to
 * include anywhere: traverse4.c (W = 4, SSE) and traverse8.c (W = 8, AVX2)
 * each include it once, before internal/wide_traverse.h, after defining
 *
 *   WIDE_W                 the width, 4 or 8
 *   WIDE_VEC               its float register, __m128 or __m256
 *   WIDE_OP(name)          its form of a float intrinsic: _mm##name or _mm256##name
 *   wide_node              the node type, bvh_quad or bvh_oct
 *   wide_splat(v, a)       lane a of an SSE register in every lane of a WIDE_VEC
 *   wide_cmple(a, b)       the lanes where a ≤ b (false where either is NaN)
 *
 * and it defines wide_ray, wide_ray_make and wide_hit for the traversals. */
#include "bvh.h"

#include <emmintrin.h>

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
static inline __m128 axes_float(__m128d xy, __m128d z)
{
    return _mm_movelh_ps(_mm_cvtpd_ps(xy), _mm_cvtpd_ps(z));
}

static inline __m128 lanes_select(__m128 mask, __m128 a, __m128 b)
{
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

/* Lanes whose axis culls: |o| ≤ 2⁶⁴ and d ±0 or within [2⁻⁶⁴, 2⁶⁴] (NaN fails). */
static inline __m128d axis_culls(__m128d o, __m128d d)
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
    const __m128 f = axes_float(o_xy, o_z), d = axes_float(d_xy, d_z);
    const __m128 abs_f = _mm_andnot_ps(_mm_set1_ps(-0.0f), f);
    const __m128 pad = _mm_add_ps(_mm_mul_ps(abs_f, _mm_set1_ps(0x1p-23f)), _mm_set1_ps(0x1p-126f));
    __m128 below = _mm_sub_ps(f, pad), above = _mm_add_ps(f, pad);
    __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), d);
    /* The float conversion keeps d's sign, also for d that round to ±0. */
    __m128 negative = _mm_castsi128_ps(_mm_srai_epi32(_mm_castps_si128(d), 31));
    /* Of each double mask's lanes the low halves, one float lane per axis. */
    const __m128 culls = _mm_shuffle_ps(_mm_castpd_ps(axis_culls(o_xy, d_xy)),
                                        _mm_castpd_ps(axis_culls(o_z, d_z)),
                                        _MM_SHUFFLE(2, 0, 2, 0));
    if ((_mm_movemask_ps(culls) & 7) != 7) {
        /* An axis that does not cull: (lo − FLT_MAX)·∞ = −∞ and (hi +
         * FLT_MAX)·∞ = +∞ (or NaN, ignored): every box spans the axis, but
         * an empty slot's (+∞, −∞) box still gives +∞ and −∞, so a ray that
         * culls on no axis (a NaN direction) still skips empty slots. */
        below = lanes_select(culls, below, _mm_set1_ps(-FLT_MAX));
        above = lanes_select(culls, above, _mm_set1_ps(FLT_MAX));
        inv = lanes_select(culls, inv, _mm_set1_ps(INFINITY));
        negative = _mm_and_ps(culls, negative);
    }
    /* The entry plane's distance is made smaller by moving the origin away
     * from the ray's direction, the exit plane's larger. */
    *near_out = lanes_select(negative, below, above);
    *far_out = lanes_select(negative, above, below);
    *inv_out = inv;
    *signs = _mm_movemask_ps(negative);
}

/* The ray as the box test wants it: each axis's rounded origins and
 * reciprocal in every lane, and the byte offsets in a node's bounds of
 * each axis's entry and exit planes. */
typedef struct wide_ray {
    WIDE_VEC org_near[3], org_far[3], inv[3];
    intptr_t near[3], far[3];
} wide_ray;

/* The lanes are filled one by one, and the offsets written out (bounds[a][0]
 * is 8·W·a bytes in, bounds[a][1] 4·W more): GCC keeps loops of three in
 * memory. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline wide_ray wide_ray_make(const rt_ray *r)
{
    __m128 near, far, inv;
    int signs;
    wide_ray_setup(r, &near, &far, &inv, &signs);
    wide_ray w;
    w.org_near[0] = wide_splat(near, 0);
    w.org_near[1] = wide_splat(near, 1);
    w.org_near[2] = wide_splat(near, 2);
    w.org_far[0] = wide_splat(far, 0);
    w.org_far[1] = wide_splat(far, 1);
    w.org_far[2] = wide_splat(far, 2);
    w.inv[0] = wide_splat(inv, 0);
    w.inv[1] = wide_splat(inv, 1);
    w.inv[2] = wide_splat(inv, 2);
    const int plane = 4 * WIDE_W;
    w.near[0] = (signs & 1) * plane;
    w.near[1] = 2 * plane + ((signs >> 1) & 1) * plane;
    w.near[2] = 4 * plane + ((signs >> 2) & 1) * plane;
    w.far[0] = w.near[0] ^ plane;
    w.far[1] = w.near[1] ^ plane;
    w.far[2] = w.near[2] ^ plane;
    return w;
}

/* One axis: the entry and exit distances of every child, folded into the
 * running lo and hi. max and min return their second operand when the
 * first is NaN (SSE and AVX alike), which ignores NaN slabs as the scalar
 * test does. */
#define WIDE_SLAB(a)                                                                               \
    do {                                                                                           \
        WIDE_VEC near = WIDE_OP(_load_ps)((const float *)(b + r->near[a]));                        \
        WIDE_VEC far = WIDE_OP(_load_ps)((const float *)(b + r->far[a]));                          \
        WIDE_VEC t0 = WIDE_OP(_mul_ps)(WIDE_OP(_sub_ps)(near, r->org_near[a]), r->inv[a]);         \
        WIDE_VEC t1 = WIDE_OP(_mul_ps)(WIDE_OP(_sub_ps)(far, r->org_far[a]), r->inv[a]);           \
        lo = WIDE_OP(_max_ps)(t0, lo);                                                             \
        hi = WIDE_OP(_min_ps)(t1, hi);                                                             \
    } while (0)

/* bvh_box_hit for all W children at once: bit k of the result is set when
 * child k may overlap [tmin, tmax], entry[k] a lower bound (within γ) of
 * its entry distance. Unrolled by hand: GCC's -O2 keeps the loop and
 * reloads the offsets. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline int wide_hit(const wide_node *node, const wide_ray *r, float tmin, float tmax,
                           float entry[WIDE_W])
{
    const char *b = (const char *)node->bounds;
    WIDE_VEC lo = WIDE_OP(_set1_ps)(tmin), hi = WIDE_OP(_set1_ps)(tmax);
    WIDE_SLAB(0);
    WIDE_SLAB(1);
    WIDE_SLAB(2);
    hi = WIDE_OP(_mul_ps)(hi, WIDE_OP(_set1_ps)(QUAD_WIDEN));
    WIDE_OP(_storeu_ps)(entry, lo);
    return WIDE_OP(_movemask_ps)(wide_cmple(lo, hi));
}
#undef WIDE_SLAB
