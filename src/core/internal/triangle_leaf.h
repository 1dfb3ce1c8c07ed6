/* triangle_leaf.h — what every traversal of the triangle BVH shares: the
 * nearest candidate so far, and the tests of a leaf's triangles (in slot
 * order, so any traversal that reaches a leaf decides as the linear loop
 * would). Inline: the traversals call them once per leaf. */
#ifndef RT_TRIANGLE_LEAF_H
#define RT_TRIANGLE_LEAF_H

#include "scene.h"
#include "triangle.h"

/* The nearest candidate found so far, of any kind. */
typedef struct nearest {
    double t;
    int kind;
    uint32_t index; /* sphere, plane, or triangle slot */
    tri_hit tri;
} nearest;

static inline void leaf_try(const scene_geometry *g, const tri_ray *tr, uint32_t i, double tmin,
                            nearest *best)
{
    const float *v = &g->tri_vertices[9 * (size_t)i];
    tri_hit h;
    if (triangle_intersect(tr, v, v + 3, v + 6, best->t, &h) && h.t > tmin) {
        best->t = h.t;
        best->kind = HIT_TRIANGLE;
        best->index = i;
        best->tri = h;
    }
}

/* Triangles in slot order, as the linear loop takes them; under SSE2 a
 * pair's edge test filters the full tests (same decisions, see
 * triangle_pair_edges). */
static inline void leaf_nearest(const scene_geometry *g, const tri_ray *tr, uint32_t first,
                                uint32_t count, double tmin, nearest *best)
{
    uint32_t i = first, end = first + count;
#ifdef __SSE2__
    for (; i + 1 < end; i += 2) {
        const float *v = &g->tri_vertices[9 * (size_t)i];
        int pass = triangle_pair_edges(tr, v, v + 9);
        if (pass & 1)
            leaf_try(g, tr, i, tmin, best);
        if (pass & 2)
            leaf_try(g, tr, i + 1, tmin, best);
    }
#endif
    for (; i < end; i++)
        leaf_try(g, tr, i, tmin, best);
}

static inline bool leaf_hits(const scene_geometry *g, const tri_ray *tr, uint32_t i, double tmax)
{
    const float *v = &g->tri_vertices[9 * (size_t)i];
    tri_hit h;
    return triangle_intersect(tr, v, v + 3, v + 6, tmax, &h);
}

static inline bool leaf_occluded(const scene_geometry *g, const tri_ray *tr, uint32_t first,
                                 uint32_t count, double tmax)
{
    uint32_t i = first, end = first + count;
#ifdef __SSE2__
    for (; i + 1 < end; i += 2) {
        const float *v = &g->tri_vertices[9 * (size_t)i];
        int pass = triangle_pair_edges(tr, v, v + 9);
        if (((pass & 1) && leaf_hits(g, tr, i, tmax)) || ((pass & 2) && leaf_hits(g, tr, i + 1, tmax)))
            return true;
    }
#endif
    for (; i < end; i++)
        if (leaf_hits(g, tr, i, tmax))
            return true;
    return false;
}

#ifdef __SSE2__
/* Every cache line of leaf slots [first, first + count). */
static inline void prefetch_triangles(const scene_geometry *g, uint32_t first, uint32_t count)
{
    const char *begin = (const char *)&g->tri_vertices[9 * (size_t)first];
    const char *end = (const char *)&g->tri_vertices[9 * ((size_t)first + count)] - 1;
    for (uintptr_t line = (uintptr_t)begin & ~(uintptr_t)63; line <= (uintptr_t)end; line += 64)
        _mm_prefetch((const char *)line, _MM_HINT_T0);
}
#endif

#endif
