/* traverse4.c — the four-wide traversals, one SSE slab test per plane for
 * four children (bvh_quad_hit, internal/bvh.h). */
#include "internal/traverse.h"

#ifdef __SSE2__
/* Bit k set when child k of the quad is an inner node (count 0). */
static inline int quad_inner_mask(const bvh_quad *q)
{
    __m128i count = _mm_load_si128((const __m128i *)q->count);
    return _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(count, _mm_setzero_si128())));
}

#define WIDE_W 4
typedef bvh_quad wide_node;
typedef quad_ray wide_ray;
#define wide_ray_make quad_ray_make
#define wide_hit bvh_quad_hit
#define wide_inner_mask quad_inner_mask
#define WIDE_NEAREST traverse4_nearest
#define WIDE_OCCLUDED traverse4_occluded
#include "internal/wide_traverse.h"
#endif
