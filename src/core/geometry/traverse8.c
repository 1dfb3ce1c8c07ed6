/* traverse8.c — the eight-wide traversals: one AVX slab test per plane for
 * eight children, so a ray steps through fewer, shallower nodes than
 * four-wide. The Makefile compiles this file alone with -mavx2; nothing
 * here runs unless the CPU has AVX2 (scene_geometry_build checks), and
 * without the flag the file compiles to traverse8_compiled() = false. */
#include <stdlib.h>

#include "../internal/traverse.h"

#ifdef __AVX2__
#include <immintrin.h>

#define WIDE_W 8
#define WIDE_VEC __m256
#define WIDE_OP(name) _mm256##name
typedef bvh_oct wide_node;

static inline __m256 wide_splat(__m128 v, int lane)
{
    return _mm256_permutevar8x32_ps(_mm256_castps128_ps256(v), _mm256_set1_epi32(lane));
}

static inline __m256 wide_cmple(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }

#include "../internal/wide_box.h"

/* Bit k set when child k is an inner node (count 0). */
static inline int wide_inner_mask(const bvh_oct *node)
{
    __m256i count = _mm256_load_si256((const __m256i *)node->count);
    return _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(count, _mm256_setzero_si256())));
}

#define WIDE_NEAREST traverse8_nearest
#define WIDE_OCCLUDED traverse8_occluded
#include "../internal/wide_traverse.h"

bool traverse8_compiled(void) { return true; }

int traverse8_box_mask(const bvh_oct *node, const rt_ray *r, float tmin, float tmax, float entry[8])
{
    wide_ray w = wide_ray_make(r);
    return wide_hit(node, &w, tmin, tmax, entry);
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
