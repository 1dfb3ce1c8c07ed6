/* tile_cull.c — culls spheres per tile for camera rays of a pinhole camera.
 *
 * The rays through a rectangle of the image lie in the cone around the
 * rectangle's mean direction whose half-angle β reaches its farthest corner
 * (a circular cone is convex, and the rays are convex combinations of the
 * corner rays). A sphere seen from the camera under angular radius α, its
 * centre at angle γ from the cone's axis, can meet such a ray only if
 * γ ≤ β + α. In the lecture's box most tiles see three of the seven spheres,
 * so most camera rays skip most sphere tests. The rectangle is the tile
 * grown by 2 pixels, the widest pixel filter's reach. */
#include "../internal/tile_cull.h"

#include "../internal/sphere.h"

#define FILTER_REACH 2.0
/* Slack for the rounding of the directions the cone is built from. */
#define ANGLE_SLACK 1e-9

static double angle_between(rt_vec3 a, rt_vec3 b)
{
    double c = vec3_dot(a, b) / (vec3_norm(a) * vec3_norm(b));
    return acos(c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c);
}

int tile_cull_spheres(const scene_geometry *g, const camera_frame *camera,
                      const origin_cache *cache, int x0, int y0, int x1, int y1, int *out)
{
    if (!cache || !cache->spheres || g->sphere_count > TILE_CULL_MAX_SPHERES)
        return -1;
    const double xs[2] = {x0 - FILTER_REACH, x1 + FILTER_REACH};
    const double ys[2] = {y0 - FILTER_REACH, y1 + FILTER_REACH};
    rt_vec3 corners[4], axis = {0, 0, 0};
    for (int k = 0; k < 4; k++) {
        corners[k] = camera_frame_ray(camera, xs[k & 1], ys[k >> 1], 0.5, 0.5).direction;
        axis = vec3_add(axis, corners[k]);
    }
    double beta = 0.0;
    for (int k = 0; k < 4; k++) {
        double a = angle_between(axis, corners[k]);
        beta = a > beta ? a : beta;
    }
    int count = 0;
    double along[TILE_CULL_MAX_SPHERES];
    rt_vec3 central = vec3_normalize(axis);
    for (int i = 0; i < g->sphere_count; i++) {
        const sphere_origin *o = &cache->spheres[i];
        if (o->c > 0.0) { /* else the camera is inside (or on) this sphere */
            rt_vec3 to_center = vec3_neg(o->f);
            double distance = vec3_norm(to_center);
            double alpha = asin(g->spheres[i].radius / distance);
            if (angle_between(axis, to_center) > beta + alpha + ANGLE_SLACK)
                continue;
        }
        /* Insertion by the central ray's hit distance (∞ on a miss); equal
         * distances keep index order. */
        double t;
        if (!sphere_intersect_from(&g->spheres[i], *o, central, 0.0, INFINITY, &t))
            t = INFINITY;
        int k = count++;
        for (; k > 0 && along[k - 1] > t; k--) {
            along[k] = along[k - 1];
            out[k] = out[k - 1];
        }
        along[k] = t;
        out[k] = i;
    }
    return count;
}
