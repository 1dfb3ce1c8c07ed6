/* sampling.c — warps from the unit square to the renderer's distributions.
 * Each pdf is stated in sampling.h and checked by a chi-square test. */
#include "../internal/sampling.h"

/* sin and cos of |x| ≤ π/4 by their Taylor series to x¹⁷ and x¹⁸ (the
 * first omitted terms are below 2⁻⁵³ there): inline arithmetic instead of
 * a libm call, which the warps below make once per bounce. Horner's rule
 * written out, coefficient by coefficient: as a loop over an array it cost
 * two and a half times the instructions. */
static inline void sincos_octant(double x, double *s, double *c)
{
    /* (sin x − x)/x³ and (1 − cos x)/x² as polynomials in z = x². */
    double z = x * x;
    double sin_poly =
        -1.0 / 6.0 +
        z * (1.0 / 120.0 +
             z * (-1.0 / 5040.0 +
                  z * (1.0 / 362880.0 +
                       z * (-1.0 / 39916800.0 +
                            z * (1.0 / 6227020800.0 +
                                 z * (-1.0 / 1307674368000.0 + z * (1.0 / 355687428096000.0)))))));
    double cos_poly =
        -0.5 +
        z * (1.0 / 24.0 +
             z * (-1.0 / 720.0 +
                  z * (1.0 / 40320.0 +
                       z * (-1.0 / 3628800.0 +
                            z * (1.0 / 479001600.0 +
                                 z * (-1.0 / 87178291200.0 +
                                      z * (1.0 / 20922789888000.0 +
                                           z * (-1.0 / 6402373705728000.0))))))));
    *s = x + x * z * sin_poly;
    *c = 1.0 + z * cos_poly;
}

/* sin and cos of 2πt for t ∈ [0, 1). The reduction is exact in binary:
 * 8t = octant + r. In octant k the angle is (k − k mod 2)·π/4 + r·π/4, or
 * for odd k, (k + 1)·π/4 − (1 − r)·π/4: a quadrant's multiple of π/2 plus
 * or minus at most π/4, whose sine and cosine swap roles. Selects and signs
 * rather than branches: t is random, so a branch on its octant would be
 * mispredicted most of the time. */
static void sincos_turns(double t, double *s, double *c)
{
    double scaled = 8.0 * t;
    int octant = (int)scaled;
    double r = scaled - octant;
    /* odd ? 1 − r : r, exactly: (−1)·r and 0 + r round nothing. */
    double odd = octant & 1;
    double sin_cos[2];
    sincos_octant((odd + (1.0 - 2.0 * odd) * r) * (M_PI / 4.0), &sin_cos[0], &sin_cos[1]);
    /* Quadrant q = octant/2 maps (sin, cos) of the angle past its start,
     * (a, b), to (a, b), (b, −a), (−a, −b), (−b, a): a swap for odd q on
     * top of the odd octant's, sin negated for q = 2, 3, cos for q = 1, 2. */
    int quadrant = (octant >> 1) & 3;
    int swap = (octant ^ quadrant) & 1;
    double sin_sign = 1.0 - (quadrant & 2), cos_sign = 1.0 - ((quadrant + 1) & 2);
    *s = sin_sign * sin_cos[swap];
    *c = cos_sign * sin_cos[swap ^ 1];
}

void sample_concentric_disk(double u, double v, double *x, double *y)
{
    /* Shirley & Chiu, "A Low Distortion Map Between Disk and Square" (1997):
     * keeps QMC stratification, unlike the polar r = √u map. */
    double a = 2.0 * u - 1.0, b = 2.0 * v - 1.0;
    if (a == 0.0 && b == 0.0) {
        *x = *y = 0.0;
        return;
    }
    double r, s, c;
    if (fabs(a) > fabs(b)) {
        r = a;
        sincos_octant((M_PI / 4.0) * (b / a), &s, &c); /* φ = π/4 · b/a */
    } else {
        r = b;
        sincos_octant((M_PI / 4.0) * (a / b), &c, &s); /* φ = π/2 − π/4 · a/b */
    }
    *x = r * c;
    *y = r * s;
}

rt_vec3 sample_cosine_hemisphere(double u, double v)
{
    /* Malley's method: project a uniform disk sample up onto the hemisphere. */
    double x, y;
    sample_concentric_disk(u, v, &x, &y);
    double z = sqrt(fmax(0.0, 1.0 - x * x - y * y));
    return vec3(x, y, z);
}

cone_azimuth sample_cone_azimuth(double v)
{
    cone_azimuth phi;
    sincos_turns(v, &phi.sin_phi, &phi.cos_phi); /* φ = 2πv */
    return phi;
}

rt_vec3 sample_cone(double u, double v, double one_minus_cos_max)
{
    return sample_cone_at(u, one_minus_cos_max, sample_cone_azimuth(v));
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
