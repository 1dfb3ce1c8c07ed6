/* sampling.c — warps from the unit square to the renderer's distributions.
 * Each pdf is stated in sampling.h and checked by a chi-square test. */
#include "internal/sampling.h"

void sample_concentric_disk(double u, double v, double *x, double *y)
{
    /* Shirley & Chiu, "A Low Distortion Map Between Disk and Square" (1997):
     * keeps QMC stratification, unlike the polar r = √u map. */
    double a = 2.0 * u - 1.0, b = 2.0 * v - 1.0;
    if (a == 0.0 && b == 0.0) {
        *x = *y = 0.0;
        return;
    }
    double r, phi;
    if (fabs(a) > fabs(b)) {
        r = a;
        phi = (M_PI / 4.0) * (b / a);
    } else {
        r = b;
        phi = M_PI / 2.0 - (M_PI / 4.0) * (a / b);
    }
    *x = r * cos(phi);
    *y = r * sin(phi);
}

rt_vec3 sample_cosine_hemisphere(double u, double v)
{
    /* Malley's method: project a uniform disk sample up onto the hemisphere. */
    double x, y;
    sample_concentric_disk(u, v, &x, &y);
    double z = sqrt(fmax(0.0, 1.0 - x * x - y * y));
    return vec3(x, y, z);
}

rt_vec3 sample_cone(double u, double v, double one_minus_cos_max)
{
    /* cosθ uniform in [cos_max, 1]; sin²θ = (1−cosθ)(1+cosθ) keeps digits for
     * tiny cones where 1 − cos²θ would cancel. */
    double one_minus_cos = u * one_minus_cos_max;
    double cos_theta = 1.0 - one_minus_cos;
    double sin_theta = sqrt(fmax(0.0, one_minus_cos * (2.0 - one_minus_cos)));
    double phi = 2.0 * M_PI * v;
    return vec3(cos(phi) * sin_theta, sin(phi) * sin_theta, cos_theta);
}

double sample_tent(double u)
{
    /* Inverse CDF of the triangle 1 − |x| on [−1, 1]. */
    double w = 2.0 * u;
    return w < 1.0 ? sqrt(w) - 1.0 : 1.0 - sqrt(2.0 - w);
}

double tent_pdf(double x) { return fabs(x) < 1.0 ? 1.0 - fabs(x) : 0.0; }

/* Truncated Gaussian σ = 0.5 on [−1.5, 1.5], inverted with the erf series of
 * the standard normal quantile (Acklam's rational approximation is overkill
 * here: we bisect the CDF, which is exact to double precision in 60 steps and
 * costs nothing next to tracing a ray). */
static double gaussian_cdf(double x) { return 0.5 * (1.0 + erf(x / (0.5 * sqrt(2.0)))); }

double sample_gaussian(double u)
{
    const double radius = 1.5;
    double lo_cdf = gaussian_cdf(-radius), hi_cdf = gaussian_cdf(radius);
    double target = lo_cdf + u * (hi_cdf - lo_cdf);
    double lo = -radius, hi = radius;
    for (int i = 0; i < 60; i++) {
        double mid = 0.5 * (lo + hi);
        if (gaussian_cdf(mid) < target)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

double gaussian_pdf(double x)
{
    const double radius = 1.5, sigma = 0.5;
    if (fabs(x) > radius)
        return 0.0;
    double norm = gaussian_cdf(radius) - gaussian_cdf(-radius);
    return exp(-0.5 * x * x / (sigma * sigma)) / (sigma * sqrt(2.0 * M_PI)) / norm;
}

double smallpt_pdf(double x)
{
    /* Offsets (sub − 0.5 + t)/2, t ~ tent: the mean of the two halves'
     * densities 2·tent(2x ± 0.5). */
    return tent_pdf(2.0 * x + 0.5) + tent_pdf(2.0 * x - 0.5);
}

double pixel_filter_pdf(rt_filter_type filter, double x)
{
    switch (filter) {
    case RT_FILTER_BOX: return x >= -0.5 && x < 0.5 ? 1.0 : 0.0;
    case RT_FILTER_TENT: return tent_pdf(x);
    case RT_FILTER_GAUSSIAN: return gaussian_pdf(x);
    case RT_FILTER_SMALLPT: return smallpt_pdf(x);
    }
    return 0.0;
}

double pixel_filter_radius(rt_filter_type filter)
{
    switch (filter) {
    case RT_FILTER_BOX: return 0.5;
    case RT_FILTER_TENT: return 1.0;
    case RT_FILTER_GAUSSIAN: return 1.5;
    case RT_FILTER_SMALLPT: return 0.75;
    }
    return 0.0;
}

double sample_smallpt(double u, int sub)
{
    /* smallpt: x = (sub + 0.5 + tent)/2 with tent on [−1, 1], as an offset
     * from the pixel's centre at 0.5. */
    return (sub + 0.5 + sample_tent(u)) * 0.5 - 0.5;
}
