/* sampling.h — warps from [0,1)² to the distributions the renderer draws
 * from, each with its pdf (tested by chi-square in tests/test_sampling.c). */
#ifndef RT_SAMPLING_H
#define RT_SAMPLING_H

#include "vec3.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Shirley–Chiu concentric map onto the unit disk: uniform, pdf 1/π. */
void sample_concentric_disk(double u, double v, double *x, double *y);

/* Cosine-weighted direction around +z: pdf cosθ/π. */
rt_vec3 sample_cosine_hemisphere(double u, double v);

/* Uniform direction in the cone cosθ ≥ cos_max around +z: pdf 1/(2π(1−cos_max)).
 * one_minus_cos_max is passed separately to keep precision for tiny cones. */
rt_vec3 sample_cone(double u, double v, double one_minus_cos_max);

/* sample_cone in two halves, the same numbers: the azimuth φ = 2πv, which
 * depends on v alone (a caller that draws it first overlaps its polynomial
 * with the work that finds the cone), then the direction at cosθ uniform in
 * [cos_max, 1] (cos_max = 1 − one_minus_cos_max, in [−1, 1]). */
typedef struct cone_azimuth {
    double cos_phi, sin_phi;
} cone_azimuth;

cone_azimuth sample_cone_azimuth(double v);

static inline rt_vec3 sample_cone_at(double u, double one_minus_cos_max, cone_azimuth phi)
{
    /* sin²θ = (1−cosθ)(1+cosθ) keeps digits for tiny cones where 1 − cos²θ
     * would cancel. */
    double one_minus_cos = u * one_minus_cos_max;
    double sin_theta = sqrt(max2(one_minus_cos * (2.0 - one_minus_cos), 0.0));
    return vec3(phi.cos_phi * sin_theta, phi.sin_phi * sin_theta, 1.0 - one_minus_cos);
}

/* Pixel filters as warps of one uniform coordinate to an offset from the
 * pixel centre, in pixels; pdf is the filter itself (it integrates to 1). */
double sample_tent(double u);             /* triangle on [−1, 1] */
double sample_gaussian(double u);         /* σ = 0.5, truncated at ±1.5 */
double sample_smallpt(double u, int sub); /* smallpt: sub-pixel `sub` ∈ {0,1} of 2 */
double tent_pdf(double x);
double gaussian_pdf(double x);
double smallpt_pdf(double x); /* of sample_smallpt over both sub-pixels */

/* The density of a filter's offsets from the pixel centre along one axis,
 * and the radius beyond which it is 0. */
double pixel_filter_pdf(rt_filter_type filter, double x);
double pixel_filter_radius(rt_filter_type filter);

#endif
