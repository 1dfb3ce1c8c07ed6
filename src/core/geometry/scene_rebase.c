/* scene_rebase.c — the render's coordinates: the scene's positions
 * relative to an origin O chosen when the geometry is built.
 *
 * A hit point's rounding error is a few ulps of its coordinates, and
 * everything computed from it (normal, light vector, ray offsets, the
 * per-origin caches, the cone and tile tests) inherits that error, so a
 * scene moved by 1e8 would lose eight digits it never had to lose (lecture
 * 1 moved by 1e8 was off by 7.1e-3 relative, README "Exactness at every
 * position"). Relative to O the numbers are as small as the scene's own
 * extent, and the subtraction is exact for inputs near O (Sterbenz; and for
 * any two doubles on the same grid of ulps), so a moved scene renders as
 * the unmoved one up to the rounding of its own input. */
#include "../internal/scene_rebase.h"

#include <stdlib.h>
#include <string.h>

static rt_vec3 rebased(rt_vec3 p, rt_vec3 origin) { return vec3_sub(p, origin); }

static void *copy_array(const void *items, int count, size_t size)
{
    void *copy = malloc(size * ((size_t)count + 1));
    if (copy && count > 0)
        memcpy(copy, items, size * (size_t)count);
    return copy;
}

void scene_rebased_free(rt_scene *local)
{
    if (!local)
        return;
    free(local->spheres);
    free(local->point_lights);
    free(local->planes);
    free(local->triangles);
    free(local->meshes);
    free(local);
}

rt_scene *scene_rebased(const rt_scene *scene, rt_vec3 origin)
{
    rt_scene *local = malloc(sizeof *local);
    if (!local)
        return NULL;
    *local = *scene;
    local->spheres = copy_array(scene->spheres, scene->sphere_count, sizeof *scene->spheres);
    local->point_lights =
        copy_array(scene->point_lights, scene->point_light_count, sizeof *scene->point_lights);
    local->planes = copy_array(scene->planes, scene->plane_count, sizeof *scene->planes);
    local->triangles = copy_array(scene->triangles, scene->triangle_count, sizeof *scene->triangles);
    local->meshes = copy_array(scene->meshes, scene->mesh_count, sizeof *scene->meshes);
    if (!local->spheres || !local->point_lights || !local->planes || !local->triangles ||
        !local->meshes) {
        scene_rebased_free(local);
        return NULL;
    }
    rt_camera *camera = &local->camera;
    camera->position = rebased(camera->position, origin);
    camera->look_at = rebased(camera->look_at, origin);
    for (int i = 0; i < local->sphere_count; i++)
        local->spheres[i].center = rebased(local->spheres[i].center, origin);
    for (int i = 0; i < local->point_light_count; i++)
        local->point_lights[i].position = rebased(local->point_lights[i].position, origin);
    for (int i = 0; i < local->plane_count; i++)
        local->planes[i].point = rebased(local->planes[i].point, origin);
    for (int i = 0; i < local->triangle_count; i++)
        for (int k = 0; k < 3; k++)
            local->triangles[i].vertex[k] = rebased(local->triangles[i].vertex[k], origin);
    for (int i = 0; i < local->mesh_count; i++)
        local->meshes[i].origin = rebased(local->meshes[i].origin, origin);
    return local;
}

/* The objects' k-th anchor point (sphere centres, plane points, first
 * triangle vertices, mesh origins, in that order), and whether its material
 * emits. */
static rt_vec3 object_point(const rt_scene *s, int k, bool *emits)
{
    int material;
    rt_vec3 p;
    if (k < s->sphere_count) {
        p = s->spheres[k].center;
        material = s->spheres[k].material;
    } else if ((k -= s->sphere_count) < s->plane_count) {
        p = s->planes[k].point;
        material = s->planes[k].material;
    } else if ((k -= s->plane_count) < s->triangle_count) {
        p = s->triangles[k].vertex[0];
        material = s->triangles[k].material;
    } else {
        k -= s->triangle_count;
        p = s->meshes[k].origin;
        material = s->meshes[k].material;
    }
    *emits = !vec3_is_zero(s->materials[material].emission);
    return p;
}

/* Of the anchor points of the objects that do not emit (of all objects
 * when every one emits), the one nearest the middle of their bounding box
 * (the first of equals). Lights are left out because they are what a user
 * moves: a moved sphere light keeps the origin, and with it the triangles'
 * BVH (rt_renderer_reset_spheres). */
rt_vec3 scene_rebase_origin(const rt_scene *s)
{
    int n = s->sphere_count + s->plane_count + s->triangle_count + s->mesh_count;
    bool any_dark = false, emits;
    for (int k = 0; k < n && !any_dark; k++) {
        object_point(s, k, &emits);
        any_dark = !emits;
    }
    bool seen = false;
    rt_vec3 lo = vec3_splat(0.0), hi = lo;
    for (int k = 0; k < n; k++) {
        rt_vec3 p = object_point(s, k, &emits);
        if (any_dark && emits)
            continue;
        lo = seen ? vec3(fmin(lo.x, p.x), fmin(lo.y, p.y), fmin(lo.z, p.z)) : p;
        hi = seen ? vec3(fmax(hi.x, p.x), fmax(hi.y, p.y), fmax(hi.z, p.z)) : p;
        seen = true;
    }
    if (!seen)
        return vec3_splat(0.0); /* no objects */
    rt_vec3 middle = vec3_add(vec3_scale(lo, 0.5), vec3_scale(hi, 0.5));
    rt_vec3 best = middle;
    double best_distance = INFINITY;
    for (int k = 0; k < n; k++) {
        rt_vec3 p = object_point(s, k, &emits);
        double distance = vec3_max_abs(vec3_sub(p, middle));
        if (!(any_dark && emits) && distance < best_distance) {
            best = p;
            best_distance = distance;
        }
    }
    return best;
}
