/* caustic.h — light paths that leave a spherical light through mirror and
 * glass spheres, and the density with which they are drawn, for the path
 * integrator's caustic connections (integrator_path.c).
 *
 * A diffuse point lit through a glass ball, or by a mirror's image of a
 * light, receives that light along a path z S+ L: unidirectional path
 * tracing finds it only when z's BSDF sample enters the sphere and the
 * specular chain then happens to end on the light; the shadow ray of
 * next-event estimation stops at the glass. On the course's box those rare,
 * bright paths are most of the variance left after NEE + MIS. A light path
 * finds them the other way round: it leaves the light toward a specular
 * sphere, follows the specular chain deterministically and stops at the
 * first diffuse point z, which any diffuse vertex of the eye path can then
 * be joined to by one shadow ray (bidirectional path tracing's connection,
 * restricted to light paths of the form L S+ D).
 *
 * Such a path x z S+ L can be made both ways, so the two are combined by the
 * power heuristic. The ratio of their densities needs only local quantities:
 * the specular chain's Jacobian is the same in both directions and cancels,
 * as do the Fresnel choices (R and T are symmetric). */
#ifndef RT_CAUSTIC_H
#define RT_CAUSTIC_H

#include <stdbool.h>
#include <stdint.h>

#include "light.h"
#include "sampler.h"
#include "scene.h"

/* The light sphere's points c + R·n with n·axis ≥ cos_min. */
typedef struct light_cap {
    rt_vec3 axis;
    double cos_min;
} light_cap;

/* At most: the side facing the sphere, and the parts beyond spheres that cut
 * the light (smallpt's ceiling). Further cuts are left out of the bound:
 * that only costs light paths that start inside an object and are dropped. */
#define CAUSTIC_MAX_CAPS 4

/* A light and a specular sphere that light paths start toward. */
typedef struct caustic_pair {
    int light;  /* area light index */
    int sphere; /* index in rt_scene.spheres */
    double probability, cumulative;
    light_cap caps[CAUSTIC_MAX_CAPS];
    int cap_count;
    int sampled_cap; /* the smallest: points are drawn on it */
    double cap_pdf;  /* 1 / its area */
} caustic_pair;

/* Small scenes only: every eye vertex may connect, and the pairs are
 * scanned linearly. */
#define CAUSTIC_MAX_PAIRS 64

typedef struct caustic_paths {
    /* A sample traces its light path with this probability (the scene's
     * caustic_paths): part of every density below. */
    double trace_probability;
    caustic_pair pairs[CAUSTIC_MAX_PAIRS];
    int pair_count; /* 0: no caustic connections */
    int max_chain;  /* most specular vertices a light path may cross */
} caustic_paths;

/* Pairs every area light with the scene's non-emissive mirror and glass
 * spheres outside it; none when there are more than CAUSTIC_MAX_PAIRS. */
void caustic_paths_init(caustic_paths *c, const rt_scene *scene, const area_light *lights,
                        int light_count, int max_depth, double trace_probability);

/* The end of a light path: a non-specular point z reached from the light
 * through `chain` scattering events (the specular vertices, and for a
 * path extended through a first diffuse point z1, z1 and the specular
 * vertices on each side of it). */
typedef struct light_vertex {
    hit h;
    rt_vec3 wi;      /* unit, from z back along the path toward the light */
    rt_vec3 beta;    /* flux weight: L_e / density */
    double density;  /* pair probability · point pdf · direction pdf / cos at the light,
                      * for an extended path times z1's light_over_eye_pdf */
    int chain;
} light_vertex;

/* The light paths' ends: z1 of L S+ z1, and z2 of L S+ z1 S+ z2 when z1's
 * diffuse bounce went on through a second specular chain. */
#define CAUSTIC_MAX_VERTICES 2

/* Traces one light path with the sample's own stream of numbers: how many
 * of its ends (0 to CAUSTIC_MAX_VERTICES, in out[]) a connection can use. */
int caustic_path_trace(const caustic_paths *c, const scene_geometry *g, const rt_scene *scene,
                       const area_light *lights, const sampler *s, double time,
                       light_vertex out[CAUSTIC_MAX_VERTICES], uint64_t *rays);

/* A light path's diffuse bounce at z1 (between the chain toward the light
 * and the chain toward z2) is drawn from the light's side; the eye path
 * that makes the same path draws it the other way. This is the ratio of
 * the two per projected solid angle, (pdf(to_eye | to_light) / cos_eye) /
 * (pdf(to_light | to_eye) / cos_light), with geometric cosines: the factor
 * z1 puts into the light path's density. 0 when the light path cannot
 * bounce there (a specular lobe, a side where the shading normal
 * disagrees, light going through the surface); INFINITY when only the light
 * path can. `shading` is z1's shading normal as the hit gave it. */
double caustic_bounce_ratio(const rt_material *m, const hit *z1, rt_vec3 shading, rt_vec3 to_light,
                            rt_vec3 to_eye);

/* The density `density` above of a light path that left light `light` at y
 * in `direction` and first met sphere `sphere`; 0 if light paths never do. */
double caustic_density(const caustic_paths *c, const area_light *lights, int light, int sphere,
                       rt_vec3 y, rt_vec3 direction, const rt_scene *scene);

#endif
