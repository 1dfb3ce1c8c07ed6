/* triangle.c — what a triangle hit looks like to the integrators: point,
 * geometric and shading normals, texture coordinates, material. The
 * intersection test itself is inline in internal/triangle.h. */
#include "internal/scene.h"
#include "internal/triangle.h"

static rt_vec3 float3(const float *v) { return vec3(v[0], v[1], v[2]); }

static rt_vec3 interpolate(rt_vec3 a, rt_vec3 b, rt_vec3 c, const tri_hit *th)
{
    return vec3_add(vec3_add(vec3_scale(a, th->b0), vec3_scale(b, th->b1)), vec3_scale(c, th->b2));
}

/* The mesh holding scene triangle `id` (id past the single triangles). */
static int mesh_of(const scene_geometry *g, uint32_t id)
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

static void mesh_attributes(const scene_geometry *g, uint32_t id, const tri_hit *th, hit *out)
{
    const rt_scene *scene = g->scene;
    if (id < (uint32_t)scene->triangle_count) {
        const rt_triangle *tri = &scene->triangles[id];
        out->material = tri->material;
        out->u = tri->uv[0].u * th->b0 + tri->uv[1].u * th->b1 + tri->uv[2].u * th->b2;
        out->v = tri->uv[0].v * th->b0 + tri->uv[1].v * th->b1 + tri->uv[2].v * th->b2;
        return;
    }
    int m = mesh_of(g, id);
    const rt_mesh *mesh = &scene->meshes[m];
    const uint32_t *index = &mesh->indices[3 * (size_t)(id - g->mesh_first[m])];
    out->material = mesh->material;
    if (mesh->uvs) {
        const float *a = &mesh->uvs[2 * (size_t)index[0]], *b = &mesh->uvs[2 * (size_t)index[1]],
                    *c = &mesh->uvs[2 * (size_t)index[2]];
        out->u = a[0] * th->b0 + b[0] * th->b1 + c[0] * th->b2;
        out->v = a[1] * th->b0 + b[1] * th->b1 + c[1] * th->b2;
    }
    if (mesh->normals) {
        rt_vec3 n = interpolate(float3(&mesh->normals[3 * (size_t)index[0]]),
                                float3(&mesh->normals[3 * (size_t)index[1]]),
                                float3(&mesh->normals[3 * (size_t)index[2]]), th);
        double length = vec3_norm(n);
        if (length > 0.0 && isfinite(length)) {
            out->shading = vec3_scale(n, 1.0 / length);
            /* The vertex normals say which side is out (pbrt-v4 does the
             * same): the geometric normal follows them. */
            if (vec3_dot(out->shading, out->normal) < 0.0)
                out->normal = vec3_neg(out->normal);
        }
    }
}

void triangle_fill_hit(const scene_geometry *g, uint32_t slot, const tri_hit *th, hit *out)
{
    const float *v = slot_vertices(g, slot);
    rt_vec3 p0 = float3(v), p1 = float3(v + 3), p2 = float3(v + 6);
    out->t = th->t;
    out->point = interpolate(p0, p1, p2, th);
    out->scale = max2(vec3_max_abs(p0), max2(vec3_max_abs(p1), vec3_max_abs(p2)));
    out->normal = vec3_normalize(vec3_cross(vec3_sub(p1, p0), vec3_sub(p2, p0)));
    out->shading = out->normal;
    out->u = out->v = 0.0;
    out->object = -1;
    out->kind = HIT_TRIANGLE;
    uint32_t id = slot_triangle(g, slot);
    out->primitive = (int)id;
    mesh_attributes(g, id, th, out);
}
