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
static light_aim light_target(const area_light *light, rt_vec3 p)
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

bool area_light_sample(const area_light *light, rt_vec3 p, int object, double u, double v,
                       light_sample *out)
{
    if (object == light->sphere)
        return false;
    light_aim aim = light_target(light, p);
    rt_vec3 target = aim.center;
    double target_radius = aim.radius;
    if (target_radius == 0.0)
        return false;
    rt_vec3 to_center = vec3_sub(target, p);
    double d2 = vec3_norm2(to_center);
    double r2 = target_radius * target_radius;
    rt_sphere sphere = {light->center, light->radius, 0, 0, {0, 0, 0}};
    rt_vec3 direction;
    double pdf;
    if (d2 > r2 && target_radius == light->radius) {
        /* Aimed at the light itself: the sampled angle gives the distance,
         * t = (d² − R²) / (d cos θ + √(R² − d² sin²θ)), the near root in the
         * form that never cancels (as sphere_roots). */
        double one_minus_cos = one_minus_cos_from_sin2(r2 / d2);
        double d = sqrt(d2);
        rt_vec3 w = vec3_scale(to_center, 1.0 / d), t, b;
        vec3_basis(w, &t, &b);
        rt_vec3 local = sample_cone(u, v, one_minus_cos);
        out->direction =
            vec3_add(vec3_add(vec3_scale(t, local.x), vec3_scale(b, local.y)), vec3_scale(w, local.z));
        double sin2 = local.x * local.x + local.y * local.y;
        double root = sqrt(fmax(0.0, r2 - d2 * sin2));
        out->distance = (d - target_radius) * (d + target_radius) / (d * local.z + root);
        out->radiance = light->radiance;
        out->pdf = 1.0 / (2.0 * M_PI * one_minus_cos);
        return out->distance > 0.0;
    }
    if (d2 <= r2) {
        /* Inside the light: every direction sees it. */
        double z = 1.0 - 2.0 * u, s = sqrt(fmax(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * v;
        direction = vec3(s * cos(phi), s * sin(phi), z);
        pdf = 1.0 / (4.0 * M_PI);
    } else {
        double one_minus_cos = one_minus_cos_from_sin2(r2 / d2);
        rt_vec3 w = vec3_scale(to_center, 1.0 / sqrt(d2)), t, b;
        vec3_basis(w, &t, &b);
        rt_vec3 local = sample_cone(u, v, one_minus_cos);
        direction = vec3_normalize(
            vec3_add(vec3_add(vec3_scale(t, local.x), vec3_scale(b, local.y)), vec3_scale(w, local.z)));
        pdf = 1.0 / (2.0 * M_PI * one_minus_cos);
    }
    rt_ray r = {p, direction, 0.0};
    double t0, t1;
    if (!sphere_roots(&sphere, &r, &t0, &t1)) {
        if (target_radius != light->radius)
            return false; /* aimed at a part's bound, passed beside the light */
        /* Rounding at the cone's rim: take the tangent point's distance. */
        t0 = t1 = -vec3_dot(vec3_sub(p, light->center), direction);
    }
    out->direction = direction;
    out->distance = t0 > 0.0 ? t0 : t1;
    out->radiance = light->radiance;
    out->pdf = pdf;
    return out->distance > 0.0;
}

double area_light_pdf(const area_light *light, rt_vec3 p, int object, rt_vec3 direction)
{
    if (object == light->sphere)
        return 0.0;
    light_aim aim = light_target(light, p);
    rt_vec3 target = aim.center;
    double target_radius = aim.radius;
    if (target_radius == 0.0)
        return 0.0;
    rt_vec3 to_center = vec3_sub(target, p);
    double d2 = vec3_norm2(to_center);
    double r2 = target_radius * target_radius;
    if (d2 <= r2)
        return 1.0 / (4.0 * M_PI);
    double one_minus_cos = one_minus_cos_from_sin2(r2 / d2);
    /* A direction that reached the light lies in its cone; one aimed at a
     * part's bound must be checked, as sampling never leaves that cone. */
    if (target_radius != light->radius &&
        1.0 - vec3_dot(direction, to_center) / sqrt(d2) > one_minus_cos)
        return 0.0;
    return 1.0 / (2.0 * M_PI * one_minus_cos);
}
