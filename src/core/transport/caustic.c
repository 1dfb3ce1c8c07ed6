/* caustic.c — the light paths of caustic.h: where they start (a cap of the
 * light facing a specular sphere, within the parts of the light that other
 * spheres do not hide), how they are drawn, and their density. */
#include "../internal/caustic.h"

#include <stdlib.h>

#include "../internal/material.h"
#include "../internal/sampling.h"
#include "../internal/shading.h"
#include "../internal/sphere.h"

/* Dimensions of a light path's own stream (sampler_stream). */
enum {
    DIM_CAP_U = 0,
    DIM_CAP_V = 1,
    DIM_PAIR_PICK = 2,
    DIM_TRACE = 3,
    DIM_CONE_U = 4,
    DIM_CONE_V = 5,
    DIM_CHAIN = 6
};

/* … and of its diffuse bounce's stream (extend_light_path), whose second
 * chain reads DIM_CHAIN + k of the same stream. */
enum { DIM_BOUNCE_U = 0, DIM_BOUNCE_V = 1, DIM_BOUNCE_LOBE = 2 };

static bool on_caps(const caustic_pair *p, rt_vec3 n)
{
    for (int i = 0; i < p->cap_count; i++)
        if (vec3_dot(n, p->caps[i].axis) < p->caps[i].cos_min)
            return false;
    return true;
}

/* Adds a cap; when the list is full, it replaces the largest cap after the
 * first (the side facing the sphere) if it is smaller: the small caps are
 * the ones that bound the light paths' start (smallpt's light is cut by
 * four walls and the ceiling, and only the ceiling's cap, a 3.6e-3 share of
 * the facing side, is where paths can leave the light). */
static void add_cap(caustic_pair *p, rt_vec3 axis, double cos_min)
{
    if (p->cap_count < CAUSTIC_MAX_CAPS) {
        p->caps[p->cap_count++] = (light_cap){axis, cos_min};
        return;
    }
    int largest = 1;
    for (int i = 2; i < p->cap_count; i++)
        if (p->caps[i].cos_min < p->caps[largest].cos_min)
            largest = i;
    if (cos_min > p->caps[largest].cos_min)
        p->caps[largest] = (light_cap){axis, cos_min};
}

/* The caps of `light` that can send light straight to sphere `target`:
 * the side facing it (a point whose tangent plane leaves all of the sphere
 * behind cannot), and for each sphere O cutting the light, the part on the
 * target's side of O's surface. False if no part can. The spheres that cut
 * or contain the light are its constraints (light.c), in index order; the
 * target, outside the light, is never one of them. */
static bool pair_caps(caustic_pair *p, const rt_scene *scene, const area_light *light,
                      const rt_sphere *target)
{
    rt_vec3 to_target = vec3_sub(target->center, light->center);
    double D = vec3_norm(to_target), R = light->radius;
    p->cap_count = 0;
    add_cap(p, vec3_scale(to_target, 1.0 / D), (R - target->radius) / D);
    for (int j = 0; j < light->constraint_count; j++) {
        const rt_sphere *o = &scene->spheres[light->constraints[j].sphere];
        double d = vec3_norm(vec3_sub(o->center, light->center)), r = o->radius;
        bool target_inside = vec3_norm2(vec3_sub(target->center, o->center)) < r * r;
        if (d + R <= r) { /* O contains the light */
            if (!target_inside)
                return false;
            continue;
        }
        /* O cuts the light: the surfaces meet on the plane x along u from
         * the light's centre (as in light.c); O's side of it is inside O. */
        rt_vec3 u = vec3_scale(vec3_sub(o->center, light->center), 1.0 / d);
        double x = ((d - r) * (d + r) + R * R) / (2.0 * d);
        if (target_inside)
            add_cap(p, u, x / R);
        else
            add_cap(p, vec3_neg(u), -x / R);
    }
    p->sampled_cap = 0;
    for (int i = 1; i < p->cap_count; i++)
        if (p->caps[i].cos_min > p->caps[p->sampled_cap].cos_min)
            p->sampled_cap = i;
    double cos_min = fmax(-1.0, p->caps[p->sampled_cap].cos_min);
    if (cos_min >= 1.0)
        return false;
    p->caps[p->sampled_cap].cos_min = cos_min;
    p->cap_pdf = 1.0 / (2.0 * M_PI * R * R * (1.0 - cos_min));
    return true;
}

/* A sphere light paths start toward: mirror or glass, not emitting. */
static bool is_caustic_target(const rt_scene *scene, int sphere)
{
    const rt_material *m = &scene->materials[scene->spheres[sphere].material];
    return material_is_delta(m) && vec3_is_zero(m->emission);
}

void caustic_paths_init(caustic_paths *c, const rt_scene *scene, const area_light *lights,
                        int light_count, int max_depth, double trace_probability)
{
    c->pair_count = 0;
    c->trace_probability = trace_probability;
    c->max_chain = max_depth - 2; /* an eye vertex, z, the chain, the light */
    if (c->max_chain < 1)
        return;
    /* The mirror and glass spheres first: a scan of every sphere for every
     * light would cost lights × spheres. Without memory for the list, the
     * scan (the same pairs, slower). */
    int *specular = malloc(sizeof *specular * (size_t)(scene->sphere_count + 1));
    int candidate_count = 0;
    for (int i = 0; specular && i < scene->sphere_count; i++)
        if (is_caustic_target(scene, i))
            specular[candidate_count++] = i;
    if (!specular)
        candidate_count = scene->sphere_count;
    double total = 0.0;
    for (int l = 0; l < light_count; l++)
        for (int k = 0; k < candidate_count; k++) {
            int i = specular ? specular[k] : k;
            const rt_sphere *s = &scene->spheres[i];
            const area_light *light = &lights[l];
            double D = vec3_norm(vec3_sub(s->center, light->center));
            if (!is_caustic_target(scene, i) || !(D > light->radius + s->radius))
                continue;
            if (c->pair_count == CAUSTIC_MAX_PAIRS) {
                c->pair_count = 0;
                free(specular);
                return;
            }
            caustic_pair *p = &c->pairs[c->pair_count];
            *p = (caustic_pair){.light = l, .sphere = i};
            if (!pair_caps(p, scene, light, s))
                continue;
            /* Roughly the power the light sends at the sphere. */
            p->probability = vec3_luminance(light->radiance) / p->cap_pdf * s->radius * s->radius / (D * D);
            total += p->probability;
            c->pair_count++;
        }
    free(specular);
    if (!(total > 0.0)) {
        c->pair_count = 0;
        return;
    }
    double cumulative = 0.0;
    for (int i = 0; i < c->pair_count; i++) {
        c->pairs[i].probability /= total;
        cumulative += c->pairs[i].probability;
        c->pairs[i].cumulative = cumulative;
    }
}

/* 1/(2π(1 − cos θmax)) of the cone sphere s subtends from y, and its axis. */
static double cone_pdf_toward(const rt_sphere *s, rt_vec3 y, rt_vec3 *axis, double *one_minus_cos)
{
    rt_vec3 w = vec3_sub(s->center, y);
    double d2 = vec3_norm2(w);
    double sin2 = s->radius * s->radius / d2;
    *axis = vec3_scale(w, 1.0 / sqrt(d2));
    *one_minus_cos = sin2 / (1.0 + sqrt(fmax(0.0, 1.0 - sin2)));
    return 1.0 / (2.0 * M_PI * *one_minus_cos);
}

static rt_vec3 frame_to_world(rt_vec3 axis, rt_vec3 local)
{
    rt_vec3 t, b;
    vec3_basis(axis, &t, &b);
    return vec3_normalize(
        vec3_add(vec3_add(vec3_scale(t, local.x), vec3_scale(b, local.y)), vec3_scale(axis, local.z)));
}

/* Follows a specular chain from `ray` to the first non-specular point,
 * multiplying *beta by the chain's weights; its Fresnel choices read
 * DIM_CHAIN + k of s. The chain must start on sphere `first` (−1: on any
 * specular surface) and have 1 to `limit` vertices; false otherwise or if
 * the path leaves the scene. */
static bool follow_chain(const scene_geometry *g, const rt_scene *scene, const sampler *s,
                         rt_ray ray, int first, int limit, light_vertex *end, uint64_t *rays)
{
    for (int chain = 0;; chain++) {
        (*rays)++;
        hit h;
        if (!scene_intersect(g, &ray, 0.0, INFINITY, &h))
            return false;
        if (chain == 0 && first >= 0 && (h.kind != HIT_SPHERE || h.object != first))
            return false; /* another object first: that pair's path, not this one's */
        rt_material textured;
        const rt_material *m = hit_material(scene, &h, &textured);
        rt_vec3 wo = vec3_neg(ray.direction);
        if (!material_is_delta(m)) {
            end->h = h;
            end->wi = wo;
            end->chain = chain;
            return chain > 0;
        }
        if (chain == limit)
            return false;
        h.shading = hit_shading_normal(&h, wo);
        bsdf_sample bs;
        shading_frame frame = material_frame(m, h.shading, h.tangent);
        if (!material_sample(m, wo, &frame, 0.5, 0.5, sampler_get(s, DIM_CHAIN + chain), &bs))
            return false;
        end->beta = vec3_mul(end->beta, bs.weight);
        rt_vec3 n_facing = vec3_dot(h.normal, ray.direction) < 0.0 ? h.normal : vec3_neg(h.normal);
        bool same_side = vec3_dot(bs.direction, n_facing) > 0.0;
        ray.origin = offset_origin(h.point, same_side ? n_facing : vec3_neg(n_facing), h.scale);
        ray.direction = bs.direction;
    }
}

double caustic_bounce_ratio(const rt_material *m, const hit *z1, rt_vec3 shading, rt_vec3 to_light,
                            rt_vec3 to_eye)
{
    double cos_light = vec3_dot(to_light, z1->normal), cos_eye = vec3_dot(to_eye, z1->normal);
    if (material_is_delta(m) || !((cos_light > 0.0) == (cos_eye > 0.0)) || cos_light == 0.0 ||
        cos_eye == 0.0 || !shading_side_agrees(z1, shading, to_light) ||
        !shading_side_agrees(z1, shading, to_eye))
        return 0.0;
    shading_frame frame = material_frame(m, shading, z1->tangent);
    double pdf_light = material_pdf(m, to_light, to_eye, &frame);
    double pdf_eye = material_pdf(m, to_eye, to_light, &frame);
    if (!(pdf_light > 0.0))
        return 0.0;
    if (!(pdf_eye > 0.0))
        return INFINITY;
    return (pdf_light / fabs(cos_eye)) / (pdf_eye / fabs(cos_light));
}

/* Stream of a light path's diffuse bounce and second chain (sampler_stream). */
#define SECOND_CHAIN_STREAM 0x5a325332u

/* The light path on from its end z1: a diffuse bounce drawn by z1's BSDF
 * from the light's side, then a second specular chain to z2. Radiance
 * leaving z1 toward the chain is f·|cos_s θ_light| · beta / cos θ_light
 * (the flux crossed the geometric surface), and the bounce's density
 * pdf / cos θ_eye turns it into flux at z2; the density gains z1's
 * caustic_bounce_ratio, so that the MIS ratio against the eye path keeps the
 * form of the one-chain path's (integrator_path.c). */
static bool extend_light_path(const caustic_paths *c, const scene_geometry *g, const rt_scene *scene,
                              const sampler *s, double time, const light_vertex *z1, hit z1_hit,
                              light_vertex *out, uint64_t *rays)
{
    int limit = c->max_chain - 1 - z1->chain;
    if (limit < 1)
        return false;
    rt_material textured;
    const rt_material *m = hit_material(scene, &z1_hit, &textured);
    sampler bounce = sampler_stream(s, SECOND_CHAIN_STREAM);
    double u, v;
    sampler_get2(&bounce, DIM_BOUNCE_U, &u, &v);
    shading_frame frame = material_frame(m, z1_hit.shading, z1_hit.tangent);
    bsdf_sample bs;
    if (!material_sample(m, z1->wi, &frame, u, v, sampler_get(&bounce, DIM_BOUNCE_LOBE), &bs) ||
        bs.specular)
        return false;
    double ratio = caustic_bounce_ratio(m, &z1_hit, z1_hit.shading, z1->wi, bs.direction);
    if (!(ratio > 0.0))
        return false;
    double cos_light = fabs(vec3_dot(z1->wi, z1_hit.normal));
    double cos_eye = fabs(vec3_dot(bs.direction, z1_hit.normal));
    rt_vec3 f = material_eval(m, bs.direction, z1->wi, &frame);
    out->beta = vec3_scale(vec3_mul(f, z1->beta), cos_eye / (cos_light * material_pdf(m, z1->wi, bs.direction, &frame)));
    out->density = z1->density * ratio;
    rt_vec3 n_facing = vec3_dot(z1_hit.normal, bs.direction) > 0.0 ? z1_hit.normal : vec3_neg(z1_hit.normal);
    rt_ray ray = {offset_origin(z1_hit.point, n_facing, z1_hit.scale), bs.direction, time};
    if (!follow_chain(g, scene, &bounce, ray, -1, limit, out, rays))
        return false;
    out->h.shading = hit_shading_normal(&out->h, out->wi);
    out->chain += 1 + z1->chain;
    return true;
}

int caustic_path_trace(const caustic_paths *c, const scene_geometry *g, const rt_scene *scene,
                       const area_light *lights, const sampler *s, double time,
                       light_vertex out[CAUSTIC_MAX_VERTICES], uint64_t *rays)
{
    if (sampler_get(s, DIM_TRACE) >= c->trace_probability)
        return 0;
    double pick = sampler_get(s, DIM_PAIR_PICK);
    int k = 0;
    while (k < c->pair_count - 1 && pick >= c->pairs[k].cumulative)
        k++;
    const caustic_pair *p = &c->pairs[k];
    const area_light *light = &lights[p->light];
    const rt_sphere *target = &scene->spheres[p->sphere];

    double u, v;
    sampler_get2(s, DIM_CAP_U, &u, &v);
    const light_cap *cap = &p->caps[p->sampled_cap];
    rt_vec3 n = frame_to_world(cap->axis, sample_cone(u, v, 1.0 - cap->cos_min));
    if (!on_caps(p, n))
        return 0; /* a part another sphere hides */
    rt_vec3 y = vec3_madd(light->center, n, light->radius);
    rt_vec3 axis;
    double one_minus_cos;
    double cone_pdf = cone_pdf_toward(target, y, &axis, &one_minus_cos);
    sampler_get2(s, DIM_CONE_U, &u, &v);
    rt_vec3 direction = frame_to_world(axis, sample_cone(u, v, one_minus_cos));
    double cos_y = vec3_dot(n, direction);
    if (!(cos_y > 0.0))
        return 0;
    light_vertex *z1 = &out[0];
    z1->density = c->trace_probability * p->probability * p->cap_pdf * cone_pdf / cos_y;
    z1->beta = vec3_scale(light->radiance, 1.0 / z1->density);
    rt_ray ray = {offset_origin(y, n, vec3_max_abs(light->center) + light->radius), direction, time};
    if (!follow_chain(g, scene, s, ray, p->sphere, c->max_chain, z1, rays))
        return 0;
    hit z1_hit = z1->h; /* its shading normal as the hit gave it */
    z1->h.shading = hit_shading_normal(&z1->h, z1->wi);
    return 1 + extend_light_path(c, g, scene, s, time, z1, z1_hit, &out[1], rays);
}

double caustic_density(const caustic_paths *c, const area_light *lights, int light, int sphere,
                       rt_vec3 y, rt_vec3 direction, const rt_scene *scene)
{
    for (int k = 0; k < c->pair_count; k++) {
        const caustic_pair *p = &c->pairs[k];
        if (p->light != light || p->sphere != sphere)
            continue;
        const area_light *l = &lights[light];
        rt_vec3 n = vec3_normalize(vec3_sub(y, l->center));
        double cos_y = vec3_dot(n, direction);
        if (!on_caps(p, n) || !(cos_y > 0.0))
            return 0.0;
        rt_vec3 axis;
        double one_minus_cos;
        double cone_pdf = cone_pdf_toward(&scene->spheres[sphere], y, &axis, &one_minus_cos);
        if (1.0 - vec3_dot(direction, axis) > one_minus_cos)
            return 0.0;
        return c->trace_probability * p->probability * p->cap_pdf * cone_pdf / cos_y;
    }
    return 0.0;
}
