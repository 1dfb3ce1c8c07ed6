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
 * single-precision SIMD slab test per plane (internal/wide_box.h: SSE for
 * four, AVX2 for eight). A child is an inner node (count 0: `index` is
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

/* The float box that contains the sphere: rounded outward, so it contains
 * every point of the sphere (and a sphere that meets another has a box that
 * meets the other's). */
bvh_box bvh_sphere_box(const rt_sphere *s);

/* Calls visit(context, i) for every primitive i whose box may overlap
 * `query` (closed boxes: touching counts; a leaf's primitives are visited
 * when the leaf's box overlaps), in tree order, until visit returns false,
 * and skips a whole subtree when skip (if not NULL) says its node's bounds
 * hold nothing the caller wants. False when a visit returned false. */
bool bvh_each_overlap(const bvh *b, const bvh_box *query, bool (*visit)(void *context, uint32_t i),
                      bool (*skip)(void *context, const float bounds[2][3]), void *context);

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

/* The wide box tests (internal/wide_box.h) run in single precision, one
 * SIMD register per plane for all of a node's children, and stay
 * conservative: the origin is rounded toward the entry plane for the entry
 * distances and away from it for the exit ones (so the rounding of the
 * origin only ever widens the slab), the subtraction, the float reciprocal
 * and the product then err by at most γ(4) = 4·2⁻²⁴ relative each way, and
 * the exit distance is widened by QUAD_WIDEN > (1+γ)/(1−γ) after clipping
 * to tmax, so a box the exact ray touches is never culled (for distances
 * above 2⁻¹⁰⁰, where float products stay normal). */
#define QUAD_WIDEN (1.0f + 0x1p-20f)

/* The float bound a traversal compares entry distances with: an entry
 * beyond it is beyond tmax. */
static inline float quad_limit(double tmax) { return (float)tmax * QUAD_WIDEN; }

#endif
