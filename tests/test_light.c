/* test_light.c — src/core/transport/light.c's set-up: the constraints that spheres
 * cutting or containing a light put on it, found through a BVH, equal those
 * a scan of every sphere for every light finds (the code the BVH replaced,
 * kept here as the reference), field by field and in the same order, up to
 * LIGHT_MAX_CONSTRAINTS per light. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdlib.h>

#include "core/internal/light.h"
#include "reference/stats.h"

static bool same(rt_vec3 a, rt_vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

/* light.c's bound of the part of the light beyond a plane (the code the
 * constraints were computed with before the BVH). */
static void reference_cap(const rt_sphere *light, rt_vec3 u, double x, rt_vec3 *center,
                          double *radius)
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

/* The reference: every sphere against the light, in index order. */
static int brute_force_constraints(const rt_scene *scene, int light_sphere, light_constraint *out)
{
    const rt_sphere *ls = &scene->spheres[light_sphere];
    int count = 0;
    for (int i = 0; i < scene->sphere_count; i++) {
        const rt_sphere *other = &scene->spheres[i];
        double d = vec3_norm(vec3_sub(other->center, ls->center));
        double R = ls->radius, r = other->radius;
        bool cuts = d < R + r && d > fabs(R - r);
        bool contains = d + R <= r;
        if (i == light_sphere || (!cuts && !contains))
            continue;
        out[count].sphere = i;
        out[count].center = other->center;
        out[count].radius2 = r * r;
        if (contains) {
            out[count].inside_center = ls->center;
            out[count].inside_radius = R;
            out[count].outside_center = ls->center;
            out[count].outside_radius = 0.0;
        } else {
            rt_vec3 u = vec3_scale(vec3_sub(other->center, ls->center), 1.0 / d);
            double x = ((d - r) * (d + r) + R * R) / (2.0 * d);
            reference_cap(ls, u, x, &out[count].inside_center, &out[count].inside_radius);
            reference_cap(ls, vec3_neg(u), -x, &out[count].outside_center,
                          &out[count].outside_radius);
        }
        count++;
    }
    return count;
}

static void expect_same_constraints(const rt_scene *scene, const area_light *lights, int count,
                                    const int *light_of_sphere, int *pairs)
{
    light_constraint *expected = malloc(sizeof *expected * (size_t)scene->sphere_count);
    cr_assert(expected);
    int seen = 0;
    for (int i = 0; i < scene->sphere_count; i++) {
        bool emits = !vec3_is_zero(scene->materials[scene->spheres[i].material].emission);
        cr_assert_eq(light_of_sphere[i], emits ? seen : -1, "sphere %d", i);
        if (!emits)
            continue;
        const area_light *light = &lights[seen++];
        cr_assert_eq(light->sphere, i);
        int n = brute_force_constraints(scene, i, expected);
        if (n > LIGHT_MAX_CONSTRAINTS)
            n = LIGHT_MAX_CONSTRAINTS; /* the first ones, in index order */
        cr_assert_eq(light->constraint_count, n, "light on sphere %d: %d constraints, expected %d",
                     i, light->constraint_count, n);
        for (int k = 0; k < n; k++) {
            const light_constraint *c = &light->constraints[k];
            cr_assert_eq(c->sphere, expected[k].sphere, "light %d constraint %d", i, k);
            const light_constraint *e = &expected[k];
            cr_assert(same(c->center, e->center) && c->radius2 == e->radius2 &&
                          same(c->inside_center, e->inside_center) &&
                          c->inside_radius == e->inside_radius &&
                          same(c->outside_center, e->outside_center) &&
                          c->outside_radius == e->outside_radius,
                      "light %d constraint %d differs", i, k);
        }
        *pairs += n;
    }
    cr_assert_eq(seen, count);
    free(expected);
}

/* A scene with a grey material (0) and an emissive one (1). */
static void init_scene_with_lamp(rt_scene *scene)
{
    rt_scene_init(scene);
    rt_material grey = {.type = RT_MATERIAL_DIFFUSE, .albedo = {0.5, 0.5, 0.5}};
    rt_material lamp = {.type = RT_MATERIAL_DIFFUSE, .emission = {1, 1, 1}};
    cr_assert(rt_scene_add_material(scene, &grey) == 0);
    cr_assert(rt_scene_add_material(scene, &lamp) == 1);
}

/* A scene's area lights as the renderer prepares them (area_lights_init). */
typedef struct scene_lights {
    area_light *lights;
    int *light_of_sphere;
    int count;
} scene_lights;

static scene_lights scene_lights_init(const rt_scene *scene)
{
    size_t n = (size_t)scene->sphere_count;
    scene_lights l = {malloc(sizeof *l.lights * n), malloc(sizeof *l.light_of_sphere * n), -1};
    cr_assert(l.lights && l.light_of_sphere);
    cr_assert_eq(area_lights_init(l.lights, &l.count, l.light_of_sphere, scene), RT_OK);
    return l;
}

static void scene_lights_free(scene_lights *l)
{
    for (int i = 0; i < l->count; i++)
        area_light_free(&l->lights[i]);
    free(l->lights);
    free(l->light_of_sphere);
}

/* A sphere in the cube of half-side `box`, of radius r_min · ratio^u, a
 * light three times in ten. */
static rt_sphere random_sphere(test_rng *rng, double box, double r_min, double ratio)
{
    rt_sphere s = {vec3(box * (2 * test_rng_uniform(rng) - 1), box * (2 * test_rng_uniform(rng) - 1),
                        box * (2 * test_rng_uniform(rng) - 1)),
                   r_min * pow(ratio, test_rng_uniform(rng)), test_rng_uniform(rng) < 0.3, 0, {0, 0, 0}};
    return s;
}

/* 20–420 spheres with radii over three decades in a box of half-side
 * 1–31, every 17th touching the one before at a point (placed at exactly
 * R + r on an axis). */
static void add_touching_spheres(rt_scene *scene, test_rng *rng)
{
    init_scene_with_lamp(scene);
    int n = 20 + (int)(test_rng_uniform(rng) * 400);
    double box = 1.0 + 30.0 * test_rng_uniform(rng);
    for (int i = 0; i < n; i++) {
        rt_sphere s = random_sphere(rng, box, 0.01, 1000.0);
        if (i % 17 == 5 && i > 0) {
            const rt_sphere *prev = &scene->spheres[i - 1];
            s.center = vec3_add(prev->center, vec3(prev->radius + s.radius, 0, 0));
        }
        cr_assert(rt_scene_add_sphere(scene, &s) == i);
    }
}

/* Runs check on `trials` scenes it fills from one random sequence (seeded
 * with `seed`) and frees; the sum of what the checks counted. */
typedef int (*scene_check)(rt_scene *scene, test_rng *rng, int trial);

static int over_random_scenes(uint64_t seed, int trials, scene_check check)
{
    test_rng rng;
    test_rng_seed(&rng, seed);
    int counted = 0;
    for (int trial = 0; trial < trials; trial++) {
        rt_scene scene;
        counted += check(&scene, &rng, trial);
        rt_scene_free(&scene);
    }
    return counted;
}

/* One scene of add_touching_spheres against the scan of every sphere; the
 * light-sphere pairs compared. */
static int constraints_of_touching_spheres(rt_scene *scene, test_rng *rng, int trial)
{
    (void)trial;
    add_touching_spheres(scene, rng);
    scene_lights l = scene_lights_init(scene);
    int pairs = 0;
    expect_same_constraints(scene, l.lights, l.count, l.light_of_sphere, &pairs);
    scene_lights_free(&l);
    return pairs;
}

/* Scenes of spheres with radii over three decades in a small box: lights
 * cut by spheres, inside them, containing them, and touching at a point
 * (a sphere placed at exactly R + r on an axis). */
Test(light_setup, constraints_equal_the_scan_of_every_sphere_on_random_scenes)
{
    int total_pairs = over_random_scenes(15, 40, constraints_of_touching_spheres);
    /* The scenes exercise the search: many lights do have constraints. */
    cr_expect_gt(total_pairs, 1000, "only %d light-sphere pairs", total_pairs);
}

Test(light_setup, a_scene_without_emitters_has_no_lights)
{
    rt_scene scene;
    rt_scene_init(&scene);
    rt_material grey = {.type = RT_MATERIAL_DIFFUSE, .albedo = {0.5, 0.5, 0.5}};
    rt_scene_add_material(&scene, &grey);
    rt_sphere s = {vec3(0, 0, 0), 1.0, 0, 0, {0, 0, 0}};
    rt_scene_add_sphere(&scene, &s);
    area_light light;
    int count = -1, light_of_sphere = 7;
    cr_assert_eq(area_lights_init(&light, &count, &light_of_sphere, &scene), RT_OK);
    cr_expect_eq(count, 0);
    cr_expect_eq(light_of_sphere, -1);
    rt_scene_free(&scene);
}

/* A light cut by more spheres than it keeps: the first LIGHT_MAX_CONSTRAINTS
 * in index order, skipping the spheres that do not cut it. */
Test(light_setup, a_light_keeps_its_first_constraints)
{
    rt_scene scene;
    rt_scene_init(&scene);
    rt_material grey = {.type = RT_MATERIAL_DIFFUSE, .albedo = {0.5, 0.5, 0.5}};
    rt_material lamp = {.type = RT_MATERIAL_DIFFUSE, .emission = {1, 1, 1}};
    rt_scene_add_material(&scene, &grey);
    rt_scene_add_material(&scene, &lamp);
    rt_sphere light = {vec3(0, 0, 0), 1.0, 1, 0, {0, 0, 0}};
    rt_scene_add_sphere(&scene, &light);
    int cutting = 0;
    for (int i = 0; i < 300; i++) {
        double a = 0.1 * i, z = cos(0.37 * i);
        rt_vec3 on = vec3(sqrt(1 - z * z) * cos(a), sqrt(1 - z * z) * sin(a), z);
        bool cuts = i % 3 != 0; /* every third well outside */
        rt_sphere s = {vec3_scale(on, cuts ? 1.0 : 3.0), 0.05, 0, 0, {0, 0, 0}};
        rt_scene_add_sphere(&scene, &s);
        cutting += cuts;
    }
    area_light lights[1];
    int light_of_sphere[301], count = 0;
    cr_assert_eq(area_lights_init(lights, &count, light_of_sphere, &scene), RT_OK);
    cr_assert_eq(count, 1);
    cr_assert_gt(cutting, LIGHT_MAX_CONSTRAINTS);
    cr_assert_eq(lights[0].constraint_count, LIGHT_MAX_CONSTRAINTS);
    int expected = 1;
    for (int k = 0; k < LIGHT_MAX_CONSTRAINTS; k++, expected++) {
        if ((expected - 1) % 3 == 0)
            expected++; /* sphere 1 + i with i % 3 == 0 is outside */
        cr_expect_eq(lights[0].constraints[k].sphere, expected, "constraint %d", k);
    }
    area_light_free(&lights[0]);
    rt_scene_free(&scene);
}

/* light.c's target before aim_order: every constraint in index order, the
 * first of the smallest bounds kept; the light itself from within it. */
static void reference_target(const area_light *light, rt_vec3 p, rt_vec3 *center, double *radius)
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
    if (*radius > 0.0 && vec3_norm2(vec3_sub(p, *center)) <= *radius * *radius) {
        *center = light->center;
        *radius = light->radius;
    }
}

/* The pdf area_light_pdf gives toward the centre of the reference target
 * (1/(2π(1 − cos θmax)) of its cone, 1/4π from inside it, 0 if none): a
 * target of another radius or centre gives another number. */
static double reference_pdf(const area_light *light, rt_vec3 p, rt_vec3 *direction)
{
    rt_vec3 center;
    double radius;
    reference_target(light, p, &center, &radius);
    rt_vec3 to_center = vec3_sub(center, p);
    double d2 = vec3_norm2(to_center);
    *direction = d2 > 0.0 ? vec3_scale(to_center, 1.0 / sqrt(d2)) : vec3(0, 0, 1);
    if (radius == 0.0)
        return 0.0;
    if (d2 <= radius * radius)
        return 1.0 / (4.0 * M_PI);
    double sin2 = radius * radius / d2;
    return 1.0 / (2.0 * M_PI * (sin2 / (1.0 + sqrt(fmax(0.0, 1.0 - sin2)))));
}

/* Light 0 of a unit light at the origin cut by two spheres of radius 2 at
 * (±1.5, 0, 0) (indices 0 and 2): from outside both, the two parts beyond
 * them have equal bounds (radius √(1 − 1/16), centres (∓1/4, 0, 0)). */
static void add_symmetric_cuts(rt_scene *scene)
{
    rt_sphere left = {vec3(-1.5, 0, 0), 2.0, 0, 0, {0, 0, 0}};
    rt_sphere light = {vec3(0, 0, 0), 1.0, 1, 0, {0, 0, 0}};
    rt_sphere right = {vec3(1.5, 0, 0), 2.0, 0, 0, {0, 0, 0}};
    rt_scene_add_sphere(scene, &left);
    rt_scene_add_sphere(scene, &light);
    rt_scene_add_sphere(scene, &right);
}

static void add_random_spheres(rt_scene *scene, test_rng *rng, int n, double box)
{
    for (int i = 0; i < n; i++) {
        rt_sphere s = random_sphere(rng, box, 0.05, 100.0);
        rt_scene_add_sphere(scene, &s);
    }
}

/* Compares area_light_pdf with the scan's at random points; the count of
 * points compared. */
static int expect_same_targets(const rt_scene *scene, test_rng *rng, double box, int trial)
{
    scene_lights all = scene_lights_init(scene);
    const area_light *lights = all.lights;
    int compared = 0;
    for (int l = 0; l < all.count; l++) {
        for (int k = 0; lights[l].constraint_count > 0 && k < 200; k++) {
            rt_vec3 p = vec3(box * (2 * test_rng_uniform(rng) - 1), box * (2 * test_rng_uniform(rng) - 1),
                             box * (2 * test_rng_uniform(rng) - 1));
            rt_vec3 direction;
            double expected = reference_pdf(&lights[l], p, &direction);
            /* Toward the centre the cone test passes unless the cone is as
             * thin as the rounding of the two axes. */
            if (expected > 1e12)
                continue;
            double pdf = area_light_pdf(&lights[l], p, -1, direction);
            cr_assert_eq(pdf, expected, "trial %d light %d point %d: pdf %.17g, scan %.17g", trial,
                         l, k, pdf, expected);
            compared++;
        }
    }
    scene_lights_free(&all);
    return compared;
}

/* light_target visits the constraints by their smaller part and stops
 * early; it must aim where the scan of every one in index order aims, ties
 * included (trial 0: equal bounds with different centres). */
/* Trial 0: add_symmetric_cuts; then 20–120 random spheres in a box of
 * half-side 1–6; the points compared. */
static int targets_of_cut_lights(rt_scene *scene, test_rng *rng, int trial)
{
    init_scene_with_lamp(scene);
    double box = trial == 0 ? 4.0 : 1.0 + 5.0 * test_rng_uniform(rng);
    if (trial == 0)
        add_symmetric_cuts(scene);
    else
        add_random_spheres(scene, rng, 20 + (int)(test_rng_uniform(rng) * 100), box);
    return expect_same_targets(scene, rng, box, trial);
}

Test(light_setup, samples_aim_where_a_scan_of_every_constraint_aims)
{
    int compared = over_random_scenes(33, 20, targets_of_cut_lights);
    cr_expect_gt(compared, 2000, "only %d points compared", compared);
}
