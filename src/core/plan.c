/* plan.c — looks at the whole scene once and decides what its render needs,
 * so that the hot loops carry no feature checks they can avoid:
 *   - a scene whose every sample gives the same value (direct integrator, no
 *     area light, no jitter, no lens) is rendered with one sample per pixel;
 *   - shadow rays only when asked for and there are lights to shadow;
 *   - next-event estimation only toward lights the scene has, and MIS only
 *     when there are area lights (a point light cannot be hit by chance);
 *   - spherical lights are collected once, with a sphere → light table. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "internal/integrator.h"
#include "internal/text.h"

/* ------------------------------------------------------------ rebasing
 *
 * The render works in coordinates relative to an origin O chosen when the
 * geometry is built (scene_anchor). A hit point's rounding error is
 * a few ulps of its coordinates, and everything computed from it (normal,
 * light vector, ray offsets) inherits that error, so a scene moved by 1e8
 * would lose eight digits it never had to lose. Relative to O the numbers
 * are as small as the scene's own extent, and the subtraction itself is
 * exact for positions near O (Sterbenz; and for any two doubles on the same
 * grid of ulps): the moved scene renders as the
 * unmoved one, up to the rounding of its own input. */

static rt_vec3 rebased(rt_vec3 p, rt_vec3 origin) { return vec3_sub(p, origin); }

static bool vec3_finite(rt_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

static void *copy_array(const void *items, int count, size_t size)
{
    void *copy = malloc(size * ((size_t)count + 1));
    if (copy && count > 0)
        memcpy(copy, items, size * (size_t)count);
    return copy;
}

static void local_scene_free(rt_scene *local)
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

/* A shallow copy of `scene` whose positions are relative to `origin`
 * (materials, textures and mesh arrays stay the scene's). False when out of
 * memory or when a rebased coordinate is not finite (*finite = false). */
static rt_scene *local_scene_make(const rt_scene *scene, rt_vec3 origin, bool *finite)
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
        local_scene_free(local);
        return NULL;
    }
    bool ok = true;
    rt_camera *camera = &local->camera;
    camera->position = rebased(camera->position, origin);
    camera->look_at = rebased(camera->look_at, origin);
    ok = ok && vec3_finite(camera->position) && vec3_finite(camera->look_at);
    for (int i = 0; i < local->sphere_count; i++) {
        local->spheres[i].center = rebased(local->spheres[i].center, origin);
        ok = ok && vec3_finite(local->spheres[i].center);
    }
    for (int i = 0; i < local->point_light_count; i++) {
        local->point_lights[i].position = rebased(local->point_lights[i].position, origin);
        ok = ok && vec3_finite(local->point_lights[i].position);
    }
    for (int i = 0; i < local->plane_count; i++) {
        local->planes[i].point = rebased(local->planes[i].point, origin);
        ok = ok && vec3_finite(local->planes[i].point);
    }
    for (int i = 0; i < local->triangle_count; i++)
        for (int k = 0; k < 3; k++) {
            local->triangles[i].vertex[k] = rebased(local->triangles[i].vertex[k], origin);
            ok = ok && vec3_finite(local->triangles[i].vertex[k]);
        }
    for (int i = 0; i < local->mesh_count; i++) {
        local->meshes[i].origin = rebased(local->meshes[i].origin, origin);
        ok = ok && vec3_finite(local->meshes[i].origin);
    }
    *finite = ok;
    return local;
}

/* The objects' k-th anchor point: sphere centres, plane points, first
 * triangle vertices, mesh origins, in that order. */
static rt_vec3 object_point(const rt_scene *s, int k)
{
    if (k < s->sphere_count)
        return s->spheres[k].center;
    k -= s->sphere_count;
    if (k < s->plane_count)
        return s->planes[k].point;
    k -= s->plane_count;
    if (k < s->triangle_count)
        return s->triangles[k].vertex[0];
    return s->meshes[k - s->triangle_count].origin;
}

/* The origin of the render's coordinates: of the objects' anchor points,
 * the one nearest the middle of their bounding box (the first of equals).
 * An input point, not a computed one, so that every other input's
 * difference to it is exact where they are close, and a scene moved by any
 * amount gets exactly the coordinates it had unmoved (up to the rounding of
 * its moved input). It depends on the objects alone, never on the camera
 * or the lights, so an edit of the view keeps it (rt_renderer_reset_view
 * renders what a new renderer renders). */
static rt_vec3 scene_anchor(const rt_scene *s)
{
    int n = s->sphere_count + s->plane_count + s->triangle_count + s->mesh_count;
    if (n == 0)
        return vec3_splat(0.0);
    rt_vec3 lo = object_point(s, 0), hi = lo;
    for (int k = 1; k < n; k++) {
        rt_vec3 p = object_point(s, k);
        lo = vec3(fmin(lo.x, p.x), fmin(lo.y, p.y), fmin(lo.z, p.z));
        hi = vec3(fmax(hi.x, p.x), fmax(hi.y, p.y), fmax(hi.z, p.z));
    }
    rt_vec3 middle = vec3_add(vec3_scale(lo, 0.5), vec3_scale(hi, 0.5));
    rt_vec3 best = object_point(s, 0);
    double best_distance = vec3_max_abs(vec3_sub(best, middle));
    for (int k = 1; k < n; k++) {
        rt_vec3 p = object_point(s, k);
        double distance = vec3_max_abs(vec3_sub(p, middle));
        if (distance < best_distance) {
            best = p;
            best_distance = distance;
        }
    }
    return best;
}

int render_thread_count(int requested)
{
    long n = requested > 0 ? requested : sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > RT_MAX_THREADS ? RT_MAX_THREADS : (int)n;
}

rt_status render_context_init(render_context *ctx, const rt_scene *scene, int threads,
                              scene_geometry *reuse, rt_error *err)
{
    memset(ctx, 0, sizeof *ctx);
    rt_status status = rt_scene_validate(scene, "scene", err);
    if (status != RT_OK)
        return status;
    /* The objects did not move under `reuse`: its origin keeps its BVH valid. */
    rt_vec3 origin = reuse ? reuse->origin : scene_anchor(scene);
    bool finite = true;
    ctx->local = local_scene_make(scene, origin, &finite);
    if (!ctx->local || !finite) {
        local_scene_free(ctx->local);
        ctx->local = NULL;
        if (!finite) {
            text_format(err->message, RT_ERROR_SIZE,
                        "scene: a position relative to the render's origin is not a finite "
                        "number (a mesh origin that is not, or coordinates near ±1e308)");
            return RT_ERR_INVALID;
        }
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }
    scene = ctx->local;
    ctx->scene = scene;
    ctx->settings = scene->integrator;
    camera_frame_init(&ctx->camera, &scene->camera, scene->width, scene->height);

    if (reuse) {
        /* The acceleration structure stays the old context's until this one
         * is complete; only its view of the scene is this one's. */
        ctx->geometry = *reuse;
        ctx->geometry.scene = scene;
        ctx->geometry.spheres = scene->spheres;
        ctx->geometry_borrowed = true;
    } else if (scene_geometry_build(&ctx->geometry, scene, render_thread_count(threads)) != RT_OK) {
        local_scene_free(ctx->local);
        ctx->local = NULL;
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }
    ctx->geometry.origin = origin;
    ctx->light_of_sphere = malloc(sizeof(int) * (size_t)(scene->sphere_count + 1));
    int emitters = 0;
    for (int i = 0; i < scene->sphere_count; i++)
        emitters += !vec3_is_zero(scene->materials[scene->spheres[i].material].emission);
    ctx->area_lights = malloc(sizeof(area_light) * (size_t)(emitters + 1));
    if (!ctx->light_of_sphere || !ctx->area_lights) {
        render_context_free(ctx);
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }
    for (int i = 0; i < scene->sphere_count; i++) {
        const rt_sphere *s = &scene->spheres[i];
        rt_vec3 emission = scene->materials[s->material].emission;
        ctx->light_of_sphere[i] = -1;
        if (!vec3_is_zero(emission)) {
            ctx->light_of_sphere[i] = ctx->area_light_count;
            if (area_light_init(&ctx->area_lights[ctx->area_light_count++], scene, i) != RT_OK) {
                render_context_free(ctx);
                text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
                return RT_ERR_NOMEM;
            }
        }
    }

    ctx->camera_cached = scene->camera.aperture == 0.0 && scene->camera.near == 0.0;
    ctx->light_origins = calloc((size_t)scene->point_light_count + 1, sizeof *ctx->light_origins);
    bool cached = ctx->light_origins != NULL &&
                  (!ctx->camera_cached ||
                   origin_cache_build(&ctx->camera_origin, &ctx->geometry, scene->camera.position) == RT_OK);
    for (int i = 0; cached && i < scene->point_light_count; i++)
        cached = origin_cache_build(&ctx->light_origins[i], &ctx->geometry,
                                    scene->point_lights[i].position) == RT_OK;
    if (!cached) {
        render_context_free(ctx);
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }

    const rt_integrator *in = &scene->integrator;
    rt_render_plan *plan = &ctx->plan;
    bool has_lights = scene->point_light_count + ctx->area_light_count > 0;
    plan->threads = render_thread_count(threads);
    plan->area_light_count = ctx->area_light_count;
    plan->max_depth = in->max_depth;
    if (in->type == RT_INTEGRATOR_DIRECT) {
        plan->deterministic = !in->jitter && ctx->area_light_count == 0 &&
                              scene->camera.aperture == 0.0;
        plan->trace_shadows = in->shadows && has_lights;
        plan->light_sampling = has_lights;
        plan->mis = false;
    } else {
        plan->deterministic = false;
        plan->light_sampling = in->light_sampling && has_lights;
        plan->trace_shadows = plan->light_sampling;
        plan->mis = plan->light_sampling && ctx->area_light_count > 0;
        /* Caustics of area lights through mirror and glass spheres; a point
         * light's cannot be found by any path, and BSDF-only stays smallpt's
         * estimator. */
        if (plan->mis && in->caustics)
            caustic_paths_init(&ctx->caustics, scene, ctx->area_lights, ctx->area_light_count,
                               in->max_depth, in->caustic_paths);
        plan->caustic_pairs = ctx->caustics.pair_count;
        /* Light tracing into the image needs a pinhole (no lens to sample). */
        plan->caustic_splats = plan->caustic_pairs > 0 && scene->camera.aperture == 0.0;
    }
    plan->samples_per_pixel = plan->deterministic ? 1 : in->spp;
    return RT_OK;
}

void render_context_free(render_context *ctx)
{
    for (int i = 0; ctx->area_lights && i < ctx->area_light_count; i++)
        area_light_free(&ctx->area_lights[i]);
    if (ctx->light_origins)
        for (int i = 0; i < ctx->scene->point_light_count; i++)
            origin_cache_free(&ctx->light_origins[i]);
    local_scene_free(ctx->local);
    ctx->local = NULL;
    free(ctx->light_origins);
    ctx->light_origins = NULL;
    origin_cache_free(&ctx->camera_origin);
    if (!ctx->geometry_borrowed)
        scene_geometry_free(&ctx->geometry);
    free(ctx->area_lights);
    free(ctx->light_of_sphere);
    ctx->area_lights = NULL;
    ctx->light_of_sphere = NULL;
}
