/* wide_traverse.h — the nearest-hit and any-hit traversals of a W-wide
 * triangle BVH, written once for both widths. Not a header to include
 * anywhere: traverse4.c (W = 4, SSE) and traverse8.c (W = 8, AVX2) each
 * include it once, after internal/wide_box.h (WIDE_W, wide_node, wide_ray,
 * wide_ray_make, wide_hit) and after defining
 *
 *   wide_inner_mask(n)     bit k set when child k of node n is an inner node
 *   WIDE_NEAREST, WIDE_OCCLUDED   the names the two functions get.
 *
 * Entry distances are the float box test's lower bounds, compared with
 * quad_limit(best->t); a box the exact ray touches is never culled
 * (internal/bvh.h), so the traversals find what the linear loop finds. */
#include "triangle_leaf.h"

typedef struct wide_entry {
    uint32_t node;
    float entry;
} wide_entry;

/* Every cache line of a node, fetched while another subtree is traversed. */
static inline void wide_prefetch(const wide_node *n)
{
    for (size_t line = 0; line < sizeof *n; line += 64)
        _mm_prefetch((const char *)n + line, _MM_HINT_T0);
}

/* A hit leaf is intersected at once (it may shorten the ray before its
 * siblings are entered), nearest leaf first; inner children are visited
 * nearest first, and a node popped behind the nearest hit so far is
 * skipped. Of inner children at the same entry distance the last is
 * visited first; one hit inner child (the common case) is entered without
 * sorting. The stack holds at most W − 1 entries per level. */
void WIDE_NEAREST(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best)
{
    const wide_node *nodes = g->triangle_nodes;
    wide_ray wr = wide_ray_make(r);
    tri_ray tr; /* made at the first leaf: many rays reach none */
    bool have_tr = false;
    /* Rounded to nearest: within 2⁻²⁴ relative, which QUAD_WIDEN covers. */
    const float tmin_f = (float)tmin;
    float tmax_f = (float)best->t, limit = quad_limit(best->t);
    wide_entry stack[(WIDE_W - 1) * BVH_STACK];
    int top = 0;
    uint32_t node = 0;
    for (;;) {
        const wide_node *n = &nodes[node];
        float t[WIDE_W];
        int mask = wide_hit(n, &wr, tmin_f, tmax_f, t);
        int inner_mask = wide_inner_mask(n);
        int inner = mask & inner_mask, leaf_mask = mask & ~inner_mask;
        if (leaf_mask) {
            /* The leaves' triangles are fetched while they are sorted;
             * they are then intersected nearest first. */
            wide_entry leaves[WIDE_W];
            int leaf_count = 0;
            for (; leaf_mask; leaf_mask &= leaf_mask - 1) {
                int k = __builtin_ctz((unsigned)leaf_mask);
                prefetch_triangles(g, n->index[k], n->count[k]);
                int at = leaf_count++;
                while (at > 0 && leaves[at - 1].entry > t[k]) {
                    leaves[at] = leaves[at - 1];
                    at--;
                }
                leaves[at] = (wide_entry){(uint32_t)k, t[k]};
            }
            if (!have_tr) {
                tr = tri_ray_make(r);
                have_tr = true;
            }
            for (int l = 0; l < leaf_count; l++) {
                uint32_t k = leaves[l].node;
                if (leaves[l].entry <= quad_limit(best->t))
                    leaf_nearest(g, &tr, n->index[k], n->count[k], tmin, best);
            }
            tmax_f = (float)best->t;
            limit = quad_limit(best->t);
        }
        if (inner && !(inner & (inner - 1))) {
            int k = __builtin_ctz((unsigned)inner);
            if (t[k] <= limit) {
                node = n->index[k];
                continue;
            }
        } else if (inner) {
            /* Insertion by entry distance, farthest first; the nearest is
             * entered, the others pushed. */
            wide_entry sorted[WIDE_W];
            int count = 0;
            for (; inner; inner &= inner - 1) {
                int k = __builtin_ctz((unsigned)inner);
                int at = count++;
                while (at > 0 && sorted[at - 1].entry < t[k]) {
                    sorted[at] = sorted[at - 1];
                    at--;
                }
                sorted[at] = (wide_entry){n->index[k], t[k]};
            }
            /* The pushed children are fetched while the nearest one's
             * subtree is traversed; that one is loaded at once. */
            for (int k = 0; k + 1 < count; k++)
                if (sorted[k].entry <= limit) {
                    wide_prefetch(&nodes[sorted[k].node]);
                    stack[top++] = sorted[k];
                }
            if (sorted[count - 1].entry <= limit) {
                node = sorted[count - 1].node;
                continue;
            }
        }
        do {
            if (top == 0)
                return;
            top--;
        } while (stack[top].entry > limit);
        node = stack[top].node;
    }
}

/* Any hit: children in child order, the last visited next, leaves tested
 * as soon as their node is. */
bool WIDE_OCCLUDED(const scene_geometry *g, const rt_ray *r, double tmax)
{
    const wide_node *nodes = g->triangle_nodes;
    wide_ray wr = wide_ray_make(r);
    tri_ray tr;
    bool have_tr = false;
    const float tmax_f = (float)tmax;
    uint32_t stack[(WIDE_W - 1) * BVH_STACK];
    int top = 0;
    uint32_t node = 0;
    for (;;) {
        const wide_node *n = &nodes[node];
        float t[WIDE_W];
        int mask = wide_hit(n, &wr, 0.0f, tmax_f, t);
        int inner_mask = wide_inner_mask(n);
        int leaves = mask & ~inner_mask;
        for (int m = leaves; m; m &= m - 1) {
            int k = __builtin_ctz((unsigned)m);
            prefetch_triangles(g, n->index[k], n->count[k]);
        }
        /* Every cache line of each pushed child is fetched while the leaves
         * are tested. */
        for (int m = mask & inner_mask; m; m &= m - 1) {
            uint32_t child = n->index[__builtin_ctz((unsigned)m)];
            wide_prefetch(&nodes[child]);
            stack[top++] = child;
        }
        if (leaves && !have_tr) {
            tr = tri_ray_make(r);
            have_tr = true;
        }
        for (; leaves; leaves &= leaves - 1) {
            int k = __builtin_ctz((unsigned)leaves);
            if (leaf_occluded(g, &tr, n->index[k], n->count[k], tmax))
                return true;
        }
        if (top == 0)
            return false;
        node = stack[--top];
    }
}
