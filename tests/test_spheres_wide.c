/* test_spheres_wide.c — the SIMD linear sphere loop (spheres_wide.c, two
 * lanes; spheres_avx2.c, four) against the scalar loop of sphere.h, bit for
 * bit: the same t, the same sphere (ties to the lowest index) and the same
 * shadow answer, on random rays and on the rays where the early-outs sit at
 * their thresholds: origins on and next to the surfaces, exact duplicates,
 * concentric spheres, tmax at a sphere's own root. And through
 * scene_intersect and scene_occluded for every sphere count of the linear
 * loop (the lanes then leave the last one or two to the scalar loop), and
 * a renderer whose spheres moved (new lanes, the old ones freed). */
#include <criterion/criterion.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal/scene.h"
#include "core/internal/sphere.h"
#include "core/internal/spheres_wide.h"
#include "reference/scene_setup.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static double uniform01(void)
{
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) * 0x1p-53;
}

static double between(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

static rt_vec3 random_direction(void)
{
    double z = 2 * uniform01() - 1, phi = 2 * M_PI * uniform01(), s = sqrt(1 - z * z);
    return vec3_normalize(vec3(s * cos(phi), s * sin(phi), z));
}

/* Spheres of every size, a fifth of them exact copies of the one before and
 * some concentric with it or touching it; walls as big as smallpt's. */
static int random_spheres(rt_sphere *s, int count)
{
    for (int i = 0; i < count; i++) {
        double k = uniform01();
        if (i > 0 && k < 0.2) {
            s[i] = s[i - 1];
        } else if (i > 0 && k < 0.3) {
            s[i] = s[i - 1];
            s[i].radius *= uniform01() < 0.5 ? 0.5 : 1.0 + 0x1p-40;
        } else if (k < 0.4) {
            rt_vec3 side = random_direction();
            double radius = uniform01() < 0.5 ? 1e5 : 940;
            s[i] = (rt_sphere){vec3_add(vec3(50, 40, 80), vec3_scale(side, radius + 50)), radius, 0, 0, {0, 0, 0}};
        } else {
            double radius = uniform01() < 0.3 ? between(1e-3, 0.1) : between(0.5, 12);
            s[i] = (rt_sphere){vec3(between(0, 100), between(0, 80), between(30, 130)), radius, 0, 0, {0, 0, 0}};
        }
    }
    return count;
}

/* A ray among the spheres: from anywhere, or from a point on (rounded to
 * either side of) one sphere, or offset off it as the integrators leave a
 * surface, toward anything, at its centre, or along its surface. */
static rt_ray random_ray(const rt_sphere *s, int count)
{
    const rt_sphere *on = &s[(int)(uniform01() * count)];
    rt_vec3 origin = vec3(between(0, 100), between(0, 80), between(30, 130));
    double k = uniform01();
    rt_vec3 normal = random_direction();
    if (k < 0.6) {
        origin = vec3_madd(on->center, normal, on->radius);
        if (k < 0.3)
            origin = offset_origin(origin, uniform01() < 0.5 ? normal : vec3_neg(normal), on->radius);
    }
    rt_vec3 direction = random_direction();
    double aim = uniform01();
    if (aim < 0.2)
        direction = vec3_normalize(vec3_sub(s[(int)(uniform01() * count)].center, origin));
    else if (aim < 0.3 && k < 0.6)
        direction = vec3_normalize(vec3_cross(normal, random_direction())); /* tangent */
    return (rt_ray){origin, direction, 0.0};
}

static nearest scalar_nearest(const rt_sphere *s, int count, const rt_ray *r, double tmin, double tmax)
{
    nearest best = {tmax, -1, 0, {0, 0, 0, 0}};
    for (int i = 0; i < count; i++) {
        double t;
        if (sphere_intersect(&s[i], r, tmin, best.t, &t))
            best = (nearest){t, HIT_SPHERE, (uint32_t)i, {0, 0, 0, 0}};
    }
    return best;
}

static bool scalar_occluded(const rt_sphere *s, int count, const rt_ray *r, double tmax)
{
    for (int i = 0; i < count; i++)
        if (sphere_blocks_segment(&s[i], r, tmax))
            return true;
    return false;
}

static bool have_avx2(void)
{
#if defined(__x86_64__) && defined(__GNUC__)
    return spheres4_kernels() && __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

static void expect_same(const nearest *want, const nearest *got, int ray)
{
    cr_assert_eq(got->kind, want->kind, "ray %d", ray);
    cr_assert_eq(got->index, want->index, "ray %d: sphere %u, want %u", ray, got->index, want->index);
    cr_assert(memcmp(&got->t, &want->t, sizeof got->t) == 0, "ray %d: t %a, want %a", ray, got->t, want->t);
}

/* The lanes of `count` spheres (a multiple of four: whole groups at either
 * width) against the scalar loop over them, at tmax ∞, at random tmax and
 * at tmax = a root the scalar loop found. */
static void check_width(const sphere_kernels *loops)
{
    if (!loops)
        cr_skip_test("built without SSE2 (the scalar loop runs)");
    rt_sphere s[44];
    for (int round = 0; round < 300; round++) {
        int count = 4 * (1 + round % 11);
        random_spheres(s, count);
        sphere_lanes *lanes = sphere_lanes_build(s, count);
        if (!lanes)
            cr_skip_test("no SSE2 (the scalar loop runs)");
        cr_assert_eq(lanes->count, count);
        for (int i = 0; i < 400; i++) {
            rt_ray r = random_ray(s, count);
            double tmin = uniform01() < 0.5 ? 0.0 : 1e-4;
            double tmax = INFINITY;
            for (int pass = 0; pass < 3; pass++) {
                nearest want = scalar_nearest(s, count, &r, tmin, tmax);
                nearest got = {tmax, -1, 0, {0, 0, 0, 0}};
                loops->nearest(lanes, &r, tmin, &got);
                expect_same(&want, &got, i);
                double limit = pass == 0 ? between(0, 200) : tmax;
                cr_assert_eq(loops->occluded(lanes, &r, limit), scalar_occluded(s, count, &r, limit), "ray %d", i);
                /* Next: tmax at the root found (ties with it must lose), or just above it. */
                if (want.kind != HIT_SPHERE)
                    break;
                tmax = pass == 0 ? want.t : nextafter(want.t, INFINITY);
            }
        }
        sphere_lanes_free(lanes);
    }
}

Test(spheres_wide, two_lanes_equal_the_scalar_loop) { check_width(spheres2_kernels()); }

Test(spheres_wide, four_lanes_equal_the_scalar_loop)
{
    if (!have_avx2())
        cr_skip_test("no AVX2 on this CPU (or spheres_avx2.c built without it)");
    check_width(spheres4_kernels());
}

/* The case the lanes cannot decide alone: sphere 1 is hit at h from just
 * outside it, with b − r above h by rounding, and sphere 0 (its centre's,
 * a radius a few ulps smaller) is hit at t in (h, b − r]. The scalar loop
 * takes sphere 0 first, then rejects sphere 1 by its early-out b − r ≥ tmax:
 * the hit is sphere 0's, at t > h. Searched for among rays that leave a
 * sphere's surface toward its centre. */
static void check_early_out_threshold(const sphere_kernels *loops)
{
    if (!loops)
        cr_skip_test("built without SSE2 (the scalar loop runs)");
    int found = 0;
    for (int attempt = 0; attempt < 200000 && found < 20; attempt++) {
        rt_sphere outer = {vec3(between(-50, 50), between(-50, 50), between(-50, 50)), between(0.5, 1e3), 0, 0, {0, 0, 0}};
        rt_vec3 n = random_direction();
        rt_vec3 origin = offset_origin(vec3_madd(outer.center, n, outer.radius), n, outer.radius);
        rt_ray r = {origin, vec3_normalize(vec3_sub(outer.center, origin)), 0.0};
        double h;
        if (!sphere_intersect(&outer, &r, 0.0, INFINITY, &h))
            continue;
        sphere_origin o = sphere_origin_of(&outer, r.origin);
        double near = -vec3_dot(o.f, r.direction) - outer.radius;
        if (!(near > h))
            continue;
        rt_sphere s[4] = {outer, outer, outer, outer};
        bool placed = false;
        for (int k = 1; k <= 64 && !placed; k++) {
            s[0].radius = nextafter(s[0].radius, 0.0);
            double t;
            placed = sphere_intersect(&s[0], &r, 0.0, INFINITY, &t) && t > h && t <= near;
        }
        if (!placed)
            continue;
        s[2].radius = s[3].radius = outer.radius * 0.25; /* inside: behind the origin's hits */
        nearest want = scalar_nearest(s, 4, &r, 0.0, INFINITY);
        cr_assert_eq(want.index, 0u); /* the case: sphere 1, at h < t, lost */
        sphere_lanes *lanes = sphere_lanes_build(s, 4);
        if (!lanes)
            cr_skip_test("no SSE2 (the scalar loop runs)");
        nearest got = {INFINITY, -1, 0, {0, 0, 0, 0}};
        loops->nearest(lanes, &r, 0.0, &got);
        expect_same(&want, &got, attempt);
        sphere_lanes_free(lanes);
        found++;
    }
    cr_assert_gt(found, 0, "no ray at the early-out's threshold found");
}

Test(spheres_wide, two_lanes_at_the_early_out_threshold) { check_early_out_threshold(spheres2_kernels()); }

Test(spheres_wide, four_lanes_at_the_early_out_threshold)
{
    if (!have_avx2())
        cr_skip_test("no AVX2 on this CPU (or spheres_avx2.c built without it)");
    check_early_out_threshold(spheres4_kernels());
}

/* Every count of the linear loop through the geometry's queries: the lanes
 * and the scalar loop's last spheres together give the scalar loop's hit. */
Test(spheres_wide, scene_queries_equal_the_scalar_loop_at_every_count)
{
    rt_sphere s[SPHERE_BVH_THRESHOLD];
    for (int count = 1; count < SPHERE_BVH_THRESHOLD; count++) {
        rt_scene scene;
        rt_scene_init(&scene);
        rt_material grey = {.type = RT_MATERIAL_DIFFUSE, .albedo = {0.5, 0.5, 0.5}};
        rt_scene_add_material(&scene, &grey);
        random_spheres(s, count);
        for (int i = 0; i < count; i++)
            rt_scene_add_sphere(&scene, &s[i]);
        scene_geometry g;
        cr_assert_eq(scene_geometry_build(&g, &scene, 1), RT_OK);
        cr_assert(!g.sphere_bvh);
        for (int i = 0; i < 2000; i++) {
            rt_ray r = random_ray(s, count);
            nearest want = scalar_nearest(s, count, &r, 1e-4, INFINITY);
            hit h;
            bool got = scene_intersect(&g, &r, 1e-4, INFINITY, &h);
            cr_assert_eq(got, want.kind == HIT_SPHERE, "count %d ray %d", count, i);
            if (got) {
                cr_assert_eq(h.object, (int)want.index, "count %d ray %d", count, i);
                cr_assert(memcmp(&h.t, &want.t, sizeof h.t) == 0, "count %d ray %d", count, i);
            }
            double tmax = got ? want.t : between(0, 200);
            cr_assert_eq(scene_occluded(&g, &r, tmax), scalar_occluded(s, count, &r, tmax),
                         "count %d ray %d", count, i);
        }
        scene_geometry_free(&g);
        rt_scene_free(&scene);
    }
}

static double *sums_copy(rt_renderer *r, const rt_scene *scene)
{
    size_t n = 3 * (size_t)scene->width * scene->height;
    double *sums = malloc(n * sizeof *sums);
    memcpy(sums, rt_renderer_sums(r), n * sizeof *sums);
    return sums;
}

/* rt_renderer_reset_spheres builds the moved spheres' lanes (the linear
 * loop of smallpt's nine): its image is a new renderer's. */
Test(spheres_wide, moved_spheres_render_as_a_new_renderer)
{
    rt_scene scene;
    test_scene_load(&scene, "scenes/smallpt.json", 32, 24);
    rt_renderer *r = test_renderer_make(&scene, 2);
    rt_renderer_render(r, 2);
    rt_error err;
    for (int move = 0; move < 2; move++) {
        scene.spheres[6].radius *= 1.25; /* the balls, where they are (the */
        scene.spheres[7].radius *= 0.8;  /* render's origin stays) */
        cr_assert_eq(rt_renderer_reset_spheres(r, &err), RT_OK, "%s", err.message);
        rt_renderer_render(r, 2);
        double *kept = sums_copy(r, &scene);
        rt_renderer *fresh = test_renderer_make(&scene, 2);
        rt_renderer_render(fresh, 2);
        double *want = sums_copy(fresh, &scene);
        cr_expect(memcmp(kept, want, 3 * sizeof(double) * (size_t)scene.width * scene.height) == 0,
                  "move %d: not a new renderer's image", move);
        free(kept);
        free(want);
        rt_renderer_free(fresh);
    }
    rt_renderer_free(r);
    rt_scene_free(&scene);
}
