/* scene_geometry.c — the queries the integrators ask of a scene: nearest hit
 * and occlusion over spheres (a linear loop, or a BVH when there are many),
 * planes (always linear) and triangles (a BVH above a handful), the
 * shared-origin caches of camera and point-light rays, and building all of
 * it once per render. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "internal/sampling.h"
#include "internal/scene.h"
#include "internal/sphere.h"
#include "internal/triangle.h"

/* ------------------------------------------------------------ build */

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The float box that contains the sphere: rounded outward. */
static bvh_box sphere_box(const rt_sphere *s)
{
    const double c[3] = {s->center.x, s->center.y, s->center.z};
    bvh_box b;
    for (int a = 0; a < 3; a++) {
        b.lo[a] = nextafterf((float)(c[a] - s->radius), -INFINITY);
        b.hi[a] = nextafterf((float)(c[a] + s->radius), INFINITY);
    }
    return b;
}

static bvh_box triangle_box(const float *v)
{
    bvh_box b;
    for (int a = 0; a < 3; a++) {
        b.lo[a] = fminf(v[a], fminf(v[3 + a], v[6 + a]));
        b.hi[a] = fmaxf(v[a], fmaxf(v[3 + a], v[6 + a]));
    }
    return b;
}

/* Gathers every triangle's vertices in scene order. */
static rt_status gather_triangles(scene_geometry *g, const rt_scene *scene)
{
    size_t total = rt_scene_triangle_total(scene);
    g->triangle_count = (uint32_t)total;
    g->tri_vertices = malloc(sizeof(float) * 9 * (total + 1));
    g->tri_ids = malloc(sizeof(uint32_t) * (total + 1));
    g->mesh_first = malloc(sizeof(uint32_t) * ((size_t)scene->mesh_count + 1));
    if (!g->tri_vertices || !g->tri_ids || !g->mesh_first)
        return RT_ERR_NOMEM;
    size_t at = 0;
    for (int i = 0; i < scene->triangle_count; i++, at++)
        for (int k = 0; k < 3; k++) {
            const rt_vec3 p = scene->triangles[i].vertex[k];
            g->tri_vertices[9 * at + 3 * k + 0] = (float)p.x;
            g->tri_vertices[9 * at + 3 * k + 1] = (float)p.y;
            g->tri_vertices[9 * at + 3 * k + 2] = (float)p.z;
        }
    for (int m = 0; m < scene->mesh_count; m++) {
        const rt_mesh *mesh = &scene->meshes[m];
        g->mesh_first[m] = (uint32_t)at;
        for (int i = 0; i < mesh->triangle_count; i++, at++)
            for (int k = 0; k < 3; k++)
                memcpy(&g->tri_vertices[9 * at + 3 * k],
                       &mesh->positions[3 * (size_t)mesh->indices[3 * (size_t)i + k]], 3 * sizeof(float));
    }
    for (size_t i = 0; i < total; i++)
        g->tri_ids[i] = (uint32_t)i;
    return RT_OK;
}

/* Puts the triangles in the tree's leaf order. */
static rt_status build_triangle_tree(scene_geometry *g, int threads)
{
    uint32_t n = g->triangle_count;
    bvh_box *boxes = malloc(sizeof *boxes * n);
    if (!boxes)
        return RT_ERR_NOMEM;
    for (uint32_t i = 0; i < n; i++)
        boxes[i] = triangle_box(&g->tri_vertices[9 * (size_t)i]);
    rt_status status = bvh_build(&g->triangle_tree, boxes, n, threads);
    free(boxes);
    if (status != RT_OK)
        return status;
    float *sorted = malloc(sizeof(float) * 9 * ((size_t)n + 1));
    if (!sorted)
        return RT_ERR_NOMEM;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t p = g->triangle_tree.order[i];
        memcpy(&sorted[9 * (size_t)i], &g->tri_vertices[9 * (size_t)p], 9 * sizeof(float));
        g->tri_ids[i] = p;
    }
    free(g->tri_vertices);
    g->tri_vertices = sorted;
    g->triangle_bvh = true;
#ifdef __SSE2__
    /* The quads replace the binary nodes, all but the root's box. */
    g->triangle_root = g->triangle_tree.nodes[0];
    if (g->triangle_root.count == 0) {
        if (!(g->triangle_quads = bvh_quads_make(&g->triangle_tree, &g->triangle_quad_count)))
            return RT_ERR_NOMEM;
        free(g->triangle_tree.nodes);
        g->triangle_tree.nodes = NULL;
    }
#endif
    return RT_OK;
}

static rt_status build_sphere_tree(scene_geometry *g, int threads)
{
    bvh_box *boxes = malloc(sizeof *boxes * (size_t)g->sphere_count);
    if (!boxes)
        return RT_ERR_NOMEM;
    for (int i = 0; i < g->sphere_count; i++)
        boxes[i] = sphere_box(&g->spheres[i]);
    rt_status status = bvh_build(&g->sphere_tree, boxes, (uint32_t)g->sphere_count, threads);
    free(boxes);
    g->sphere_bvh = status == RT_OK;
    return status;
}

rt_status scene_geometry_build(scene_geometry *g, const rt_scene *scene, int threads)
{
    memset(g, 0, sizeof *g);
    g->scene = scene;
    g->spheres = scene->spheres;
    g->sphere_count = scene->sphere_count;
    g->plane_count = scene->plane_count;
    g->planes = malloc(sizeof *g->planes * ((size_t)scene->plane_count + 1));
    rt_status status = g->planes ? gather_triangles(g, scene) : RT_ERR_NOMEM;
    for (int i = 0; status == RT_OK && i < scene->plane_count; i++)
        plane_prim_init(&g->planes[i], &scene->planes[i]);
    double start = seconds_now();
    if (status == RT_OK && g->triangle_count >= TRIANGLE_BVH_THRESHOLD)
        status = build_triangle_tree(g, threads < 1 ? 1 : threads);
    if (status == RT_OK && g->sphere_count >= SPHERE_BVH_THRESHOLD)
        status = build_sphere_tree(g, threads < 1 ? 1 : threads);
    g->build_seconds = seconds_now() - start;
    if (status != RT_OK)
        scene_geometry_free(g);
    return status;
}

void scene_geometry_free(scene_geometry *g)
{
    free(g->planes);
    free(g->tri_vertices);
    free(g->tri_ids);
    free(g->mesh_first);
    free(g->triangle_quads);
    bvh_free(&g->triangle_tree);
    bvh_free(&g->sphere_tree);
    memset(g, 0, sizeof *g);
}

/* ------------------------------------------------------------ queries */

/* The next double above x ≥ 0: nextafter(x, ∞) without the libm call
 * (∞ stays ∞). */
static inline double next_up(double x)
{
    if (!(x < INFINITY))
        return x;
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    bits = x == 0.0 ? 1 : bits + 1;
    memcpy(&x, &bits, sizeof x);
    return x;
}

/* The nearest candidate found so far, of any kind. */
typedef struct nearest {
    double t;
    int kind;
    uint32_t index; /* sphere, plane, or triangle slot */
    tri_hit tri;
} nearest;

typedef struct stack_entry {
    uint32_t node;
    double entry;
} stack_entry;

static void triangles_linear(const scene_geometry *g, const tri_ray *tr, double tmin, nearest *best)
{
    for (uint32_t i = 0; i < g->triangle_count; i++) {
        const float *v = &g->tri_vertices[9 * (size_t)i];
        tri_hit h;
        if (triangle_intersect(tr, v, v + 3, v + 6, best->t, &h) && h.t > tmin) {
            best->t = h.t;
            best->kind = HIT_TRIANGLE;
            best->index = i;
            best->tri = h;
        }
    }
}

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

typedef struct quad_entry {
    uint32_t quad;
    float entry;
} quad_entry;

/* Bit k set when child k of the quad is an inner node (count 0). */
static inline int quad_inner_mask(const bvh_quad *q)
{
    __m128i count = _mm_load_si128((const __m128i *)q->count);
    return _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(count, _mm_setzero_si128())));
}

/* The quad traversal: four children tested at once; a hit leaf is
 * intersected at once (it may shorten the ray before its siblings are
 * entered), inner children are visited nearest first, and a node popped
 * behind the nearest hit so far is skipped. Entry distances are the quad
 * test's float lower bounds, compared with quad_limit(best->t). Of inner
 * children at the same entry distance the last is visited first; one hit
 * inner child (the common case) is entered without sorting. */
static void quads_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best)
{
    const bvh_quad *quads = g->triangle_quads;
    quad_ray qr = quad_ray_make(r);
    tri_ray tr; /* made at the first leaf: many rays reach none */
    bool have_tr = false;
    /* Rounded to nearest: within 2⁻²⁴ relative, which QUAD_WIDEN covers. */
    const float tmin_f = (float)tmin;
    float tmax_f = (float)best->t, limit = quad_limit(best->t);
    quad_entry stack[3 * BVH_STACK];
    int top = 0;
    uint32_t quad = 0;
    for (;;) {
        const bvh_quad *q = &quads[quad];
        float t[4];
        int mask = bvh_quad_hit(q, &qr, tmin_f, tmax_f, t);
        int inner_mask = quad_inner_mask(q);
        int inner = mask & inner_mask, leaf_mask = mask & ~inner_mask;
        if (leaf_mask) {
            /* The leaves' triangles are fetched while they are sorted;
             * they are then intersected nearest first. */
            quad_entry leaves[4];
            int leaf_count = 0;
            for (; leaf_mask; leaf_mask &= leaf_mask - 1) {
                int k = __builtin_ctz((unsigned)leaf_mask);
                prefetch_triangles(g, q->index[k], q->count[k]);
                int at = leaf_count++;
                while (at > 0 && leaves[at - 1].entry > t[k]) {
                    leaves[at] = leaves[at - 1];
                    at--;
                }
                leaves[at] = (quad_entry){(uint32_t)k, t[k]};
            }
            if (!have_tr) {
                tr = tri_ray_make(r);
                have_tr = true;
            }
            for (int l = 0; l < leaf_count; l++) {
                uint32_t k = leaves[l].quad;
                if (leaves[l].entry <= quad_limit(best->t))
                    leaf_nearest(g, &tr, q->index[k], q->count[k], tmin, best);
            }
            tmax_f = (float)best->t;
            limit = quad_limit(best->t);
        }
        if (inner && !(inner & (inner - 1))) {
            int k = __builtin_ctz((unsigned)inner);
            if (t[k] <= limit) {
                quad = q->index[k];
                continue;
            }
        } else if (inner) {
            /* Insertion by entry distance, farthest first; the nearest is
             * entered, the others pushed. */
            quad_entry sorted[4];
            int n = 0;
            for (; inner; inner &= inner - 1) {
                int k = __builtin_ctz((unsigned)inner);
                int at = n++;
                while (at > 0 && sorted[at - 1].entry < t[k]) {
                    sorted[at] = sorted[at - 1];
                    at--;
                }
                sorted[at] = (quad_entry){q->index[k], t[k]};
            }
            /* The pushed children are fetched (both cache lines) while the
             * nearest one's subtree is traversed; that one is loaded at once. */
            for (int k = 0; k + 1 < n; k++)
                if (sorted[k].entry <= limit) {
                    const char *child = (const char *)&quads[sorted[k].quad];
                    _mm_prefetch(child, _MM_HINT_T0);
                    _mm_prefetch(child + 64, _MM_HINT_T0);
                    stack[top++] = sorted[k];
                }
            if (sorted[n - 1].entry <= limit) {
                quad = sorted[n - 1].quad;
                continue;
            }
        }
        do {
            if (top == 0)
                return;
            top--;
        } while (stack[top].entry > limit);
        quad = stack[top].quad;
    }
}

static bool quads_occluded(const scene_geometry *g, const rt_ray *r, double tmax)
{
    const bvh_quad *quads = g->triangle_quads;
    quad_ray qr = quad_ray_make(r);
    tri_ray tr;
    bool have_tr = false;
    const float tmax_f = (float)tmax;
    uint32_t stack[3 * BVH_STACK];
    int top = 0;
    uint32_t quad = 0;
    for (;;) {
        const bvh_quad *q = &quads[quad];
        float t[4];
        int mask = bvh_quad_hit(q, &qr, 0.0f, tmax_f, t);
        int inner_mask = quad_inner_mask(q);
        int leaves = mask & ~inner_mask;
        for (int m = leaves; m; m &= m - 1) {
            int k = __builtin_ctz((unsigned)m);
            prefetch_triangles(g, q->index[k], q->count[k]);
        }
        /* Pushed in child order, the last visited next; both cache lines
         * of each are fetched while the leaves are tested. */
        for (int m = mask & inner_mask; m; m &= m - 1) {
            uint32_t child = q->index[__builtin_ctz((unsigned)m)];
            _mm_prefetch((const char *)&quads[child], _MM_HINT_T0);
            _mm_prefetch((const char *)&quads[child] + 64, _MM_HINT_T0);
            stack[top++] = child;
        }
        if (leaves && !have_tr) {
            tr = tri_ray_make(r);
            have_tr = true;
        }
        for (; leaves; leaves &= leaves - 1) {
            int k = __builtin_ctz((unsigned)leaves);
            if (leaf_occluded(g, &tr, q->index[k], q->count[k], tmax))
                return true;
        }
        if (top == 0)
            return false;
        quad = stack[--top];
    }
}
#endif

/* Front to back: of two children the nearer entry is visited first, and a
 * node popped behind the nearest hit so far is skipped. */
static void triangles_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best)
{
#ifdef __SSE2__
    /* No test of the root's own box: the root quad's four boxes cost the same. */
    if (g->triangle_bvh && g->triangle_quads) {
        quads_nearest(g, r, tmin, best);
        return;
    }
#endif
    tri_ray tr = tri_ray_make(r);
    if (!g->triangle_bvh) {
        triangles_linear(g, &tr, tmin, best);
        return;
    }
    const bvh_node *nodes = g->triangle_tree.nodes;
    bvh_ray br = bvh_ray_make(r);
    stack_entry stack[BVH_STACK];
    int top = 0;
    double entry;
    if (!bvh_box_hit(nodes[0].bounds, &br, tmin, best->t, &entry))
        return;
    uint32_t node = 0;
    for (;;) {
        const bvh_node *n = &nodes[node];
        if (n->count > 0) {
            for (uint32_t i = n->index; i < n->index + n->count; i++) {
                const float *v = &g->tri_vertices[9 * (size_t)i];
                tri_hit h;
                if (triangle_intersect(&tr, v, v + 3, v + 6, best->t, &h) && h.t > tmin) {
                    best->t = h.t;
                    best->kind = HIT_TRIANGLE;
                    best->index = i;
                    best->tri = h;
                }
            }
        } else {
            uint32_t a = node + 1, b = n->index;
            double ta, tb;
            bool hit_a = bvh_box_hit(nodes[a].bounds, &br, tmin, best->t, &ta);
            bool hit_b = bvh_box_hit(nodes[b].bounds, &br, tmin, best->t, &tb);
            if (hit_a && hit_b) {
                if (tb < ta) {
                    stack[top++] = (stack_entry){a, ta};
                    node = b;
                } else {
                    stack[top++] = (stack_entry){b, tb};
                    node = a;
                }
                continue;
            }
            if (hit_a || hit_b) {
                node = hit_a ? a : b;
                continue;
            }
        }
        do {
            if (top == 0)
                return;
            top--;
        } while (stack[top].entry > best->t);
        node = stack[top].node;
    }
}

static bool triangles_occluded(const scene_geometry *g, const rt_ray *r, double tmax)
{
#ifdef __SSE2__
    if (g->triangle_bvh && g->triangle_quads)
        return quads_occluded(g, r, tmax);
#endif
    tri_ray tr = tri_ray_make(r);
    tri_hit h;
    if (!g->triangle_bvh) {
        for (uint32_t i = 0; i < g->triangle_count; i++) {
            const float *v = &g->tri_vertices[9 * (size_t)i];
            if (triangle_intersect(&tr, v, v + 3, v + 6, tmax, &h))
                return true;
        }
        return false;
    }
    bvh_ray br = bvh_ray_make(r);
    const bvh_node *nodes = g->triangle_tree.nodes;
    uint32_t stack[BVH_STACK];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const bvh_node *n = &nodes[stack[--top]];
        double entry;
        if (!bvh_box_hit(n->bounds, &br, 0.0, tmax, &entry))
            continue;
        if (n->count > 0) {
            for (uint32_t i = n->index; i < n->index + n->count; i++) {
                const float *v = &g->tri_vertices[9 * (size_t)i];
                if (triangle_intersect(&tr, v, v + 3, v + 6, tmax, &h))
                    return true;
            }
        } else {
            stack[top++] = n->index;
            stack[top++] = (uint32_t)(n - nodes) + 1;
        }
    }
    return false;
}

static void spheres_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best)
{
    if (!g->sphere_bvh) {
        for (int i = 0; i < g->sphere_count; i++) {
            double t;
            if (sphere_intersect(&g->spheres[i], r, tmin, best->t, &t))
                *best = (nearest){t, HIT_SPHERE, (uint32_t)i, {0, 0, 0, 0}};
        }
        return;
    }
    const bvh *tree = &g->sphere_tree;
    bvh_ray br = bvh_ray_make(r);
    stack_entry stack[BVH_STACK];
    int top = 0;
    stack[top++] = (stack_entry){0, tmin};
    while (top > 0) {
        stack_entry e = stack[--top];
        const bvh_node *n = &tree->nodes[e.node];
        double entry;
        if (e.entry > best->t || !bvh_box_hit(n->bounds, &br, tmin, best->t, &entry))
            continue;
        if (n->count > 0) {
            for (uint32_t i = n->index; i < n->index + n->count; i++) {
                double t;
                uint32_t s = tree->order[i];
                if (sphere_intersect(&g->spheres[s], r, tmin, best->t, &t))
                    *best = (nearest){t, HIT_SPHERE, s, {0, 0, 0, 0}};
            }
        } else {
            stack[top++] = (stack_entry){n->index, entry};
            stack[top++] = (stack_entry){e.node + 1, entry};
        }
    }
}

static bool spheres_occluded(const scene_geometry *g, const rt_ray *r, double tmax)
{
    if (!g->sphere_bvh) {
        for (int i = 0; i < g->sphere_count; i++)
            if (sphere_blocks_segment(&g->spheres[i], r, tmax))
                return true;
        return false;
    }
    const bvh *tree = &g->sphere_tree;
    bvh_ray br = bvh_ray_make(r);
    uint32_t stack[BVH_STACK];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const bvh_node *n = &tree->nodes[stack[--top]];
        double entry;
        if (!bvh_box_hit(n->bounds, &br, 0.0, tmax, &entry))
            continue;
        if (n->count > 0) {
            for (uint32_t i = n->index; i < n->index + n->count; i++)
                if (sphere_blocks_segment(&g->spheres[tree->order[i]], r, tmax))
                    return true;
        } else {
            stack[top++] = n->index;
            stack[top++] = (uint32_t)(n - tree->nodes) + 1;
        }
    }
    return false;
}

static void planes_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best)
{
    for (int i = 0; i < g->plane_count; i++) {
        double t;
        if (plane_intersect(&g->planes[i], r, tmin, best->t, &t))
            *best = (nearest){t, HIT_PLANE, (uint32_t)i, {0, 0, 0, 0}};
    }
}

static bool planes_occluded(const scene_geometry *g, const rt_ray *r, double tmax)
{
    double t;
    for (int i = 0; i < g->plane_count; i++)
        if (plane_intersect(&g->planes[i], r, 0.0, tmax, &t))
            return true;
    return false;
}

static void fill_sphere(const scene_geometry *g, const rt_ray *r, int index, double t, hit *out)
{
    const rt_sphere *s = &g->spheres[index];
    out->t = t;
    out->point = ray_at(r, t);
    out->scale = sphere_reproject(s, &out->point, &out->normal);
    out->shading = out->normal;
    out->material = s->material;
    out->object = index;
    out->kind = HIT_SPHERE;
    out->primitive = index;
    /* Spherical coordinates, for textured spheres only (an atan2 and an acos
     * cost a fifth of a lecture-1 frame): u around z, v from the pole. */
    if (g->scene->materials[s->material].texture) {
        out->u = 0.5 + atan2(out->normal.y, out->normal.x) / (2.0 * M_PI);
        out->v = 1.0 - acos(fmax(-1.0, fmin(1.0, out->normal.z))) / M_PI;
    } else {
        out->u = out->v = 0.0;
    }
}

static bool finish(const scene_geometry *g, const rt_ray *r, const nearest *best, hit *out)
{
    switch (best->kind) {
    case HIT_SPHERE:
        fill_sphere(g, r, (int)best->index, best->t, out);
        return true;
    case HIT_PLANE:
        plane_hit(&g->planes[best->index], r, best->t, out);
        out->primitive = (int)best->index;
        return true;
    case HIT_TRIANGLE:
        triangle_fill_hit(g, best->index, &best->tri, out);
        return true;
    }
    return false;
}

/* Each kind is tested only when the scene has some: a mesh scene's rays,
 * most of which miss the mesh after a node or two, then pay for neither the
 * sphere nor the plane query's set-up. */
bool scene_intersect(const scene_geometry *g, const rt_ray *r, double tmin, double tmax, hit *out)
{
    nearest best = {tmax, -1, 0, {0, 0, 0, 0}};
    if (g->sphere_count > 0)
        spheres_nearest(g, r, tmin, &best);
    if (g->plane_count > 0)
        planes_nearest(g, r, tmin, &best);
    if (g->triangle_count > 0)
        triangles_nearest(g, r, tmin, &best);
    return finish(g, r, &best, out);
}

bool scene_occluded(const scene_geometry *g, const rt_ray *r, double tmax)
{
    return (g->sphere_count > 0 && spheres_occluded(g, r, tmax)) ||
           (g->plane_count > 0 && planes_occluded(g, r, tmax)) ||
           (g->triangle_count > 0 && triangles_occluded(g, r, tmax));
}

rt_status origin_cache_build(origin_cache *cache, const scene_geometry *g, rt_vec3 origin)
{
    *cache = (origin_cache){.origin = origin};
    if (g->sphere_bvh)
        return RT_OK;
    cache->spheres = malloc(sizeof *cache->spheres * (size_t)(g->sphere_count + 1));
    cache->cones = malloc(sizeof *cache->cones * (size_t)(g->sphere_count + 1));
    if (!cache->spheres || !cache->cones) {
        origin_cache_free(cache);
        return RT_ERR_NOMEM;
    }
    for (int i = 0; i < g->sphere_count; i++) {
        cache->spheres[i] = sphere_origin_of(&g->spheres[i], origin);
        cache->cones[i] = sphere_cone_of(cache->spheres[i]);
    }
    return RT_OK;
}

void origin_cache_free(origin_cache *cache)
{
    free(cache->spheres);
    free(cache->cones);
    cache->spheres = NULL;
    cache->cones = NULL;
}

bool scene_intersect_cached(const scene_geometry *g, const origin_cache *cache,
                            const sphere_subset *subset, const rt_ray *r, double tmax, hit *out)
{
    if (!cache->spheres)
        return scene_intersect(g, r, 0.0, tmax, out);
    nearest best = {tmax, -1, UINT32_MAX, {0, 0, 0, 0}};
    int count = subset ? subset->count : g->sphere_count;
    for (int k = 0; k < count; k++) {
        uint32_t i = (uint32_t)(subset ? subset->index[k] : k);
        /* Whatever the subset's order, the hit of one loop in index order:
         * the nearest, and of equal ones the lowest index (t ≤ best.t wins
         * for a lower index than the best's, t < best.t otherwise). */
        double limit = i < best.index ? next_up(best.t) : best.t;
        double t;
        if (sphere_intersect_from(&g->spheres[i], cache->spheres[i], r->direction, 0.0, limit, &t))
            best = (nearest){t, HIT_SPHERE, i, {0, 0, 0, 0}};
    }
    if (g->plane_count > 0)
        planes_nearest(g, r, 0.0, &best);
    if (g->triangle_count > 0)
        triangles_nearest(g, r, 0.0, &best);
    return finish(g, r, &best, out);
}

bool scene_occluded_cached(const scene_geometry *g, const origin_cache *cache, rt_vec3 direction,
                           double tmax)
{
    rt_ray r = {cache->origin, direction};
    if (!cache->spheres)
        return scene_occluded(g, &r, tmax);
    /* The cone test first: from a point light inside a box of giant
     * spheres, it rejects most walls with one dot product. */
    for (int i = 0; i < g->sphere_count; i++)
        if (vec3_dot(direction, cache->cones[i].axis) >= cache->cones[i].cos_lowered &&
            sphere_blocks_segment_from(&g->spheres[i], cache->spheres[i], direction, tmax))
            return true;
    return (g->plane_count > 0 && planes_occluded(g, &r, tmax)) ||
           (g->triangle_count > 0 && triangles_occluded(g, &r, tmax));
}
