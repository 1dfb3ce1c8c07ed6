/* integrator_path.c — unidirectional path tracing of the rendering equation
 * (lectures 3 and 4): cosine-weighted BSDF sampling, next-event estimation
 * toward point lights and area lights (spheres and emissive triangles,
 * light_set.h), multiple importance sampling
 * with the power heuristic (Veach 1997, ch. 9) between light samples and
 * emitters hit by BSDF samples, and Russian roulette on the throughput.
 *
 * Caustic connections (caustic.h): each sample also traces one light path
 * L S+ z through mirror and glass spheres, and every diffuse vertex x of
 * the eye path is joined to its end z; paths x z S+ L that the eye path
 * itself completes by hitting the light are weighted against those
 * connections with the power heuristic.
 *
 * With light_sampling off the estimator is the smallpt one: emitters count
 * only when a path hits them. Both estimate the same integral; the tests
 * check that they agree within their error bars. */
#include "../internal/integrator.h"
#include "../internal/material.h"
#include "../internal/scene.h"
#include "../internal/sampling.h"
#include "../internal/shading.h"

static double power_heuristic(double pdf_a, double pdf_b)
{
    double a = pdf_a * pdf_a, b = pdf_b * pdf_b;
    return a / (a + b);
}

/* One light sample toward every spot and directional light from `origin`:
 * spots and delta suns are delta (no MIS), a disc sun's cone sample is
 * weighted with the power heuristic against the BSDF, whose samples that
 * escape into the cone add the other half (punctual_suns_seen). */
static rt_vec3 spot_and_distant_event(const render_context *ctx, const hit *h,
                                      const shading_frame *frame, rt_vec3 wo, rt_vec3 n_facing,
                                      rt_vec3 origin, const rt_material *m, const sampler *s,
                                      int bounce, uint64_t *rays)
{
    const punctual_lights *punctual = &ctx->punctual;
    rt_vec3 sum = vec3_splat(0.0);
    for (int j = 0; j < punctual->spot_count; j++) {
        light_sample ls = spot_light_sample(&punctual->spots[j], origin);
        if (vec3_is_zero(ls.radiance))
            continue;
        rt_vec3 f = material_eval(m, wo, ls.direction, frame);
        if (vec3_is_zero(f) || !shading_side_agrees(h, h->shading, ls.direction) || vec3_dot(ls.direction, n_facing) <= 0.0)
            continue;
        (*rays)++;
        if (point_light_visible(ctx, punctual->point_count + j, &ls, h->time))
            sum = vec3_add(sum, vec3_mul(f, ls.radiance));
    }
    int first_sun = punctual->distant_count - punctual->sun_count;
    for (int k = 0; k < punctual->distant_count; k++) {
        const distant_light *sun = &punctual->distant[k];
        light_sample ls;
        double weight = 1.0;
        if (k < first_sun) {
            ls = distant_light_sample_delta(sun);
        } else {
            ls = distant_light_sample_sun(sun, s, bounce, k - first_sun);
            weight =
                power_heuristic(ls.pdf, material_pdf(m, wo, ls.direction, frame)) / ls.pdf;
        }
        rt_vec3 f = material_eval(m, wo, ls.direction, frame);
        if (vec3_is_zero(f) || !shading_side_agrees(h, h->shading, ls.direction) || vec3_dot(ls.direction, n_facing) <= 0.0)
            continue;
        rt_ray shadow = {origin, ls.direction, h->time};
        (*rays)++;
        if (!scene_occluded(&ctx->geometry, &shadow, INFINITY))
            sum = vec3_add(sum, vec3_scale(vec3_mul(f, ls.radiance), weight));
    }
    return sum;
}

/* Stream of a shading point's environment sample (sampler_stream): its
 * (u, v) are the bounce's DIM_LIGHT_U, DIM_LIGHT_V of another scramble of
 * the same points, so they stay stratified without taking the area light's
 * numbers. */
#define ENVIRONMENT_STREAM 0x454e564du

/* One direction drawn from the environment map, traced to infinity, and
 * weighted against the BSDF's pdf for it (power heuristic). */
static rt_vec3 environment_sample(const render_context *ctx, const hit *h, const shading_frame *frame,
                                  rt_vec3 wo, rt_vec3 n_facing, rt_vec3 origin, const rt_material *m, const sampler *s, int bounce, uint64_t *rays)
{
    sampler es = sampler_stream(s, ENVIRONMENT_STREAM);
    double u, v, pdf;
    sampler_get2(&es, bounce_dim(bounce, DIM_LIGHT_U), &u, &v);
    rt_vec3 direction, radiance;
    if (!environment_light_sample(&ctx->environment, u, v, &direction, &radiance, &pdf))
        return vec3_splat(0.0);
    rt_vec3 f = material_eval(m, wo, direction, frame);
    if (vec3_is_zero(f) || !shading_side_agrees(h, h->shading, direction) || vec3_dot(direction, n_facing) <= 0.0)
        return vec3_splat(0.0);
    rt_ray shadow = {origin, direction, h->time};
    (*rays)++;
    if (scene_occluded(&ctx->geometry, &shadow, INFINITY))
        return vec3_splat(0.0);
    double weight = power_heuristic(pdf, material_pdf(m, wo, direction, frame));
    return vec3_scale(vec3_mul(f, radiance), weight / pdf);
}

/* One light sample toward every point light, toward one area light (sphere
 * or triangle) picked by the light set's selection and toward the environment, each weighted against the BSDF's
 * pdf for its direction. */
static rt_vec3 next_event(const render_context *ctx, const hit *h, const shading_frame *frame, rt_vec3 wo,
                          rt_vec3 n_facing, const rt_material *m, const sampler *s, int bounce, uint64_t *rays)
{
    rt_vec3 sum = vec3_splat(0.0);
    rt_vec3 origin = offset_origin(h->point, n_facing, h->scale);
    const punctual_lights *punctual = &ctx->punctual;
    for (int i = 0; i < punctual->point_count; i++) {
        light_sample ls = point_light_sample(&punctual->points[i], origin);
        rt_vec3 f = material_eval(m, wo, ls.direction, frame);
        if (vec3_is_zero(f) || !shading_side_agrees(h, h->shading, ls.direction) || vec3_dot(ls.direction, n_facing) <= 0.0)
            continue;
        (*rays)++;
        if (point_light_visible(ctx, i, &ls, h->time))
            sum = vec3_add(sum, vec3_mul(f, ls.radiance));
    }
    if (punctual->other_count > 0)
        sum = vec3_add(sum, spot_and_distant_event(ctx, h, frame, wo, n_facing, origin, m, s, bounce, rays));
    const light_set *lights = &ctx->lights;
    if (lights->count > 0) {
        /* One light needs no number: its pmf is 1 and the dimension stays unused. */
        double pmf = 1.0;
        int pick = lights->count == 1
                       ? 0
                       : light_set_pick(lights, origin, n_facing,
                                        sampler_get(s, bounce_dim(bounce, DIM_LIGHT_PICK)), &pmf);
        light_sample ls;
        double u, v;
        sampler_get2(s, bounce_dim(bounce, DIM_LIGHT_U), &u, &v);
        /* Sampled from the shadow ray's own origin, so the ray ends just short
         * of the light whatever the offset (and on a definite side of any
         * surface the point lies on). */
        /* pick −1: the light tree found no light that can reach p. */
        if (pick >= 0 && light_set_sample(lights, pick, origin, h->object, u, v, &ls)) {
            rt_vec3 f = material_eval(m, wo, ls.direction, frame);
            if (!vec3_is_zero(f) && shading_side_agrees(h, h->shading, ls.direction) && vec3_dot(ls.direction, n_facing) > 0.0) {
                rt_ray shadow = {origin, ls.direction, h->time};
                (*rays)++;
                if (!scene_occluded(&ctx->geometry, &shadow, ls.distance * (1.0 - 1e-7))) {
                    double light_pdf = ls.pdf * pmf;
                    double weight = power_heuristic(light_pdf, material_pdf(m, wo, ls.direction, frame));
                    sum = vec3_add(sum, vec3_scale(vec3_mul(f, ls.radiance), weight / light_pdf));
                }
            }
        }
    }
    if (ctx->has_environment)
        sum = vec3_add(sum, environment_sample(ctx, h, frame, wo, n_facing, origin, m, s, bounce, rays));
    return sum;
}

/* Stream of a sample's light path (sampler_stream). */
#define CAUSTIC_STREAM 0x4c505448u

/* The eye path's share of P_eye / P_light for a path x z S+ L (Veach 1997,
 * §8.2 and §10.2; G is the specular chain's generalized geometry term, the
 * same both ways). The eye path draws z from x with area density
 * x_pdf·cos θ_x/|x − z|² (cos θ_x at z toward x) and the chain's first
 * direction with solid-angle pdf z_pdf, which reaches the light with area
 * density z_pdf·G/cos θ_chain; the light path draws its start and direction
 * with `density` (area pdf · direction pdf / cos at the light) and reaches z
 * with area density density·G. G cancels: P_eye / P_light is this factor
 * over the light path's density. Geometric cosines; for the camera seeing
 * z, x_density is the camera's per unit area (camera_density). */
static double caustic_eye_factor(double x_density, double cos_toward_x, double z_pdf,
                                 double cos_toward_chain)
{
    return x_density * cos_toward_x * z_pdf / cos_toward_chain;
}

/* True if nothing blocks the segment between two offset points (a shadow
 * ray that stops just short of `to`). */
static bool segment_clear(const render_context *ctx, rt_vec3 from, rt_vec3 to, double time,
                          uint64_t *rays)
{
    rt_vec3 segment = vec3_sub(to, from);
    double length = vec3_norm(segment);
    rt_ray shadow = {from, vec3_scale(segment, 1.0 / length), time};
    (*rays)++;
    return !scene_occluded(&ctx->geometry, &shadow, length * (1.0 - 1e-7));
}

/* What the light path's end z sends toward wo_z of the light that reached
 * it along lv->wi: f·|cos θi| with z's shading normal, the pdf with which
 * z's BSDF would draw lv->wi, and |cos θi| on the geometric normal (the
 * flux the light path carries crossed the geometric surface). False when
 * nothing goes that way. */
static bool light_vertex_toward(const render_context *ctx, const light_vertex *lv, rt_vec3 wo_z,
                                rt_vec3 *f, double *pdf, double *cos_wi)
{
    hit z = lv->h;
    z.shading = hit_shading_normal(&z, wo_z);
    rt_material textured;
    const rt_material *m = hit_material(ctx->scene, &z, &textured);
    shading_frame frame = material_frame(m, z.shading, z.tangent);
    *f = material_eval(m, wo_z, lv->wi, &frame);
    *pdf = material_pdf(m, wo_z, lv->wi, &frame);
    *cos_wi = fabs(vec3_dot(lv->wi, z.normal));
    return !vec3_is_zero(*f) && shading_side_agrees(&z, z.shading, wo_z) &&
           shading_side_agrees(&z, z.shading, lv->wi) && *cos_wi > 0.0;
}

/* The light path's end z joined to the eye path's diffuse vertex h (seen
 * from wo), MIS-weighted against the eye path continuing to z and on
 * through the chain; to be multiplied by the throughput reaching h. */
static rt_vec3 caustic_connect(const render_context *ctx, const hit *h, const shading_frame *frame, rt_vec3 wo,
                               const rt_material *m, const light_vertex *lv, uint64_t *rays)
{
    rt_vec3 zero = vec3_splat(0.0);
    rt_vec3 to_z = vec3_sub(lv->h.point, h->point);
    double d2 = vec3_norm2(to_z);
    if (!(d2 > 0.0))
        return zero;
    double d = sqrt(d2);
    rt_vec3 dir = vec3_scale(to_z, 1.0 / d);
    rt_vec3 f_x = material_eval(m, wo, dir, frame);
    if (vec3_is_zero(f_x) || !shading_side_agrees(h, h->shading, dir))
        return zero;
    rt_vec3 wo_z = vec3_neg(dir);
    rt_vec3 f_z;
    double z_pdf, cos_wi;
    if (!light_vertex_toward(ctx, lv, wo_z, &f_z, &z_pdf, &cos_wi))
        return zero;
    rt_vec3 origin = offset_origin(h->point, facing_normal(h->normal, vec3_neg(dir)), h->scale);
    rt_vec3 target = offset_origin(lv->h.point, facing_normal(lv->h.normal, dir), lv->h.scale);
    if (!segment_clear(ctx, origin, target, h->time, rays))
        return zero;
    double cos_zx = fabs(vec3_dot(wo_z, lv->h.normal));
    double r = caustic_eye_factor(material_pdf(m, wo, dir, frame) / d2, cos_zx, z_pdf, cos_wi) / lv->density;
    double weight = 1.0 / (1.0 + r * r);
    double geometry = fabs(vec3_dot(wo_z, lv->h.normal)) / (d2 * cos_wi);
    return vec3_scale(vec3_mul(vec3_mul(f_x, f_z), lv->beta), geometry * weight);
}

/* The density, per unit area at p, with which the camera's samples (over
 * all pixels, as many per pixel as light paths per pixel) reach p:
 * d²/(W·H·r²·cos³θ) for image distance d in pixels, times p's cosine,
 * which caustic_eye_factor multiplies in. */
static double camera_density(const camera_frame *cam, const rt_scene *scene, rt_vec3 p,
                             double *r2_out, double *cos_out)
{
    rt_vec3 v = vec3_sub(p, cam->position);
    double r2 = vec3_norm2(v);
    double cos_theta = vec3_dot(v, cam->forward) / sqrt(r2);
    *r2_out = r2;
    *cos_out = cos_theta;
    if (!(cos_theta > 0.0))
        return 0.0;
    return cam->image_distance * cam->image_distance /
           ((double)scene->width * scene->height * r2 * cos_theta * cos_theta * cos_theta);
}

/* Light tracing: the light path's end z seen by the camera, splatted with
 * the pixel filter onto the pixels whose samples could have seen it. */
static void caustic_splat(const render_context *ctx, const light_vertex *lv, uint32_t index,
                          splat_list *splats, uint64_t *rays)
{
    const camera_frame *cam = &ctx->camera;
    const rt_scene *scene = ctx->scene;
    double r2, cos_theta;
    double density = camera_density(cam, scene, lv->h.point, &r2, &cos_theta);
    if (!(density > 0.0))
        return;
    rt_vec3 v = vec3_sub(lv->h.point, cam->position);
    double r = sqrt(r2);
    rt_vec3 dir = vec3_scale(v, 1.0 / r); /* camera → z */
    double along = r * cos_theta;
    double start_distance = camera_near_distance(cam, cos_theta);
    if (r <= start_distance)
        return; /* before the near plane or sphere, where camera rays start */
    double px = cam->half_width + vec3_dot(v, cam->right) * cam->image_distance / along;
    double py = cam->half_height - vec3_dot(v, cam->up) * cam->image_distance / along;
    rt_filter_type filter = ctx->settings.filter;
    double radius = pixel_filter_radius(filter);
    if (!(px > -radius && px < scene->width + radius && py > -radius && py < scene->height + radius))
        return;
    rt_vec3 wo_z = vec3_neg(dir);
    rt_vec3 f_z;
    double z_pdf, cos_wi;
    if (!light_vertex_toward(ctx, lv, wo_z, &f_z, &z_pdf, &cos_wi))
        return;
    rt_vec3 start = vec3_madd(cam->position, dir, start_distance);
    rt_vec3 origin = offset_origin(lv->h.point, facing_normal(lv->h.normal, dir), lv->h.scale);
    if (!segment_clear(ctx, origin, start, lv->h.time, rays))
        return;
    double ratio = caustic_eye_factor(density, fabs(vec3_dot(wo_z, lv->h.normal)), z_pdf, cos_wi) /
                   lv->density;
    double weight = 1.0 / (1.0 + ratio * ratio);
    /* Importance of a pinhole in pixel units, d²/(r²cos³θ), and |cos| at z:
     * then one share of the W·H light paths a sample index has. */
    double scale = fabs(vec3_dot(wo_z, lv->h.normal)) / cos_wi * cam->image_distance *
                   cam->image_distance / (r2 * cos_theta * cos_theta * cos_theta) * weight /
                   ((double)scene->width * scene->height);
    rt_vec3 value = vec3_scale(vec3_mul(f_z, lv->beta), scale);
    int x0 = (int)floor(px - radius), y0 = (int)floor(py - radius);
    for (int y = y0 < 0 ? 0 : y0; y <= (int)(py + radius) && y < scene->height; y++) {
        double wy = pixel_filter_pdf(filter, py - (y + 0.5));
        for (int x = x0 < 0 ? 0 : x0; wy > 0.0 && x <= (int)(px + radius) && x < scene->width; x++) {
            double wx = pixel_filter_pdf(filter, px - (x + 0.5));
            if (wx > 0.0)
                film_splat_push(splats, (uint32_t)(y * scene->width + x), index,
                                vec3_scale(value, wx * wy));
        }
    }
}

/* What a ray that leaves the scene sees: the environment, weighted against
 * the environment samples of next_event when the ray was drawn by a BSDF
 * at a point that took one (`mis`), or the background. */
static rt_vec3 escaped(const render_context *ctx, const rt_ray *ray, bool mis, double bsdf_pdf)
{
    if (!ctx->has_environment)
        return ctx->scene->background;
    double light_pdf;
    rt_vec3 radiance = environment_light_eval(&ctx->environment, ray->direction, mis ? &light_pdf : NULL);
    return mis ? vec3_scale(radiance, power_heuristic(bsdf_pdf, light_pdf)) : radiance;
}

rt_vec3 integrator_path(const render_context *ctx, const camera_sample *camera,
                        const sampler *s, splat_list *splats, path_features *features,
                        uint64_t *rays)
{
    if (ctx->media_count > 0)
        return integrator_volpath(ctx, camera, s, features, rays); /* README "Media" */
    const rt_ray *camera_ray = &camera->ray;
    const rt_scene *scene = ctx->scene;
    const bool nee = ctx->plan.light_sampling;
    rt_vec3 radiance = vec3_splat(0.0), throughput = vec3_splat(1.0);
    rt_ray ray = *camera_ray;
    bool specular_before = true; /* the camera "sees" emitters with full weight */
    double bsdf_pdf_before = 0.0;
    rt_vec3 point_before = ray.origin, normal_before = ray.direction;
    int object_before = -1;
    /* Caustic connections: the sample's light path, and for a chain z S+
     * the eye path is following, P_eye/P_light's known factors. */
    light_vertex lv[CAUSTIC_MAX_VERTICES];
    int light_vertex_count = 0;
    if (ctx->caustics.pair_count > 0) {
        /* Hashed numbers: stratifying the light paths measured no better
         * (relMSE 0.0486 either way on cornell at 16 spp) and Sobol
         * coordinates cost ~3× a hash. */
        sampler ls = sampler_stream(s, CAUSTIC_STREAM);
        ls.type = RT_SAMPLER_INDEPENDENT;
        light_vertex_count = caustic_path_trace(&ctx->caustics, &ctx->geometry, scene,
                                                ctx->area_lights, &ls, camera_ray->time, lv, rays);
        for (int k = 0; splats && k < light_vertex_count; k++)
            caustic_splat(ctx, &lv[k], s->index, splats, rays);
    }
    /* Feature buffers (path_features.c): zero unless a vertex records them. */
    bool features_pending = features != NULL;
    if (features)
        *features = (path_features){{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0};
    bool caustic_chain = false;    /* at a chain z S+ that a connection could make */
    double caustic_factor = 0.0;   /* caustic_eye_factor at z */
    bool caustic_chain2 = false;   /* at a chain z2 S+ z1 S+ that one could make */
    double caustic_factor2 = 0.0;  /* caustic_factor at z2 / z1's caustic_bounce_ratio */
    int chain_before_z1 = 0;       /* specular vertices between z2 and z1 */
    int delta_run = 0;             /* specular vertices since the last other one */
    bool diffuse_before = false;   /* the previous vertex was diffuse */
    rt_vec3 diffuse_point = ray.origin;
    /* max_depth counts scattering events, as in pbrt: 1 is direct light. The
     * segment after the last event is still traced for the emitter it may
     * hit, which is the BSDF half of that event's MIS pair. */
    for (int bounce = 0;; bounce++) {
        (*rays)++;
        hit h;
        /* The bounce's BSDF numbers do not depend on the hit: drawn first,
         * their scrambles overlap the intersection instead of following it
         * (2–4 % of a path-traced sample, same numbers). */
        double u, v;
        sampler_get2(s, bounce_dim(bounce, DIM_BSDF_U), &u, &v);
        if (!context_intersect(ctx, &ray, bounce == 0 ? camera : NULL, &h)) {
            radiance = vec3_add(radiance, vec3_mul(throughput, escaped(ctx, &ray, nee && !specular_before,
                                                                       bsdf_pdf_before)));
            if (ctx->punctual.sun_count > 0) {
                /* A BSDF sample into a sun's cone: the other half of its MIS. */
                bool mis = nee && !specular_before;
                rt_vec3 sun = punctual_suns_seen(&ctx->punctual, ray.direction, mis, bsdf_pdf_before);
                radiance = vec3_add(radiance, vec3_mul(throughput, sun));
            }
            break;
        }
        rt_material textured;
        const rt_material *m = hit_material(scene, &h, &textured);
        if (features_pending)
            features_pending = path_features_record(features, ctx, m, &h, ray.direction, bounce == 0);
        if (!vec3_is_zero(m->emission)) {
            int light = light_set_of_hit(&ctx->lights, &h);
            double weight = 1.0;
            if (nee && !specular_before && light >= 0) {
                /* What next_event at the previous vertex would have given this
                 * direction: the pick's pmf times the light's solid-angle pdf. */
                double light_pdf = light_set_pdf(&ctx->lights, light, point_before, object_before,
                                                 ray.direction, h.point) *
                                   light_set_pmf(&ctx->lights, point_before, normal_before, light);
                weight = power_heuristic(bsdf_pdf_before, light_pdf);
            } else if ((caustic_chain || caustic_chain2) && specular_before && light >= 0 &&
                       light < ctx->lights.sphere_count &&
                       vec3_dot(ray.direction, h.normal) < 0.0) {
                /* A light path could have made this path only within its
                 * chain limit (caustic_paths.max_chain). */
                int events = caustic_chain ? delta_run : chain_before_z1 + 1 + delta_run;
                double density = events > ctx->caustics.max_chain
                                     ? 0.0
                                     : caustic_density(&ctx->caustics, ctx->area_lights, light,
                                                       object_before, h.point,
                                                       vec3_neg(ray.direction), scene);
                if (density > 0.0) {
                    double r = (caustic_chain ? caustic_factor : caustic_factor2) / density;
                    weight = r * r / (1.0 + r * r);
                }
            }
            radiance = vec3_add(radiance, vec3_scale(vec3_mul(throughput, m->emission), weight));
        }
        if (bounce == ctx->plan.max_depth)
            break;
        rt_vec3 wo = vec3_neg(ray.direction);
        rt_vec3 shading_as_hit = h.shading;
        h.shading = hit_shading_normal(&h, wo);
        rt_vec3 n_facing = facing_normal(h.normal, ray.direction);
        shading_frame frame = material_frame(m, h.shading, h.tangent);
        if (nee && !material_is_delta(m))
            radiance = vec3_add(radiance, vec3_mul(throughput, next_event(ctx, &h, &frame, wo, n_facing, m,
                                                                           s, bounce, rays)));
        /* Events: this vertex's bounce + 1, then z, then the chain. */
        for (int k = 0; k < light_vertex_count && !material_is_delta(m); k++)
            if (bounce + 2 + lv[k].chain <= ctx->plan.max_depth)
                radiance = vec3_add(radiance, vec3_mul(throughput, caustic_connect(ctx, &h, &frame, wo, m,
                                                                                   &lv[k], rays)));
        bsdf_sample bs;
        double lobe = material_needs_lobe_pick(m) ? sampler_get(s, bounce_dim(bounce, DIM_LOBE_PICK)) : 0.0;
        if (!material_sample(m, wo, &frame, u, v, lobe, &bs))
            break;
        if (!shading_side_agrees(&h, h.shading, bs.direction))
            break; /* through the geometric surface: a shading-normal leak */
        throughput = vec3_mul(throughput, bs.weight);
        if (bounce + 1 >= ctx->settings.rr_depth) {
            /* Russian roulette: survive with the throughput's largest channel
             * (capped so bright paths still terminate), reweight survivors. */
            double survive = fmin(0.95, vec3_max_component(throughput));
            if (sampler_get(s, bounce_dim(bounce, DIM_ROULETTE)) >= survive)
                break;
            throughput = vec3_scale(throughput, 1.0 / survive);
        }
        if (!material_is_delta(m)) {
            /* z1 of x z2 S+ z1 S+ L, whose z2 (where caustic_chain was set)
             * an extended light path reaches: z1's bounce drawn the other way. */
            caustic_chain2 = false;
            if (caustic_chain && !diffuse_before && !bs.specular) {
                double ratio = caustic_bounce_ratio(m, &h, shading_as_hit, bs.direction, wo);
                caustic_chain2 = ratio > 0.0;
                caustic_factor2 = caustic_factor / ratio;
                chain_before_z1 = delta_run;
            }
            /* A specular lobe's direction (a smooth coat) is one the light
             * path's connection, which evaluates the rest, never takes. */
            caustic_chain = diffuse_before && !bs.specular;
            if (bounce == 0 && splats && ctx->caustics.pair_count > 0 && !bs.specular) {
                /* z seen by the camera: its pdf is the camera's density. */
                double r2, cos_theta;
                caustic_factor = caustic_eye_factor(
                    camera_density(&ctx->camera, scene, h.point, &r2, &cos_theta),
                    fabs(vec3_dot(wo, h.normal)), bs.pdf, fabs(vec3_dot(bs.direction, h.normal)));
                caustic_chain = caustic_factor > 0.0;
            } else if (caustic_chain)
                caustic_factor = caustic_eye_factor(
                    bsdf_pdf_before / vec3_norm2(vec3_sub(h.point, diffuse_point)),
                    fabs(vec3_dot(wo, h.normal)), bs.pdf, fabs(vec3_dot(bs.direction, h.normal)));
            diffuse_point = h.point;
        }
        diffuse_before = !material_is_delta(m);
        delta_run = diffuse_before ? 0 : delta_run + 1;
        bool same_side = vec3_dot(bs.direction, n_facing) > 0.0;
        /* next_event samples lights on wo's side only: an emitter reached
         * through the surface (rough glass) is this sample's alone. */
        specular_before = bs.specular || !same_side;
        bsdf_pdf_before = bs.pdf;
        object_before = h.object;
        normal_before = n_facing;
        ray.origin = offset_origin(h.point, same_side ? n_facing : vec3_neg(n_facing), h.scale);
        ray.direction = bs.direction;
        /* The MIS pdf of an emitter hit next must be the light pdf from the
         * point light samples were drawn from: the offset origin, which lies
         * unambiguously on one side of every surface (light.c's bounds). */
        point_before = ray.origin;
    }
    return radiance;
}
