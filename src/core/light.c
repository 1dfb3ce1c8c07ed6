/* light.c — point lights and spherical lights.
 *
 * A spherical light is sampled by the solid angle it subtends (pbrt-v4
 * "Sampling Spheres"; the course's lecture 4 samples the visible cap): the
 * cone of half-angle θmax with sin θmax = R/d, pdf 1/(2π(1 − cos θmax)). Its
 * variance is far below area sampling, whose pdf spends half its points on
 * the far side of the sphere. */
#include "internal/light.h"

#include <stdlib.h>

#include "internal/sampling.h"
#include "internal/sphere.h"

/* 1 − cos θmax for sin²θmax = x, without cancellation for small cones. */
static double one_minus_cos_from_sin2(double x) { return x / (1.0 + sqrt(fmax(0.0, 1.0 - x))); }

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

rt_status area_light_init(area_light *light, const rt_scene *scene, int sphere)
{
    const rt_sphere *ls = &scene->spheres[sphere];
    *light = (area_light){.sphere = sphere, .center = ls->center, .radius = ls->radius,
                          .radiance = scene->materials[ls->material].emission};
    for (int pass = 0; pass < 2; pass++) {
        int count = 0;
        for (int i = 0; i < scene->sphere_count; i++) {
            const rt_sphere *other = &scene->spheres[i];
            double d = vec3_norm(vec3_sub(other->center, ls->center));
            double R = ls->radius, r = other->radius;
            bool cuts = d < R + r && d > fabs(R - r);
            bool contains = d + R <= r;
            if (i == sphere || (!cuts && !contains))
                continue; /* a sphere outside the light, or inside it, changes nothing */
            if (pass == 1) {
                light_constraint *c = &light->constraints[count];
                c->center = other->center;
                c->radius2 = r * r;
                if (contains) {
                    c->inside_center = ls->center;
                    c->inside_radius = R;
                    c->outside_center = ls->center;
                    c->outside_radius = 0.0;
                } else {
                    /* The circle where the surfaces meet lies at x along u from
                     * C: x = (d² + R² − r²)/(2d), with d² − r² = (d − r)(d + r)
                     * to keep the digits when both are huge (smallpt: 1e5). */
                    rt_vec3 u = vec3_scale(vec3_sub(other->center, ls->center), 1.0 / d);
                    double x = ((d - r) * (d + r) + R * R) / (2.0 * d);
                    cap_bound(light, u, x, &c->inside_center, &c->inside_radius);
                    cap_bound(light, vec3_neg(u), -x, &c->outside_center, &c->outside_radius);
                }
            }
            count++;
        }
        if (pass == 0) {
            light->constraints = calloc((size_t)count + 1, sizeof *light->constraints);
            if (!light->constraints)
                return RT_ERR_NOMEM;
        }
        light->constraint_count = count;
    }
    return RT_OK;
}

void area_light_free(area_light *light)
{
    free(light->constraints);
    light->constraints = NULL;
    light->constraint_count = 0;
}

/* The sphere to aim light samples at from p: the smallest bound of the part
 * of the light reachable from p, or the light itself. Radius 0: the light is
 * unreachable from p. */
static void light_target(const area_light *light, rt_vec3 p, rt_vec3 *center, double *radius)
{
    *center = light->center;
    *radius = light->radius;
    for (int i = 0; i < light->constraint_count; i++) {
        const light_constraint *c = &light->constraints[i];
        bool inside = vec3_norm2(vec3_sub(p, c->center)) < c->radius2;
        double r = inside ? c->inside_radius : c->outside_radius;
        if (r < *radius) {
            *center = inside ? c->inside_center : c->outside_center;
            *radius = r;
        }
    }
    /* From within a bound the cone would cover everything: aim at the light. */
    if (*radius > 0.0 && vec3_norm2(vec3_sub(p, *center)) <= *radius * *radius) {
        *center = light->center;
        *radius = light->radius;
    }
}

bool area_light_sample(const area_light *light, rt_vec3 p, int object, double u, double v,
                       light_sample *out)
{
    if (object == light->sphere)
        return false;
    rt_vec3 target;
    double target_radius;
    light_target(light, p, &target, &target_radius);
    if (target_radius == 0.0)
        return false;
    rt_vec3 to_center = vec3_sub(target, p);
    double d2 = vec3_norm2(to_center);
    double r2 = target_radius * target_radius;
    rt_sphere sphere = {light->center, light->radius, 0};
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
    rt_ray r = {p, direction};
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
    rt_vec3 target;
    double target_radius;
    light_target(light, p, &target, &target_radius);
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
