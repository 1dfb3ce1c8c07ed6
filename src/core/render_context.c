/* render_context.c — the render context: looks at the whole scene once and
 * decides what its render needs, so that the hot loops carry no feature
 * checks they can avoid:
 *   - a scene whose every sample gives the same value (direct integrator, no
 *     area light or sun, no jitter, no lens) is rendered with one sample per pixel;
 *   - shadow rays only when asked for and there are lights to shadow;
 *   - next-event estimation only toward lights the scene has, and MIS only
 *     when there are area lights (a point light cannot be hit by chance);
 *   - point, spot and directional lights are split by kind (punctual_light.h),
 *     so that a scene of point lights alone runs the point loop and no other;
 *   - spherical lights are collected once, with a sphere → light table,
 *     and with the emissive triangles into the light set NEE picks from
 *     (light_set.h), its alias table built only for more than one light;
 *   - the render's coordinates are the scene's rebased to one of its object
 *     points (scene_rebase.c), kept while the objects stay where they are. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "internal/integrator.h"
#include "internal/motion.h"
#include "internal/scene_rebase.h"
#include "internal/text.h"

int render_thread_count(int requested)
{
    long n = requested > 0 ? requested : sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > RT_MAX_THREADS ? RT_MAX_THREADS : (int)n;
}

rt_status render_context_init(render_context *ctx, const rt_scene *scene, int threads,
                              scene_geometry *previous, geometry_reuse reuse, rt_error *err)
{
    memset(ctx, 0, sizeof *ctx);
    rt_status status = rt_scene_validate(scene, "scene", err);
    if (status != RT_OK)
        return status;
    /* A zero-length shutter at t0 ≠ 0 renders the scene moved to t0, as if
     * the file said so (motion.h): moved first, then rebased. */
    rt_scene *instant = NULL;
    if (motion_is_instant(scene)) {
        if (!(instant = scene_rebased(scene, vec3_splat(0.0)))) {
            text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
            return RT_ERR_NOMEM;
        }
        motion_bake_instant(instant);
        scene = instant;
    }
    /* The kept triangles' slots are relative to the previous origin. */
    rt_vec3 origin = reuse != REUSE_NOTHING ? previous->origin : scene_rebase_origin(scene);
    ctx->rebased = scene_rebased(scene, origin);
    scene_rebased_free(instant);
    if (!ctx->rebased) {
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }
    scene = ctx->rebased;
    ctx->scene = scene;
    ctx->settings = scene->integrator;
    camera_frame_init(&ctx->camera, &scene->camera, scene->width, scene->height);

    if (reuse != REUSE_NOTHING) {
        /* The acceleration structure stays the old context's until this one
         * is complete; only its view of the scene is this one's. */
        ctx->geometry = *previous;
        ctx->geometry.scene = scene;
        ctx->geometry.spheres = ctx->geometry.still_spheres ? ctx->geometry.still_spheres : scene->spheres;
        ctx->geometry_borrowed = true;
        if (reuse == REUSE_TRIANGLES) {
            scene_geometry_rebuild_spheres(&ctx->geometry, render_thread_count(threads));
            ctx->sphere_tree_rebuilt = true;
        }
    } else if (scene_geometry_build(&ctx->geometry, scene, render_thread_count(threads)) != RT_OK) {
        scene_rebased_free(ctx->rebased);
        ctx->rebased = NULL;
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }
    ctx->geometry.origin = origin;
    /* An open shutter over a scene where nothing moves draws no time. */
    ctx->camera.timed = ctx->camera.timed &&
                        (ctx->geometry.motion || motion_moves(scene->camera.velocity, &scene->camera));
    ctx->light_of_sphere = malloc(sizeof(int) * (size_t)(scene->sphere_count + 1));
    int emitters = 0;
    for (int i = 0; i < scene->sphere_count; i++)
        emitters += material_is_area_light(&scene->materials[scene->spheres[i].material]);
    ctx->area_lights = malloc(sizeof(area_light) * (size_t)(emitters + 1));
    if (!ctx->light_of_sphere || !ctx->area_lights) {
        render_context_free(ctx);
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }
    if (area_lights_init(ctx->area_lights, &ctx->area_light_count, ctx->light_of_sphere, scene) != RT_OK ||
        light_set_init(&ctx->lights, scene, ctx->area_lights, ctx->area_light_count,
                       ctx->light_of_sphere, scene->integrator.light_selection) != RT_OK) {
        render_context_free(ctx);
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }

    /* A camera that moves while the shutter is open shares no origin, and
     * the cached queries know only still primitives (scene.h). */
    ctx->camera_cached = scene->camera.aperture == 0.0 && scene->camera.near == 0.0 &&
                         !ctx->geometry.motion && !motion_moves(scene->camera.velocity, &scene->camera);
    /* One cache per light with a position (points, then spots); a
     * directional light's shadow rays run from the point to infinity. */
    const punctual_lights *punctual = &ctx->punctual;
    int positioned = 0;
    bool cached = punctual_lights_init(&ctx->punctual, scene) == RT_OK;
    if (cached) {
        positioned = punctual->point_count + punctual->spot_count;
        ctx->light_origins = calloc((size_t)positioned + 1, sizeof *ctx->light_origins);
    }
    cached = cached && ctx->light_origins != NULL &&
             (!ctx->camera_cached || origin_cache_build(&ctx->camera_origin, &ctx->geometry,
                                                        scene->camera.position) == RT_OK);
    for (int i = 0; cached && i < positioned; i++) {
        rt_vec3 at = i < punctual->point_count
                         ? punctual->points[i].position
                         : punctual->spots[i - punctual->point_count].light->position;
        cached = origin_cache_build(&ctx->light_origins[i], &ctx->geometry, at) == RT_OK;
    }
    if (!cached) {
        render_context_free(ctx);
        text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
        return RT_ERR_NOMEM;
    }

    if (scene->environment.texels) {
        if (environment_light_init(&ctx->environment, &scene->environment) != RT_OK) {
            render_context_free(ctx);
            text_format(err->message, RT_ERROR_SIZE, "scene: out of memory preparing the render");
            return RT_ERR_NOMEM;
        }
        ctx->has_environment = true;
    }

    ctx->global_medium = scene->medium - 1;
    if (scene->medium_count > 0 && scene->integrator.type == RT_INTEGRATOR_PATH) {
        status = media_prepare(&ctx->media, scene, origin, err);
        if (status != RT_OK) {
            render_context_free(ctx);
            return status;
        }
        ctx->media_count = scene->medium_count;
    }

    const rt_integrator *in = &scene->integrator;
    rt_render_plan *plan = &ctx->plan;
    /* The direct integrator samples point and sphere lights only. */
    bool has_lights = scene->point_light_count +
                          (in->type == RT_INTEGRATOR_DIRECT ? ctx->area_light_count : ctx->lights.count) >
                      0;
    plan->threads = render_thread_count(threads);
    plan->area_light_count = ctx->lights.count;
    plan->max_depth = in->max_depth;
    if (in->type == RT_INTEGRATOR_DIRECT) {
        plan->deterministic = !in->jitter && ctx->area_light_count == 0 &&
                              punctual->sun_count == 0 && scene->camera.aperture == 0.0 &&
                              !ctx->camera.timed;
        plan->trace_shadows = in->shadows && has_lights;
        plan->light_sampling = has_lights;
        plan->mis = false;
    } else {
        plan->deterministic = false;
        /* The path integrator samples the environment too (one direction
         * per shading point); the direct one only shows it. */
        plan->light_sampling = in->light_sampling &&
                               (has_lights || (ctx->has_environment && ctx->environment.sampled));
        plan->trace_shadows = plan->light_sampling;
        plan->mis = plan->light_sampling && ctx->lights.count > 0;
        /* Caustics of area lights through mirror and glass spheres; a point
         * light's cannot be found by any path, and BSDF-only stays smallpt's
         * estimator. */
        /* Not while objects move: the pairs' cones aim at still spheres; and
         * volpath has no light paths. */
        if (plan->mis && in->caustics && !ctx->geometry.motion && ctx->media_count == 0)
            caustic_paths_init(&ctx->caustics, scene, ctx->area_lights, ctx->area_light_count,
                               in->max_depth, in->caustic_paths);
        plan->caustic_pairs = ctx->caustics.pair_count;
        /* Light tracing into the image needs a pinhole (no lens to sample). */
        plan->caustic_splats = plan->caustic_pairs > 0 && scene->camera.aperture == 0.0 &&
                               !motion_moves(scene->camera.velocity, &scene->camera);
    }
    plan->samples_per_pixel = plan->deterministic ? 1 : in->spp;
    return RT_OK;
}

void render_context_free(render_context *ctx)
{
    light_set_free(&ctx->lights);
    for (int i = 0; ctx->area_lights && i < ctx->area_light_count; i++)
        area_light_free(&ctx->area_lights[i]);
    if (ctx->light_origins)
        for (int i = 0; i < ctx->punctual.point_count + ctx->punctual.spot_count; i++)
            origin_cache_free(&ctx->light_origins[i]);
    punctual_lights_free(&ctx->punctual);
    scene_rebased_free(ctx->rebased);
    ctx->rebased = NULL;
    free(ctx->light_origins);
    ctx->light_origins = NULL;
    origin_cache_free(&ctx->camera_origin);
    if (ctx->geometry_borrowed && ctx->sphere_tree_rebuilt)
        scene_geometry_free_spheres(&ctx->geometry);
    if (!ctx->geometry_borrowed)
        scene_geometry_free(&ctx->geometry);
    free(ctx->area_lights);
    free(ctx->light_of_sphere);
    environment_light_free(&ctx->environment);
    ctx->has_environment = false;
    media_free(ctx->media, ctx->media_count);
    ctx->media = NULL;
    ctx->media_count = 0;
    ctx->area_lights = NULL;
    ctx->light_of_sphere = NULL;
}
