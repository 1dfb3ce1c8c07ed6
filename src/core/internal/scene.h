/* scene.h — the scene's geometry as the integrators query it: the nearest
 * hit along a ray and shadow (any-hit) queries. Built once per render from
 * the plain rt_scene data by scene_geometry_build. */
#ifndef RT_SCENE_H
#define RT_SCENE_H

#include <stdbool.h>

#include <string.h>

#include "bvh.h"
#include "plane.h"
#include "triangle.h"

/* Below these counts a linear loop beats a BVH (docs/geometry.md has the
 * measurement); the smallpt-style scenes of a few spheres stay linear. */
#define SPHERE_BVH_THRESHOLD 48
#define TRIANGLE_BVH_THRESHOLD 4
#define TRIANGLE_PAD 3

typedef struct scene_geometry {
    const rt_scene *scene;
    const rt_sphere *spheres;
    int sphere_count;
    bool sphere_bvh; /* spheres in sphere_tree, else a linear loop */
    bvh sphere_tree;
    /* The linear loop's spheres laid out for SIMD (spheres_wide.h), owned
     * like sphere_tree; NULL with a sphere BVH or without SSE2 (the scalar
     * loop then runs). */
    struct sphere_lanes *sphere_lanes;
    plane_prim *planes; /* always a linear loop: they are unbounded */
    int plane_count;
    /* Triangles in leaf order (scene order without a tree), a slot of
     * TRIANGLE_STRIDE floats each (slot_vertices, slot_triangle), then
     * TRIANGLE_PAD zeroed slots. */
    float *tri_slots;
    uint32_t triangle_count;
    bool triangle_bvh;
    bvh triangle_tree;
    /* SSE2 builds traverse the tree's four-wide form (bvh_quad), or its
     * eight-wide one (bvh_oct) where the CPU has AVX2; the binary nodes are
     * then freed but for the root's box. triangle_width is 0 without them. */
    void *triangle_nodes;
    uint32_t triangle_node_count;
    int triangle_width;
    bvh_node triangle_root;
    uint32_t *mesh_first; /* triangle index of each mesh's first triangle */
    /* Per mesh, the tangents computed for a normal-mapped mesh the scene
     * gives none (mesh_tangents.c), owned; NULL when no mesh needed any. */
    float **computed_tangents;
    int computed_tangent_count; /* entries of computed_tangents (the mesh count) */
    /* The scene position of these coordinates' (0, 0, 0): the render
     * context builds the geometry from the scene rebased there (render_context.c). */
    rt_vec3 origin;
    double build_seconds; /* BVH construction, wall time */
    /* Motion blur (motion.h): NULL when nothing moves while the shutter is
     * open, and then nothing below is set. Otherwise the primitives that
     * move are there and not in the structures above: `spheres` is then
     * still_spheres, the still ones (so the origin caches and the tiles'
     * culling see still spheres only), sphere_object their scene indices. */
    struct motion_set *motion;
    rt_sphere *still_spheres;
    int *sphere_object;
} scene_geometry;

/* threads ≥ 1 build the BVHs (the result does not depend on it). */
rt_status scene_geometry_build(scene_geometry *g, const rt_scene *scene, int threads);

/* The vertices (nine floats) of the triangle in slot `slot`, and its scene
 * triangle index (single triangles first, then the meshes'). */
static inline const float *slot_vertices(const scene_geometry *g, uint32_t slot)
{
    return &g->tri_slots[TRIANGLE_STRIDE * (size_t)slot];
}

/* The top bit of a slot's index word marks a triangle whose material cuts
 * out (alpha MASK): only those pay for the alpha test (triangle_leaf.h).
 * Scene triangle indices stay below RT_MAX_TRIANGLES = 2^26. */
#define SLOT_MASKED 0x80000000u

static inline uint32_t slot_triangle(const scene_geometry *g, uint32_t slot)
{
    uint32_t id;
    memcpy(&id, &g->tri_slots[TRIANGLE_STRIDE * (size_t)slot + 9], sizeof id);
    return id & ~SLOT_MASKED;
}

/* The mesh holding scene triangle `id` (id past the single triangles). */
static inline int geometry_mesh_of(const scene_geometry *g, uint32_t id)
{
    int lo = 0, hi = g->scene->mesh_count - 1;
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (g->mesh_first[mid] <= id)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

/* The tangents a hit on mesh m interpolates: the mesh's, or computed. */
static inline const float *geometry_mesh_tangents(const scene_geometry *g, int m)
{
    const float *own = g->scene->meshes[m].tangents;
    return own || !g->computed_tangents ? own : g->computed_tangents[m];
}

/* scene_geometry_build with its choices made by the caller: the tests run
 * both traversal widths, and the threshold benchmark times the tree below
 * the count where the build would take it. */
typedef struct geometry_options {
    int threads;
    int width; /* 4 or 8 wide nodes, 2 the binary ones; 0: the widest available */
    bool force_triangle_tree;
} geometry_options;
rt_status scene_geometry_build_with(scene_geometry *g, const rt_scene *scene, const geometry_options *o);
/* Whether this build and this CPU traverse `width`-wide nodes. */
bool geometry_width_available(int width);
void scene_geometry_free(scene_geometry *g);
/* After spheres of g->scene moved or changed size (same count): a new tree
 * (or new lanes) for them, keeping the triangles'. The previous sphere tree
 * and lanes are left to their owner (not freed). On failure the spheres
 * fall back to the scalar linear loop, which is still right. */
rt_status scene_geometry_rebuild_spheres(scene_geometry *g, int threads);
/* Frees the sphere tree and lanes alone: a previous geometry's, replaced by
 * scene_geometry_rebuild_spheres in another. */
void scene_geometry_free_spheres(scene_geometry *g);

/* The hit of sphere s (scene index `object`), of the triangle whose
 * float vertices are v (scene triangle index id), for the motion set's
 * queries (motion.c); whether triangle id is cut out at th. */
void geometry_fill_sphere(const scene_geometry *g, const rt_sphere *s, int object,
                          const rt_ray *r, double t, hit *out);
void geometry_fill_triangle(const scene_geometry *g, const float *v, uint32_t id,
                            const tri_hit *th, hit *out);
bool geometry_triangle_cut_out(const scene_geometry *g, uint32_t id, const tri_hit *th);
/* Whether the geometry was built for this scene's shutter and motion (a
 * kept geometry must be rebuilt when the shutter opens or closes). */
bool scene_geometry_motion_matches(const scene_geometry *g, const rt_scene *scene);

/* Nearest hit in (tmin, tmax), tmin ≥ 0 (lecture 1: "the intersection
 * closest to the origin among all surfaces"). */
bool scene_intersect(const scene_geometry *g, const rt_ray *r, double tmin, double tmax, hit *out);

/* True if anything blocks the ray in (0, tmax). */
bool scene_occluded(const scene_geometry *g, const rt_ray *r, double tmax);

/* Per-sphere values for one fixed ray origin, shared by every ray that
 * starts there (sphere_origin in sphere.h). */
typedef struct origin_cache {
    rt_vec3 origin;
    struct sphere_origin *spheres; /* NULL when the spheres are in a BVH */
    struct sphere_cone *cones;     /* each sphere's cone seen from the origin */
} origin_cache;

rt_status origin_cache_build(origin_cache *cache, const scene_geometry *g, rt_vec3 origin);
void origin_cache_free(origin_cache *cache);

/* The spheres a group of rays from one origin can possibly hit, in any
 * order (render.c builds one per tile for camera rays, nearest first). */
typedef struct sphere_subset {
    const int *index;
    int count;
} sphere_subset;

/* scene_intersect and scene_occluded for rays from cache->origin; the
 * results are bit-identical to the uncached queries. Both are for a
 * geometry where nothing moves (g->motion NULL): they test the still
 * primitives only (the render context caches no camera then, and
 * point_light_visible takes scene_occluded). With `subset`, only
 * those spheres are tested: the caller guarantees the others cannot be hit. */
bool scene_intersect_cached(const scene_geometry *g, const origin_cache *cache,
                            const sphere_subset *subset, const rt_ray *r, double tmax, hit *out);
bool scene_occluded_cached(const scene_geometry *g, const origin_cache *cache, rt_vec3 direction,
                           double tmax);

#endif
