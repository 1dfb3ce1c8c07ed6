/* light.h — the lights an integrator samples: point lights (delta) and
 * spherical area lights (every emissive sphere), with solid-angle pdfs. */
#ifndef RT_LIGHT_H
#define RT_LIGHT_H

#include <float.h>
#include <stdbool.h>

#include "ray.h"

/* Where a spherical light can be reached from, given another sphere S whose
 * surface cuts it (or that contains it): a straight segment from a point on
 * one side of S's surface to a point on the other crosses that surface, so
 * only the part of the light on the shading point's side of S can send it
 * light directly. Each part is bounded by a sphere (centre, radius); radius
 * 0 means "nothing of the light is on that side". */
typedef struct light_constraint {
    int sphere;     /* S's index in rt_scene.spheres */
    rt_vec3 center; /* of S */
    double radius2; /* of S */
    rt_vec3 inside_center, outside_center;
    double inside_radius, outside_radius;
} light_constraint;

/* A light keeps the first LIGHT_MAX_CONSTRAINTS spheres (in index order)
 * that cut or contain it. Any subset is still a bound of the reachable part
 * (the part reachable from p lies in every constraint's part on p's side),
 * so sampling stays unbiased; more cuts would only tighten the bound, at a
 * cost of memory and of time per sample that grows with their number (ten
 * thousand coincident lights cut one another 10^8 times). The caustic
 * paths' caps (caustic.c) use the same ones: a light path that starts
 * inside a sphere left out is stopped by it and dropped, as for the cuts
 * beyond CAUSTIC_MAX_CAPS. */
#define LIGHT_MAX_CONSTRAINTS 64

/* Whether NEE samples a surface of material m as an area light: it emits, and
 * uniformly, so that a light sample's radiance is the material's emission. An
 * emission texture (glTF emissive) or an alpha cutout would make the
 * radiance at the sampled point differ from it, so such emitters are left to
 * BSDF sampling, which sees them exactly (weight 1): unbiased, only noisier. */
static inline bool material_is_area_light(const rt_material *m)
{
    return !vec3_is_zero(m->emission) && m->emission_texture == 0 && m->alpha_mode != RT_ALPHA_MASK;
}

typedef struct area_light {
    int sphere; /* index in rt_scene.spheres */
    rt_vec3 center;
    double radius;
    rt_vec3 radiance;
    light_constraint *constraints;
    /* The constraints' indices by the smaller of their two parts' radii,
     * ascending (ties in index order): light_target's scan stops early. */
    int *aim_order;
    int constraint_count;
} area_light;

/* One light per emissive sphere of `scene`, in sphere order, each with the
 * first LIGHT_MAX_CONSTRAINTS spheres (in index order) that cut or contain
 * it, found through a BVH over the spheres that skips subtrees lying inside
 * the light: O((L + S) log S + the pairs whose boxes meet near a light's
 * surface) rather than a scan of every sphere for every light. `lights` has
 * room for every emissive sphere; light_of_sphere[i] is sphere i's light or
 * -1. *count lights hold constraints to free (area_light_free), also on
 * failure (RT_ERR_NOMEM). */
rt_status area_lights_init(area_light *lights, int *count, int *light_of_sphere,
                           const rt_scene *scene);
void area_light_free(area_light *light);

typedef struct light_sample {
    rt_vec3 direction; /* unit, from the shading point toward the light */
    double distance;   /* to the sampled point on the light */
    rt_vec3 radiance;  /* arriving radiance (area) or irradiance factor I/(4πd²) (point) */
    double pdf;        /* solid angle; 0 for a point light */
} light_sample;

/* Samples a direction toward the sphere light as seen from p: uniform in
 * the cone it subtends (from outside), uniform over all directions (from
 * inside). False when p lies on the light itself (`object` is the light's
 * sphere): such a point gets the light's radiance by BSDF sampling alone. */
bool area_light_sample(const area_light *light, rt_vec3 p, int object, double u, double v,
                       light_sample *out);

/* The pdf area_light_sample would give to `direction` from p. */
double area_light_pdf(const area_light *light, rt_vec3 p, int object, rt_vec3 direction);

#endif
