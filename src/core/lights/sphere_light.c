/* sphere_light.c — spherical lights (every emissive sphere).
 *
 * A spherical light is sampled by the solid angle it subtends (pbrt-v4
 * "Sampling Spheres"; the course's lecture 4 samples the visible cap): the
 * cone of half-angle θmax with sin θmax = R/d, pdf 1/(2π(1 − cos θmax)). Its
 * variance is far below area sampling, whose pdf spends half its points on
 * the far side of the sphere. */
#include "../internal/light.h"

#include <stdlib.h>

#include "../internal/bvh.h"
#include "../internal/sampling.h"
#include "../internal/sphere.h"

/* 1 − cos θmax for sin²θmax = x, without cancellation for small cones. */
static double one_minus_cos_from_sin2(double x) { return x / (1.0 + sqrt(max2(1.0 - x, 0.0))); }

/* Bounding sphere of the part of the light (centre C, radius R) beyond the
 * plane at signed distance x from C along unit u: the cap of height R − x
 * and rim radius a = √(R² − x²). For x ≥ 0 every cap point is within a of
 * the rim's centre; a bigger cap is bounded by the light itself. */
static void cap_bound(const area_light *light, rt_vec3 u, double x, rt_vec3 *center, double *radius)
{
    double R = light->radius;
    if (x >= R) {
        *center = light->center;
        *radius = 0.0;
    } else if (x >= 0.0) {
        *center = vec3_madd(light->center, u, x);
        *radius = sqrt((R - x) * (R + x));
    } else {
        *center = light->center;
        *radius = R;
    }
}

/* The constraint sphere `other` puts on the light (centre C, radius R),
 * false when it puts none: a sphere apart from the light, or inside it,
 * changes nothing. */
static bool constraint_of(const area_light *light, const rt_sphere *other, int index,
                          light_constraint *c)
{
    double d = vec3_norm(vec3_sub(other->center, light->center));
    double R = light->radius, r = other->radius;
    bool cuts = d < R + r && d > fabs(R - r);
    bool contains = d + R <= r;
    if (index == light->sphere || (!cuts && !contains))
        return false;
    c->sphere = index;
    c->center = other->center;
    c->radius2 = r * r;
    if (contains) {
        c->inside_center = light->center;
        c->inside_radius = R;
        c->outside_center = light->center;
        c->outside_radius = 0.0;
    } else {
        /* The circle where the surfaces meet lies at x along u from C:
         * x = (d² + R² − r²)/(2d), with d² − r² = (d − r)(d + r) to keep
         * the digits when both are huge (smallpt: 1e5). */
        rt_vec3 u = vec3_scale(vec3_sub(other->center, light->center), 1.0 / d);
        double x = ((d - r) * (d + r) + R * R) / (2.0 * d);
        cap_bound(light, u, x, &c->inside_center, &c->inside_radius);
        cap_bound(light, vec3_neg(u), -x, &c->outside_center, &c->outside_radius);
    }
    return true;
}

/* One light's search through the BVH: the smallest indices of the spheres
 * that put a constraint on it, at most LIGHT_MAX_CONSTRAINTS, ascending. */
typedef struct search {
    const rt_scene *scene;
    const area_light *light;
    int kept[LIGHT_MAX_CONSTRAINTS];
    int count;
} search;

/* A node whose box lies well inside the light holds only spheres inside
 * it, which change nothing (constraint_of): skipped, so that a big light
 * costs the spheres near its surface rather than every sphere it holds.
 * The margin (1e-9 of R) keeps the rounding of constraint_of's distances
 * from ever calling such a sphere a cut. */
static bool inside_light(void *context, const float bounds[2][3])
{
    const search *f = context;
    const double center[3] = {f->light->center.x, f->light->center.y, f->light->center.z};
    double far2 = 0.0;
    for (int a = 0; a < 3; a++) {
        double far = fmax(fabs(bounds[0][a] - center[a]), fabs(bounds[1][a] - center[a]));
        far2 += far * far;
    }
    double inner = f->light->radius * (1.0 - 1e-9);
    return far2 < inner * inner;
}

/* Keeps sphere i if it constrains the light and is among the smallest
 * indices so far (an insertion into the short sorted list). */
static bool consider(void *context, uint32_t i)
{
    search *f = context;
    light_constraint c;
    if (!constraint_of(f->light, &f->scene->spheres[i], (int)i, &c))
        return true;
    if (f->count == LIGHT_MAX_CONSTRAINTS && (int)i > f->kept[f->count - 1])
        return true;
    int at = f->count < LIGHT_MAX_CONSTRAINTS ? f->count++ : f->count - 1;
    for (; at > 0 && f->kept[at - 1] > (int)i; at--)
        f->kept[at] = f->kept[at - 1];
    f->kept[at] = (int)i;
    return true;
}

/* The smaller of the two parts' bounds: the least radius a constraint can
 * give light_target. */
static double smaller_part(const light_constraint *c)
{
    return min2(c->inside_radius, c->outside_radius);
}

/* light->aim_order: the constraints by their smaller part, ascending, ties
 * in index order (an insertion sort: at most LIGHT_MAX_CONSTRAINTS). */
static rt_status constraint_aim_order(area_light *light)
{
    light->aim_order = malloc(sizeof *light->aim_order * ((size_t)light->constraint_count + 1));
    if (!light->aim_order)
        return RT_ERR_NOMEM;
    for (int k = 0; k < light->constraint_count; k++) {
        double key = smaller_part(&light->constraints[k]);
        int at = k;
        for (; at > 0 && smaller_part(&light->constraints[light->aim_order[at - 1]]) > key; at--)
            light->aim_order[at] = light->aim_order[at - 1];
        light->aim_order[at] = k;
    }
    return RT_OK;
}

/* One light's constraints, from the spheres whose boxes meet its box,
 * in index order: the order a scan of every sphere gives, which
 * light_target's ties and the caustic caps depend on. */
static rt_status light_constraints(area_light *light, const rt_scene *scene, const bvh *tree)
{
    search found = {scene, light, {0}, 0};
    bvh_box box = bvh_sphere_box(&scene->spheres[light->sphere]);
    bvh_each_overlap(tree, &box, consider, inside_light, &found);
    light->constraints = calloc((size_t)found.count + 1, sizeof *light->constraints);
    if (!light->constraints)
        return RT_ERR_NOMEM;
    for (int k = 0; k < found.count; k++)
        constraint_of(light, &scene->spheres[found.kept[k]], found.kept[k], &light->constraints[k]);
    light->constraint_count = found.count;
    return constraint_aim_order(light);
}

rt_status area_lights_init(area_light *lights, int *count, int *light_of_sphere,
                           const rt_scene *scene)
{
    *count = 0;
    bvh tree = {0};
    rt_status status = RT_OK;
    int emitters = 0;
    for (int i = 0; i < scene->sphere_count; i++)
        emitters += material_is_area_light(&scene->materials[scene->spheres[i].material]);
    if (emitters > 0) {
        bvh_box *boxes = malloc(sizeof *boxes * (size_t)scene->sphere_count);
        if (!boxes)
            return RT_ERR_NOMEM;
        for (int i = 0; i < scene->sphere_count; i++)
            boxes[i] = bvh_sphere_box(&scene->spheres[i]);
        status = bvh_build(&tree, boxes, (uint32_t)scene->sphere_count, 1);
        free(boxes);
    }
    for (int i = 0; status == RT_OK && i < scene->sphere_count; i++) {
        const rt_sphere *s = &scene->spheres[i];
        rt_vec3 emission = scene->materials[s->material].emission;
        light_of_sphere[i] = -1;
        if (!material_is_area_light(&scene->materials[s->material]))
            continue;
        light_of_sphere[i] = *count;
        area_light *light = &lights[(*count)++];
        *light = (area_light){.sphere = i, .center = s->center, .radius = s->radius,
                              .radiance = emission};
        status = light_constraints(light, scene, &tree);
    }
    bvh_free(&tree);
    return status;
}

void area_light_free(area_light *light)
{
    free(light->constraints);
    free(light->aim_order);
    light->constraints = NULL;
    light->aim_order = NULL;
    light->constraint_count = 0;
}

/* A sphere light samples toward: the light itself or the bound of a part
 * of it (centre, radius). */
typedef struct light_aim {
    rt_vec3 center;
    double radius;
    bool is_light;
} light_aim;

/* The sphere to aim light samples at from p: the smallest bound of the part
 * of the light reachable from p, or the light itself. Radius 0: the light is
 * unreachable from p. Of equal bounds the constraint first in index order
 * wins, as in a scan of every constraint in that order; the scan goes in
 * aim_order instead, so that it stops at the first constraint whose smaller
 * part is no smaller than the bound found (smallpt: it tests two of six).
 * The larger part of a constraint is always the light itself (cap_bound),
 * so one that gives a bound below R gives its smaller part: equal bounds
 * come from equal keys, which aim_order keeps in index order. */
static inline light_aim light_target(const area_light *light, rt_vec3 p)
{
    light_aim aim = {light->center, light->radius, true};
    for (int k = 0; k < light->constraint_count; k++) {
        const light_constraint *c = &light->constraints[light->aim_order[k]];
        if (smaller_part(c) >= aim.radius)
            break; /* so is every later one's: none gives a smaller bound */
        bool inside = vec3_norm2(vec3_sub(p, c->center)) < c->radius2;
        double r = inside ? c->inside_radius : c->outside_radius;
        if (r < aim.radius)
            aim = (light_aim){inside ? c->inside_center : c->outside_center, r, false};
    }
    /* From within a bound the cone would cover everything: aim at the light. */
    if (aim.radius > 0.0 && vec3_norm2(vec3_sub(p, aim.center)) <= aim.radius * aim.radius)
        aim = (light_aim){light->center, light->radius, true};
    return aim;
}

/* The cone of directions from p toward an aim outside it: its unit axis,
 * the distance to the aim's centre, 1 − cos θmax and the pdf of a uniform
 * direction in it. */
typedef struct aim_cone {
    rt_vec3 axis;
    double distance, distance2, one_minus_cos, pdf;
} aim_cone;

static inline aim_cone cone_toward(const light_aim *aim, rt_vec3 to_center, double d2)
{
    double d = sqrt(d2), inv_d = 1.0 / d;
    /* ρ²/d² divided rather than ρ²·inv_d²: the division runs beside the
     * square root instead of after it. */
    double one_minus_cos = one_minus_cos_from_sin2(aim->radius * aim->radius / d2);
    return (aim_cone){vec3_scale(to_center, inv_d), d, d2, one_minus_cos,
                      1.0 / (2.0 * M_PI * one_minus_cos)};
}

/* A direction uniform in the cone, and its coordinates in the cone's frame
 * (Duff et al. 2017, "Building an Orthonormal Basis, Revisited"). The frame
 * is orthonormal, so the direction is unit to rounding: no normalize. */
static inline rt_vec3 cone_direction(const aim_cone *cone, double u, cone_azimuth phi,
                                     rt_vec3 *local)
{
    rt_vec3 t, b;
    vec3_basis(cone->axis, &t, &b);
    *local = sample_cone_at(u, cone->one_minus_cos, phi);
    return vec3_add(vec3_add(vec3_scale(t, local->x), vec3_scale(b, local->y)),
                    vec3_scale(cone->axis, local->z));
}

/* Aimed at the light itself from outside it, the sampled angle θ from the
 * cone's axis gives the distance: t = (d² − R²) / (d cos θ + √(R² − d²
 * sin²θ)), the near root in the form that never cancels (as sphere_roots). */
static inline double whole_light_distance(const area_light *light, const aim_cone *cone,
                                          rt_vec3 local)
{
    double R = light->radius, d = cone->distance;
    double sin2 = local.x * local.x + local.y * local.y;
    double root = sqrt(max2(R * R - cone->distance2 * sin2, 0.0));
    return (d - R) * (d + R) / (d * local.z + root);
}

/* The light sphere's roots along `direction` from p: the distance to its
 * surface ahead, or ≤ 0 where the ray passes beside it (only possible when
 * aimed at a part's bound, or by rounding at the rim of the light's cone,
 * which takes the tangent point's distance). */
static double light_distance(const area_light *light, const light_aim *aim, rt_vec3 p,
                             rt_vec3 direction)
{
    rt_sphere sphere = {light->center, light->radius, 0, 0, {0, 0, 0}};
    rt_ray r = {p, direction, 0.0};
    double t0, t1;
    if (!sphere_roots(&sphere, &r, &t0, &t1)) {
        if (!aim->is_light)
            return 0.0; /* aimed at a part's bound, passed beside the light */
        t0 = t1 = -vec3_dot(vec3_sub(p, light->center), direction);
    }
    return t0 > 0.0 ? t0 : t1;
}

/* Aimed at a part's bound: whether `direction` from p meets the light, and
 * where. From outside the light (f = p − C, c = |f|² − R² > 0) both roots
 * have the sign of b = −f·direction, and the near one is c/q (sphere_roots'
 * form): the ray meets the light ahead iff the discriminant R² − |f + b
 * direction|² is ≥ 0 and b > 0. Deciding on these alone leaves the square
 * root and the division off the path to the caller's branch. From inside
 * (rounding at a bound's border) the general roots decide. */
static inline bool part_hit(const area_light *light, const light_aim *aim, rt_vec3 p,
                            rt_vec3 direction, double *distance)
{
    rt_vec3 f = vec3_sub(p, light->center);
    double R2 = light->radius * light->radius, c = vec3_norm2(f) - R2;
    if (!(c > 0.0)) {
        *distance = light_distance(light, aim, p, direction);
        return *distance > 0.0;
    }
    double b = -vec3_dot(f, direction);
    double discriminant = R2 - vec3_norm2(vec3_madd(f, direction, b));
    *distance = c / (b + sqrt(max2(discriminant, 0.0)));
    return discriminant >= 0.0 && b > 0.0;
}

/* From inside the light every direction sees it: a uniform one. */
static rt_vec3 uniform_direction(double u, double v)
{
    double z = 1.0 - 2.0 * u, s = sqrt(max2(1.0 - z * z, 0.0)), phi = 2.0 * M_PI * v;
    return vec3(s * cos(phi), s * sin(phi), z);
}

bool area_light_sample(const area_light *light, rt_vec3 p, int object, double u, double v,
                       light_sample *out)
{
    if (object == light->sphere)
        return false;
    /* First: its polynomial then runs beside light_target and cone_toward. */
    cone_azimuth phi = sample_cone_azimuth(v);
    light_aim aim = light_target(light, p);
    if (aim.radius == 0.0)
        return false;
    rt_vec3 to_center = vec3_sub(aim.center, p);
    double d2 = vec3_norm2(to_center);
    out->radiance = light->radiance;
    if (d2 <= aim.radius * aim.radius) {
        out->direction = uniform_direction(u, v);
        out->pdf = 1.0 / (4.0 * M_PI);
        out->distance = light_distance(light, &aim, p, out->direction);
        return out->distance > 0.0;
    }
    aim_cone cone = cone_toward(&aim, to_center, d2);
    rt_vec3 local;
    out->direction = cone_direction(&cone, u, phi, &local);
    out->pdf = cone.pdf;
    if (!aim.is_light)
        return part_hit(light, &aim, p, out->direction, &out->distance);
    out->distance = whole_light_distance(light, &cone, local);
    return out->distance > 0.0;
}

double area_light_pdf(const area_light *light, rt_vec3 p, int object, rt_vec3 direction)
{
    if (object == light->sphere)
        return 0.0;
    light_aim aim = light_target(light, p);
    if (aim.radius == 0.0)
        return 0.0;
    rt_vec3 to_center = vec3_sub(aim.center, p);
    double d2 = vec3_norm2(to_center);
    if (d2 <= aim.radius * aim.radius)
        return 1.0 / (4.0 * M_PI);
    aim_cone cone = cone_toward(&aim, to_center, d2);
    /* A direction that reached the light lies in its cone; one aimed at a
     * part's bound must be checked, as sampling never leaves that cone. */
    if (!aim.is_light && 1.0 - vec3_dot(direction, cone.axis) > cone.one_minus_cos)
        return 0.0;
    return cone.pdf;
}
