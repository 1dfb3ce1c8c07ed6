/* traverse8.c — the eight-wide traversals: one AVX slab test per plane for
 * eight children, so a ray steps through fewer, shallower nodes than
 * four-wide. The Makefile compiles this file alone with -mavx2; nothing
 * here runs unless the CPU has AVX2 (scene_geometry_build checks), and
 * without the flag the file compiles to traverse8_compiled() = false. */
#include <stdlib.h>

#include "internal/traverse.h"

#ifdef __AVX2__
#include <immintrin.h>

/* bvh_quad_hit's ray, its lanes broadcast to eight. */
typedef struct oct_ray {
    __m256 org_near[3], org_far[3], inv[3];
    intptr_t near[3], far[3];
} oct_ray;

static inline __m256 lane_broadcast(__m128 v, int lane)
{
    return _mm256_permutevar8x32_ps(_mm256_castps128_ps256(v), _mm256_set1_epi32(lane));
}

/* The same per-axis values as quad_ray_make (wide_ray_setup), so the same
 * conservative bounds: only the width differs. */
__attribute__((always_inline)) static inline oct_ray oct_ray_make(const rt_ray *r)
{
    __m128 near, far, inv;
    int signs;
    wide_ray_setup(r, &near, &far, &inv, &signs);
    oct_ray o;
    WIDE_RAY_FILL(o, lane_broadcast, near, far, inv);
    wide_plane_offsets(signs, 8, o.near, o.far);
    return o;
}

/* bvh_quad_hit for eight children. */
__attribute__((always_inline)) static inline int bvh_oct_hit(const bvh_oct *node, const oct_ray *r,
                                                             float tmin, float tmax, float entry[8])
{
    const char *b = (const char *)node->bounds;
    __m256 lo = _mm256_set1_ps(tmin), hi = _mm256_set1_ps(tmax);
    WIDE_SLAB(__m256, _mm256, 0);
    WIDE_SLAB(__m256, _mm256, 1);
    WIDE_SLAB(__m256, _mm256, 2);
    hi = _mm256_mul_ps(hi, _mm256_set1_ps(QUAD_WIDEN));
    _mm256_storeu_ps(entry, lo);
    return _mm256_movemask_ps(_mm256_cmp_ps(lo, hi, _CMP_LE_OQ));
}

/* Bit k set when child k is an inner node (count 0). */
static inline int oct_inner_mask(const bvh_oct *node)
{
    __m256i count = _mm256_load_si256((const __m256i *)node->count);
    return _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(count, _mm256_setzero_si256())));
}

#define WIDE_W 8
typedef bvh_oct wide_node;
typedef oct_ray wide_ray;
#define wide_ray_make oct_ray_make
#define wide_hit bvh_oct_hit
#define wide_inner_mask oct_inner_mask
#define WIDE_NEAREST traverse8_nearest
#define WIDE_OCCLUDED traverse8_occluded
#include "internal/wide_traverse.h"

bool traverse8_compiled(void) { return true; }

int traverse8_box_mask(const bvh_oct *node, const rt_ray *r, float tmin, float tmax, float entry[8])
{
    oct_ray o = oct_ray_make(r);
    return bvh_oct_hit(node, &o, tmin, tmax, entry);
}

#else

bool traverse8_compiled(void) { return false; }

/* Never called: scene_geometry_build asks traverse8_compiled() first. */
void traverse8_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best)
{
    (void)g, (void)r, (void)tmin, (void)best;
    abort();
}

bool traverse8_occluded(const scene_geometry *g, const rt_ray *r, double tmax)
{
    (void)g, (void)r, (void)tmax;
    abort();
}

int traverse8_box_mask(const bvh_oct *node, const rt_ray *r, float tmin, float tmax, float entry[8])
{
    (void)node, (void)r, (void)tmin, (void)tmax, (void)entry;
    abort();
}
#endif
