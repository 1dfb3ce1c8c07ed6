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
