/* spheres_wide_body.h — the linear loop's nearest-hit and occlusion tests of
 * SW_W spheres at once, written once for both widths. Not a header to
 * include anywhere: spheres_wide.c (SW_W = 2, SSE2) and spheres_avx2.c
 * (SW_W = 4, AVX2) each include it once, after defining the vector type
 * sw_vec of SW_W doubles with
 *
 *   sw_set1 sw_load sw_store           broadcast, aligned load and store
 *   sw_add sw_sub sw_mul sw_div sw_sqrt  the IEEE operations, rounded once
 *   sw_and sw_or sw_andnot sw_xor      bitwise (andnot(a, b) = ~a & b)
 *   sw_lt sw_le sw_gt sw_ge sw_eq      ordered comparisons (false on NaN), as C's
 *   sw_neq                             unordered ≠ (true on NaN), as C's !=
 *   sw_min(a, b), sw_max(a, b)         a < b ? a : b and a > b ? a : b exactly
 *                                      (minpd and maxpd, NaNs and zeros included)
 *   sw_blend(a, b, m)                  m ? b : a per lane
 *   sw_mask(m)                         bit k set when lane k of mask m is
 *   sw_first(v)                        lane 0
 *   sw_iota()                          0, 1 (, 2, 3)
 *   sw_swap_pairs(v)                   lanes 1, 0 (, 3, 2)
 *   sw_swap_halves(v)                  lanes 2, 3, 0, 1 (SW_W = 4)
 *   SW_KERNELS                         the name of the getter of the two loops
 *                                      (sphere_kernels, spheres_wide.h).
 *
 * Every lane computes what sphere_intersect_from and
 * sphere_blocks_segment_from (sphere.h) compute, operation for operation:
 * the same differences, products and sums in the same order, the square
 * root and the division, no fused multiply-add (-mavx2 does not enable
 * FMA, and intrinsics are not contracted without it). The scalar code's
 * early-outs become masks: a lane computes its roots even when the scalar
 * code would have returned before them, and the mask discards them.
 *
 * Which hit the sequential loop keeps depends on the order: sphere k is
 * tested against tmax = the hit of the spheres before it, with a strict <,
 * so ties go to the lowest index, and the early-outs that compare with
 * tmax (b − r ≥ tmax, and the (b − tmax)² ≥ Δ + margin shortcut) see that
 * shrinking tmax. Both early-outs only ever reject more as tmax shrinks,
 * so a sphere the loop accepts at any tmax is one it accepts at the tmax
 * it was called with, and with the same t. All lanes are therefore decided
 * at that tmax, no group waiting for the roots of the one before (so the
 * groups compute side by side, where the loop's order made a chain of
 * square roots and divisions), keeping per lane the least t and its lowest
 * index; the least of those, sphere m with t = h, is the loop's hit if the
 * early-outs do not reject m at tmax = h itself: every sphere the loop
 * accepts before m has a larger t, so m meets a tmax above h, where it is
 * accepted, and nothing after it has a t below h. Where they do reject it
 * (a root within rounding of an early-out's threshold) the lanes are
 * decided again in the loop's order, group by group at the shrinking tmax:
 * the exact sequential answer. */

static inline sw_vec sw_dot(sw_vec ax, sw_vec ay, sw_vec az, sw_vec bx, sw_vec by, sw_vec bz)
{
    return sw_add(sw_add(sw_mul(ax, bx), sw_mul(ay, by)), sw_mul(az, bz));
}

/* The lanes of the last group that hold spheres. */
static inline int sw_valid(int count, int i)
{
    return count - i >= SW_W ? (1 << SW_W) - 1 : (1 << (count - i)) - 1;
}

/* The ray, its direction and the constants, broadcast. */
typedef struct sw_ray {
    sw_vec ox, oy, oz, dx, dy, dz, tmin, zero, sign, two, epsilon;
} sw_ray;

static inline sw_ray sw_ray_make(const rt_ray *r, double tmin)
{
    return (sw_ray){sw_set1(r->origin.x),    sw_set1(r->origin.y),    sw_set1(r->origin.z),
                    sw_set1(r->direction.x), sw_set1(r->direction.y), sw_set1(r->direction.z),
                    sw_set1(tmin),           sw_set1(0.0),            sw_set1(-0.0),
                    sw_set1(2.0),            sw_set1(0x1p-30)};
}

/* A group's values of sphere_intersect_from that do not depend on tmax
 * (sphere.h's names), and its two roots t0 ≤ t1. */
typedef struct sw_group {
    sw_vec b, near, c, outside, discriminant, slack, rejected, t0, t1;
} sw_group;

/* The group of spheres i, i + 1, … (i a multiple of SW_W). */
static inline sw_group sw_group_make(const sphere_lanes *lanes, int i, const sw_ray *w)
{
    const double *p = &lanes->blocks[i / SPHERE_LANES * SPHERE_BLOCK + i % SPHERE_LANES];
    sw_vec fx = sw_sub(w->ox, sw_load(p));
    sw_vec fy = sw_sub(w->oy, sw_load(p + SPHERE_LANES));
    sw_vec fz = sw_sub(w->oz, sw_load(p + 2 * SPHERE_LANES));
    sw_vec radius = sw_load(p + 3 * SPHERE_LANES), radius2 = sw_load(p + 4 * SPHERE_LANES);
    sw_group s;
    s.c = sw_sub(sw_dot(fx, fy, fz, fx, fy, fz), radius2);
    s.b = sw_xor(sw_dot(fx, fy, fz, w->dx, w->dy, w->dz), w->sign);
    sw_vec px = sw_add(fx, sw_mul(w->dx, s.b)), py = sw_add(fy, sw_mul(w->dy, s.b)),
           pz = sw_add(fz, sw_mul(w->dz, s.b));
    s.discriminant = sw_sub(radius2, sw_dot(px, py, pz, px, py, pz));
    s.outside = sw_gt(s.c, w->zero);
    s.rejected = sw_or(sw_and(s.outside, sw_le(s.b, w->zero)), sw_lt(s.discriminant, w->zero));
    s.near = sw_sub(s.b, radius);
    s.slack = sw_add(s.discriminant, sw_mul(w->epsilon, sw_add(s.c, sw_mul(w->two, radius2))));
    return s;
}

/* Its roots, t0 ≤ t1. */
static inline void sw_group_roots(sw_group *g, const sw_ray *w)
{
    sw_group s = *g;
    sw_vec root = sw_sqrt(s.discriminant);
    sw_vec q = sw_add(s.b, sw_or(sw_andnot(w->sign, root), sw_and(w->sign, s.b))); /* copysign */
    sw_vec ta = sw_and(sw_neq(q, w->zero), sw_div(s.c, q)); /* q ≠ 0 ? c/q : 0 */
    g->t0 = sw_min(ta, q);
    g->t1 = sw_max(q, ta);
}

/* The lanes sphere_intersect_from returns false for at tmax before its
 * square root: the fixed tests, b − r ≥ tmax, and the shortcut for
 * spheres wholly beyond tmax. */
static inline sw_vec sw_early_out(const sw_group *s, sw_vec tmax)
{
    sw_vec beyond = sw_sub(s->b, tmax);
    sw_vec behind = sw_and(sw_and(s->outside, sw_gt(s->b, tmax)),
                           sw_ge(sw_mul(beyond, beyond), s->slack));
    return sw_or(sw_or(s->rejected, sw_ge(s->near, tmax)), behind);
}

/* The lanes sphere_intersect_from accepts at tmax, their t into *t: t0 if
 * it is in (tmin, tmax), else t1. */
static inline sw_vec sw_accepted(const sw_group *s, sw_vec tmin, sw_vec tmax, sw_vec *t)
{
    sw_vec hit0 = sw_and(sw_gt(s->t0, tmin), sw_lt(s->t0, tmax));
    sw_vec hit1 = sw_and(sw_gt(s->t1, tmin), sw_lt(s->t1, tmax));
    *t = sw_blend(s->t1, s->t0, hit0);
    return sw_andnot(sw_early_out(s, tmax), sw_or(hit0, hit1));
}

/* (t, index) := (u, j) where u < t, or u = t with j < index. */
static inline void sw_least(sw_vec *t, sw_vec *index, sw_vec u, sw_vec j)
{
    sw_vec take = sw_or(sw_lt(u, *t), sw_and(sw_eq(u, *t), sw_lt(j, *index)));
    *t = sw_blend(*t, u, take);
    *index = sw_blend(*index, j, take);
}

/* The loop of sphere_intersect in its order, a group at a time: the rare
 * case. */
static void sw_nearest_in_order(const sphere_lanes *lanes, const sw_ray *w, nearest *best)
{
    double tmax = best->t;
    for (int i = 0; i < lanes->count; i += SW_W) {
        sw_group s = sw_group_make(lanes, i, w);
        sw_group_roots(&s, w);
        sw_vec t;
        int hits = sw_mask(sw_accepted(&s, w->tmin, sw_set1(tmax), &t)) & sw_valid(lanes->count, i);
        while (hits) {
            int k = __builtin_ctz((unsigned)hits);
            double lane_t[SW_W];
            sw_store(lane_t, t);
            tmax = lane_t[k];
            *best = (nearest){tmax, HIT_SPHERE, (uint32_t)(i + k), {0, 0, 0, 0}};
            hits &= -(2 << k); /* the lanes above k, decided again at the new tmax */
            if (hits)
                hits &= sw_mask(sw_accepted(&s, w->tmin, sw_set1(tmax), &t));
        }
    }
}

static void sw_nearest(const sphere_lanes *lanes, const rt_ray *r, double tmin, nearest *best)
{
    sw_ray w = sw_ray_make(r, tmin);
    const sw_vec limit = sw_set1(best->t), none = sw_set1(INFINITY), count = sw_set1(lanes->count);
    const sw_vec step = sw_set1(SW_W);
    sw_vec least = none, least_index = sw_set1(0.0);
    sw_vec index = sw_iota();
    for (int i = 0; i < lanes->count; i += SW_W, index = sw_add(index, step)) {
        sw_group s = sw_group_make(lanes, i, &w);
        /* No square root and no division for a group the early-outs reject
         * whole: a test of the group's own values, not of the lanes before. */
        if (!(~sw_mask(sw_early_out(&s, limit)) & sw_valid(lanes->count, i)))
            continue;
        sw_group_roots(&s, &w);
        sw_vec t;
        sw_vec accepted = sw_and(sw_accepted(&s, w.tmin, limit, &t), sw_lt(index, count));
        /* Accepted t are below limit, finite; a strict < keeps the lower index. */
        sw_vec nearer = sw_lt(sw_blend(none, t, accepted), least);
        least = sw_blend(least, t, nearer);
        least_index = sw_blend(least_index, index, nearer);
    }
    /* The least t of all lanes, the lowest index among equal ones, in every
     * lane (the lanes swapped in pairs, then the halves swapped). */
    sw_least(&least, &least_index, sw_swap_pairs(least), sw_swap_pairs(least_index));
#if SW_W == 4
    sw_least(&least, &least_index, sw_swap_halves(least), sw_swap_halves(least_index));
#endif
    double h = sw_first(least);
    if (!(h < INFINITY))
        return; /* no sphere accepted */
    int i = (int)sw_first(least_index);
    /* Whether the early-outs reject sphere i at tmax = h (sw_early_out, one lane). */
    const double *p = &lanes->blocks[i / SPHERE_LANES * SPHERE_BLOCK + i % SPHERE_LANES];
    rt_vec3 f = {r->origin.x - p[0], r->origin.y - p[SPHERE_LANES], r->origin.z - p[2 * SPHERE_LANES]};
    double radius = p[3 * SPHERE_LANES], radius2 = p[4 * SPHERE_LANES];
    double c = vec3_norm2(f) - radius2;
    double b = -vec3_dot(f, r->direction);
    double discriminant = radius2 - vec3_norm2(vec3_madd(f, r->direction, b));
    double beyond = b - h;
    bool rejected = b - radius >= h ||
                    (c > 0.0 && b > h &&
                     beyond * beyond >= discriminant + 0x1p-30 * (c + 2.0 * radius2));
    if (!rejected) {
        *best = (nearest){h, HIT_SPHERE, (uint32_t)i, {0, 0, 0, 0}};
        return;
    }
    sw_nearest_in_order(lanes, &w, best);
}

static bool sw_occluded(const sphere_lanes *lanes, const rt_ray *r, double tmax)
{
    const sw_vec ox = sw_set1(r->origin.x), oy = sw_set1(r->origin.y), oz = sw_set1(r->origin.z);
    const sw_vec dx = sw_set1(r->direction.x), dy = sw_set1(r->direction.y),
                 dz = sw_set1(r->direction.z);
    const sw_vec limit = sw_set1(tmax), zero = sw_set1(0.0), sign = sw_set1(-0.0);
    for (int i = 0; i < lanes->count; i += SW_W) {
        const double *p = &lanes->blocks[i / SPHERE_LANES * SPHERE_BLOCK + i % SPHERE_LANES];
        sw_vec fx = sw_sub(ox, sw_load(p));
        sw_vec fy = sw_sub(oy, sw_load(p + SPHERE_LANES));
        sw_vec fz = sw_sub(oz, sw_load(p + 2 * SPHERE_LANES));
        sw_vec radius2 = sw_load(p + 4 * SPHERE_LANES);
        sw_vec c = sw_sub(sw_dot(fx, fy, fz, fx, fy, fz), radius2);
        sw_vec b = sw_xor(sw_dot(fx, fy, fz, dx, dy, dz), sign);
        sw_vec outside = sw_gt(c, zero);
        /* From outside the point nearest the centre (b < tmax ? b : tmax),
         * from inside the far end. */
        sw_vec along = sw_blend(limit, sw_min(b, limit), outside);
        sw_vec ex = sw_add(fx, sw_mul(dx, along)), ey = sw_add(fy, sw_mul(dy, along)),
               ez = sw_add(fz, sw_mul(dz, along));
        sw_vec distance2 = sw_dot(ex, ey, ez, ex, ey, ez);
        sw_vec enters = sw_andnot(sw_le(b, zero), sw_and(outside, sw_lt(distance2, radius2)));
        sw_vec leaves = sw_andnot(outside, sw_gt(distance2, radius2));
        if (sw_mask(sw_or(enters, leaves)) & sw_valid(lanes->count, i))
            return true;
    }
    return false;
}

static const sphere_kernels sw_kernels = {sw_nearest, sw_occluded};

const sphere_kernels *SW_KERNELS(void) { return &sw_kernels; }
