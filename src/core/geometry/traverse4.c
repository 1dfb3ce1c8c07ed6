/* traverse4.c — the four-wide traversals, one SSE slab test per plane for
 * four children (internal/wide_box.h). */
#include "../internal/traverse.h"

#ifdef __SSE2__
#define WIDE_W 4
#define WIDE_VEC __m128
#define WIDE_OP(name) _mm##name
typedef bvh_quad wide_node;

/* Lane `lane` of v in all four (one instruction, where shufps needs a copy). */
#define wide_splat(v, lane) _mm_castsi128_ps(_mm_shuffle_epi32(_mm_castps_si128(v), (lane) * 0x55))
#define wide_cmple _mm_cmple_ps

#include "../internal/wide_box.h"

/* Bit k set when child k of the quad is an inner node (count 0). */
static inline int wide_inner_mask(const bvh_quad *q)
{
    __m128i count = _mm_load_si128((const __m128i *)q->count);
    return _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(count, _mm_setzero_si128())));
}

#define WIDE_NEAREST traverse4_nearest
#define WIDE_OCCLUDED traverse4_occluded
#include "../internal/wide_traverse.h"

int traverse4_box_mask(const bvh_quad *node, const rt_ray *r, float tmin, float tmax, float entry[4])
{
    wide_ray w = wide_ray_make(r);
    return wide_hit(node, &w, tmin, tmax, entry);
}
#endif
