/* scene_geometry.c — the queries the integrators ask of a scene: nearest hit
 * and occlusion over spheres (a linear loop, or a BVH when there are many),
 * planes (always linear) and triangles (a BVH above a handful), the
 * shared-origin caches of camera and point-light rays, and building all of
 * it once per render. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../internal/mesh_tangents.h"
#include "../internal/motion.h"
#include "../internal/sampling.h"
#include "../internal/scene.h"
#include "../internal/shading.h"
#include "../internal/sphere.h"
#include "../internal/spheres_wide.h"
#include "../internal/traverse.h"
#include "../internal/triangle.h"

/* ------------------------------------------------------------ build */

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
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

/* Room for `count` triangle slots and TRIANGLE_PAD zeroed ones after
 * them: the four-triangle edge filter reads up to three slots past a leaf
 * (internal/triangle.h), also past the last one. */
static float *triangle_slots(size_t count)
{
    float *slots = malloc(sizeof(float) * TRIANGLE_STRIDE * (count + TRIANGLE_PAD));
    if (slots)
        memset(&slots[TRIANGLE_STRIDE * count], 0, sizeof(float) * TRIANGLE_STRIDE * TRIANGLE_PAD);
    return slots;
}

static void slot_set(float *slots, size_t slot, const float vertices[9], uint32_t triangle)
{
    memcpy(&slots[TRIANGLE_STRIDE * slot], vertices, 9 * sizeof(float));
    memcpy(&slots[TRIANGLE_STRIDE * slot + 9], &triangle, sizeof triangle);
}

/* Whether material m can cut a triangle out: alpha MASK with an alpha
 * texture, or with an alpha below the cutoff (everything cut). */
static bool material_cuts(const rt_scene *scene, int m)
{
    const rt_material *mat = &scene->materials[m];
    if (mat->alpha_mode != RT_ALPHA_MASK)
        return false;
    bool textured = mat->texture > 0 && mat->texture <= scene->texture_count &&
                    scene->textures[mat->texture - 1].alpha;
    return textured || !(mat->alpha >= mat->alpha_cutoff);
}

/* Gathers every still triangle's vertices in scene order (slot `at`,
 * scene triangle index `id`: the same when nothing moves). */
static rt_status gather_triangles(scene_geometry *g, const rt_scene *scene)
{
    size_t total = rt_scene_triangle_total(scene);
    g->tri_slots = triangle_slots(total);
    g->mesh_first = malloc(sizeof(uint32_t) * ((size_t)scene->mesh_count + 1));
    if (!g->tri_slots || !g->mesh_first)
        return RT_ERR_NOMEM;
    size_t at = 0;
    uint32_t id = 0;
    for (int i = 0; i < scene->triangle_count; i++, id++) {
        if (motion_moves(scene->triangles[i].velocity, &scene->camera))
            continue; /* in the motion set */
        float v[9];
        for (int k = 0; k < 3; k++) {
            const rt_vec3 p = scene->triangles[i].vertex[k];
            v[3 * k + 0] = (float)p.x;
            v[3 * k + 1] = (float)p.y;
            v[3 * k + 2] = (float)p.z;
        }
        slot_set(g->tri_slots, at++, v,
                 id | (material_cuts(scene, scene->triangles[i].material) ? SLOT_MASKED : 0));
    }
    for (int m = 0; m < scene->mesh_count; m++) {
        const rt_mesh *mesh = &scene->meshes[m];
        uint32_t masked = material_cuts(scene, mesh->material) ? SLOT_MASKED : 0;
        g->mesh_first[m] = id;
        if (motion_moves(mesh->velocity, &scene->camera)) {
            id += (uint32_t)mesh->triangle_count;
            continue;
        }
        const double origin[3] = {mesh->origin.x, mesh->origin.y, mesh->origin.z};
        for (int i = 0; i < mesh->triangle_count; i++, at++, id++) {
            float v[9];
            /* Every use of a vertex rounds the same sum the same way, so
             * triangles sharing it still share its floats (watertightness);
             * an origin of zero leaves the file's floats as they are. */
            for (int k = 0; k < 3; k++) {
                const float *p = &mesh->positions[3 * (size_t)mesh->indices[3 * (size_t)i + k]];
                for (int a = 0; a < 3; a++)
                    v[3 * k + a] = (float)(origin[a] + (double)p[a]);
            }
            slot_set(g->tri_slots, at, v, id | masked);
        }
    }
    g->triangle_count = (uint32_t)at;
    if (at < total) /* the padding after the last still slot */
        memset(&g->tri_slots[TRIANGLE_STRIDE * at], 0, sizeof(float) * TRIANGLE_STRIDE * TRIANGLE_PAD);
    return RT_OK;
}

/* Tangents for every normal-mapped mesh with uvs that has none. */
static rt_status compute_tangents(scene_geometry *g, const rt_scene *scene)
{
    for (int m = 0; m < scene->mesh_count; m++) {
        const rt_mesh *mesh = &scene->meshes[m];
        const rt_material *mat = &scene->materials[mesh->material];
        if (mesh->tangents || !mesh->uvs || mat->normal_texture <= 0 ||
            mat->normal_texture > scene->texture_count)
            continue;
        if (!g->computed_tangents &&
            !(g->computed_tangents = calloc((size_t)scene->mesh_count, sizeof *g->computed_tangents)))
            return RT_ERR_NOMEM;
        g->computed_tangent_count = scene->mesh_count;
        if (!(g->computed_tangents[m] = mesh_tangents_compute(mesh)))
            return RT_ERR_NOMEM;
    }
    return RT_OK;
}

bool geometry_width_available(int width)
{
    switch (width) {
    case 2:
        return true;
#ifdef __SSE2__
    case 4:
        return true;
#endif
#if defined(__x86_64__) && defined(__GNUC__)
    case 8:
        return traverse8_compiled() && __builtin_cpu_supports("avx2");
#endif
    default:
        return false;
    }
}

/* The wide-node width of a build (0: the binary nodes): the one asked
 * for, or the widest this CPU runs. */
static int build_width(int asked)
{
    if (asked == 2)
        return 0;
    if (asked)
        return asked;
    return geometry_width_available(8) ? 8 : geometry_width_available(4) ? 4 : 0;
}

/* Puts the triangles in the tree's leaf order and makes its wide form. */
static rt_status build_triangle_tree(scene_geometry *g, int threads, int width)
{
    uint32_t n = g->triangle_count;
    bvh_box *boxes = malloc(sizeof *boxes * n);
    if (!boxes)
        return RT_ERR_NOMEM;
    for (uint32_t i = 0; i < n; i++)
        boxes[i] = triangle_box(slot_vertices(g, i));
    rt_status status = bvh_build(&g->triangle_tree, boxes, n, threads);
    free(boxes);
    if (status != RT_OK)
        return status;
    float *sorted = triangle_slots(n);
    if (!sorted)
        return RT_ERR_NOMEM;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t p = g->triangle_tree.order[i];
        memcpy(&sorted[TRIANGLE_STRIDE * (size_t)i], slot_vertices(g, p), TRIANGLE_STRIDE * sizeof(float));
    }
    free(g->tri_slots);
    g->tri_slots = sorted;
    g->triangle_bvh = true;
    /* The wide nodes replace the binary ones, all but the root's box. */
    g->triangle_root = g->triangle_tree.nodes[0];
    if (width && g->triangle_root.count == 0) {
        if (!(g->triangle_nodes = bvh_wide_make(&g->triangle_tree, width, &g->triangle_node_count)))
            return RT_ERR_NOMEM;
        g->triangle_width = width;
        free(g->triangle_tree.nodes);
        g->triangle_tree.nodes = NULL;
    }
    return RT_OK;
}

static rt_status build_sphere_tree(scene_geometry *g, int threads)
{
    bvh_box *boxes = malloc(sizeof *boxes * (size_t)g->sphere_count);
    if (!boxes)
        return RT_ERR_NOMEM;
    for (int i = 0; i < g->sphere_count; i++)
        boxes[i] = bvh_sphere_box(&g->spheres[i]);
    rt_status status = bvh_build(&g->sphere_tree, boxes, (uint32_t)g->sphere_count, threads);
    free(boxes);
    g->sphere_bvh = status == RT_OK;
    return status;
}

/* The linear loop's spheres in lanes, when there is no sphere tree; NULL
 * (the scalar loop) if memory runs out. */
static void build_sphere_lanes(scene_geometry *g)
{
    g->sphere_lanes = NULL;
    if (!g->sphere_bvh && g->sphere_count > 0)
        g->sphere_lanes = sphere_lanes_build(g->spheres, g->sphere_count);
}

rt_status scene_geometry_rebuild_spheres(scene_geometry *g, int threads)
{
    g->sphere_tree = (bvh){0};
    g->sphere_bvh = false; /* the linear loop is right whatever happens next */
    g->sphere_lanes = NULL; /* the previous ones are their owner's, as the tree */
    if (g->sphere_object) /* some spheres move: the still ones are kept as they were */
        return RT_OK;
    g->spheres = g->scene->spheres;
    g->sphere_count = g->scene->sphere_count;
    if (g->sphere_count < SPHERE_BVH_THRESHOLD) {
        build_sphere_lanes(g);
        return RT_OK;
    }
    return build_sphere_tree(g, threads < 1 ? 1 : threads);
}

void scene_geometry_free_spheres(scene_geometry *g)
{
    bvh_free(&g->sphere_tree);
    sphere_lanes_free(g->sphere_lanes);
    g->sphere_lanes = NULL;
}

rt_status scene_geometry_build(scene_geometry *g, const rt_scene *scene, int threads)
{
    return scene_geometry_build_with(g, scene, &(geometry_options){threads, 0, false});
}

rt_status scene_geometry_build_with(scene_geometry *g, const rt_scene *scene, const geometry_options *o)
{
    memset(g, 0, sizeof *g);
    int threads = o->threads < 1 ? 1 : o->threads;
    if (o->width && !geometry_width_available(o->width))
        return RT_ERR_INVALID;
    int width = build_width(o->width);
    g->scene = scene;
    g->spheres = scene->spheres;
    g->sphere_count = scene->sphere_count;
    g->planes = malloc(sizeof *g->planes * ((size_t)scene->plane_count + 1));
    rt_status status = g->planes ? gather_triangles(g, scene) : RT_ERR_NOMEM;
    if (status == RT_OK)
        status = compute_tangents(g, scene);
    for (int i = 0; status == RT_OK && i < scene->plane_count; i++)
        if (!motion_moves(scene->planes[i].velocity, &scene->camera))
            plane_prim_init(&g->planes[g->plane_count++], &scene->planes[i]);
    double start = seconds_now();
    if (status == RT_OK)
        status = motion_set_build(g, scene, threads);
    bool tree = g->triangle_count >= TRIANGLE_BVH_THRESHOLD || (o->force_triangle_tree && g->triangle_count);
    if (status == RT_OK && tree)
        status = build_triangle_tree(g, threads, width);
    if (status == RT_OK && g->sphere_count >= SPHERE_BVH_THRESHOLD)
        status = build_sphere_tree(g, threads);
    if (status == RT_OK)
        build_sphere_lanes(g);
    g->build_seconds = seconds_now() - start;
    if (status != RT_OK)
        scene_geometry_free(g);
    return status;
}

void scene_geometry_free(scene_geometry *g)
{
    free(g->planes);
    free(g->tri_slots);
    free(g->mesh_first);
    /* Not through g->scene: the render context frees its scene first. */
    for (int m = 0; m < g->computed_tangent_count; m++)
        free(g->computed_tangents[m]);
    free(g->computed_tangents);
    free(g->triangle_nodes);
    bvh_free(&g->triangle_tree);
    scene_geometry_free_spheres(g);
    motion_set_free(g);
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

typedef struct stack_entry {
    uint32_t node;
    double entry;
} stack_entry;

static void triangles_linear(const scene_geometry *g, const tri_ray *tr, double tmin, nearest *best)
{
    leaf_nearest(g, tr, 0, g->triangle_count, tmin, best);
}

/* Front to back: of two children the nearer entry is visited first, and a
 * node popped behind the nearest hit so far is skipped. */
static void triangles_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best)
{
    if (!g->triangle_bvh) {
        tri_ray tr = tri_ray_make(r);
        triangles_linear(g, &tr, tmin, best);
        return;
    }
    /* No test of the root's own box: the root node's boxes cost the same. */
    if (g->triangle_width == 8) {
        traverse8_nearest(g, r, tmin, best);
        return;
    }
#ifdef __SSE2__
    if (g->triangle_width == 4) {
        traverse4_nearest(g, r, tmin, best);
        return;
    }
#endif
    tri_ray tr = tri_ray_make(r);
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
            leaf_nearest(g, &tr, n->index, n->count, tmin, best);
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
    if (!g->triangle_bvh) {
        tri_ray tr = tri_ray_make(r);
        return leaf_occluded(g, &tr, 0, g->triangle_count, tmax);
    }
    if (g->triangle_width == 8)
        return traverse8_occluded(g, r, tmax);
#ifdef __SSE2__
    if (g->triangle_width == 4)
        return traverse4_occluded(g, r, tmax);
#endif
    tri_ray tr = tri_ray_make(r);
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
            if (leaf_occluded(g, &tr, n->index, n->count, tmax))
                return true;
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
        int first = 0; /* the scalar loop's, after the lanes' spheres */
        if (g->sphere_lanes) {
            g->sphere_lanes->kernels->nearest(g->sphere_lanes, r, tmin, best);
            first = g->sphere_lanes->count;
        }
        for (int i = first; i < g->sphere_count; i++) {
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
        int first = 0;
        if (g->sphere_lanes) {
            if (g->sphere_lanes->kernels->occluded(g->sphere_lanes, r, tmax))
                return true;
            first = g->sphere_lanes->count;
        }
        for (int i = first; i < g->sphere_count; i++)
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
    out->tangent = vec3_splat(0.0);
    out->handedness = 0.0;
    /* Spherical coordinates, for textured spheres only (an atan2 and an acos
     * cost a fifth of a lecture-1 frame): u around z, v from the pole. */
    const rt_material *m = &g->scene->materials[s->material];
    if (m->texture | m->metallic_roughness_texture | m->emission_texture) {
        out->u = 0.5 + atan2(out->normal.y, out->normal.x) / (2.0 * M_PI);
        out->v = 1.0 - acos(fmax(-1.0, fmin(1.0, out->normal.z))) / M_PI;
    } else {
        out->u = out->v = 0.0;
    }
}

/* The hot fill_sphere, unchanged, on a view of the geometry whose only
 * sphere is s; then the scene index. */
void geometry_fill_sphere(const scene_geometry *g, const rt_sphere *s, int object,
                          const rt_ray *r, double t, hit *out)
{
    scene_geometry view = *g;
    view.spheres = s;
    fill_sphere(&view, r, 0, t, out);
    out->object = out->primitive = object;
}

/* The hit of the triangle in leaf slot `slot`: its geometry from the slot,
 * its attributes from the single triangle or the mesh it came from, the
 * normal map (once, here: every query hands out a finished frame). */
static inline void triangle_fill(const scene_geometry *g, const float *v, uint32_t id,
                                 const tri_hit *th, hit *out)
{
    triangle_fill_hit(v, th, out);
    out->primitive = (int)id;
    const rt_scene *scene = g->scene;
    bool single = id < (uint32_t)scene->triangle_count;
    if (single) {
        triangle_attributes(&scene->triangles[id], th, out);
    } else {
        int m = geometry_mesh_of(g, id);
        mesh_triangle_attributes(&scene->meshes[m], geometry_mesh_tangents(g, m),
                                 id - g->mesh_first[m], th, out);
    }
    const rt_material *mat = &scene->materials[out->material];
    if (mat->normal_texture) {
        if (single)
            triangle_tangent(&scene->triangles[id], out);
        texture_normal_map(scene, mat, out);
    }
}

/* Out of line, as before triangle_fill had a second caller: inlined, it
 * would cost every sphere query registers. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void fill_triangle(const scene_geometry *g, uint32_t slot, const tri_hit *th, hit *out)
{
    triangle_fill(g, slot_vertices(g, slot), slot_triangle(g, slot), th, out);
}

void geometry_fill_triangle(const scene_geometry *g, const float *v, uint32_t id,
                            const tri_hit *th, hit *out)
{
    triangle_fill(g, v, id, th, out);
}

bool slot_cut_out(const scene_geometry *g, uint32_t slot, const tri_hit *th)
{
    return geometry_triangle_cut_out(g, slot_triangle(g, slot), th);
}

bool geometry_triangle_cut_out(const scene_geometry *g, uint32_t id, const tri_hit *th)
{
    const rt_scene *scene = g->scene;
    hit uv = {.u = 0.0, .v = 0.0};
    if (id < (uint32_t)scene->triangle_count) {
        triangle_attributes(&scene->triangles[id], th, &uv);
    } else {
        int m = geometry_mesh_of(g, id);
        uv.material = scene->meshes[m].material;
        mesh_triangle_uv(&scene->meshes[m], id - g->mesh_first[m], th, &uv.u, &uv.v);
    }
    const rt_material *mat = &scene->materials[uv.material];
    return material_alpha_at(scene, mat, uv.u, uv.v) < mat->alpha_cutoff;
}

static inline bool finish(const scene_geometry *g, const rt_ray *r, const nearest *best, hit *out)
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
        fill_triangle(g, best->index, &best->tri, out);
        return true;
    }
    return false;
}

/* The nearest still primitive's hit into *best. Each kind is tested only
 * when the scene has some: a mesh scene's rays, most of which miss the mesh
 * after a node or two, then pay for neither the sphere nor the plane
 * query's set-up. */
static inline void still_nearest(const scene_geometry *g, const rt_ray *r, double tmin,
                                 nearest *best)
{
    if (g->sphere_count > 0)
        spheres_nearest(g, r, tmin, best);
    if (g->plane_count > 0)
        planes_nearest(g, r, tmin, best);
    if (g->triangle_count > 0)
        triangles_nearest(g, r, tmin, best);
}

/* scene_intersect where something moves (g->motion): the still
 * primitives as below, then the moving ones at the ray's time; a still
 * sphere's hit names its scene index (the still ones are compacted). Out
 * of line, so that a still scene's query is today's with one test. */
#if defined(__GNUC__)
__attribute__((noinline, cold))
#endif
static bool intersect_moving(const scene_geometry *g, const rt_ray *r, double tmin, double tmax,
                             hit *out)
{
    nearest best = {tmax, -1, 0, {0, 0, 0, 0}};
    still_nearest(g, r, tmin, &best);
    motion_nearest(g, r, tmin, &best);
    out->time = r->time;
    if (best.kind == HIT_SPHERE) {
        geometry_fill_sphere(g, &g->spheres[best.index], g->sphere_object[best.index], r, best.t, out);
        return true;
    }
    if (best.kind >= NEAREST_MOVING_SPHERE)
        return motion_finish(g, r, &best, out);
    return finish(g, r, &best, out);
}

/* The still primitives (still_nearest), or intersect_moving. */
#if defined(__GNUC__)
__attribute__((noinline)) /* not into scene_intersect_cached's fallback: its registers stay few */
#endif
bool scene_intersect(const scene_geometry *g, const rt_ray *r, double tmin, double tmax, hit *out)
{
    if (g->motion)
        return intersect_moving(g, r, tmin, tmax, out);
    out->time = r->time; /* first: nothing holds it in a register through the loops */
    nearest best = {tmax, -1, 0, {0, 0, 0, 0}};
    still_nearest(g, r, tmin, &best);
    return finish(g, r, &best, out);
}

bool scene_occluded(const scene_geometry *g, const rt_ray *r, double tmax)
{
    return (g->sphere_count > 0 && spheres_occluded(g, r, tmax)) ||
           (g->plane_count > 0 && planes_occluded(g, r, tmax)) ||
           (g->triangle_count > 0 && triangles_occluded(g, r, tmax)) ||
           (g->motion && motion_occluded(g, r, tmax));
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
    out->time = r->time;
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
    rt_ray r = {cache->origin, direction, 0.0};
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
