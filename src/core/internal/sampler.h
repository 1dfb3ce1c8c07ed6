/* sampler.h — the random numbers of a render as a pure function of
 * (pixel, sample index, dimension, seed), so that any thread, pass size or
 * process split gives the same image. */
#ifndef RT_SAMPLER_H
#define RT_SAMPLER_H

#include <stdint.h>

#include "../rt.h"

typedef struct sampler {
    rt_sampler_type type;
    uint32_t pixel_seed; /* hash of (pixel, seed) */
    uint32_t index;      /* sample index within the pixel */
    uint32_t sample_seed; /* hash of (pixel_seed, index), for the hashed dimensions */
    /* Sobol: the point index within the sample's half (index / 2) and the
     * half's own scramble seed, hash of (pixel_seed, index mod 2). */
    uint32_t point;
    uint32_t half_seed;
} sampler;

/* Dimensions a camera path uses, so that integrators agree on them. Only the
 * first two coordinates of a Sobol 4-D block (dims 4k, 4k+1) form a (0,m,2)
 * net, so the BSDF and the light sample each open a block of their own. */
enum {
    DIM_FILTER_X = 0,
    DIM_FILTER_Y = 1,
    DIM_LENS_U = 2,
    DIM_LENS_V = 3,
    DIM_BOUNCE_BASE = 4, /* then DIM_PER_BOUNCE per bounce: */
    DIM_PER_BOUNCE = 8,
    DIM_BSDF_U = 0,
    DIM_BSDF_V = 1,
    DIM_LOBE_PICK = 2, /* reflect or refract */
    DIM_ROULETTE = 3,
    DIM_LIGHT_U = 4,
    DIM_LIGHT_V = 5,
    DIM_LIGHT_PICK = 6,
    DIM_SPARE = 7
};

/* Dimensions drawn from the Sobol sequence by RT_SAMPLER_SOBOL; later ones
 * are hashed independent numbers (sampler.c says why). */
#define SOBOL_DIMENSIONS 12u

uint32_t hash_u32(uint32_t x);
uint32_t hash_combine(uint32_t seed, uint32_t v);

void sampler_start(sampler *s, rt_sampler_type type, uint32_t pixel, uint32_t index,
                   uint32_t seed);

/* The same sample's numbers for another purpose (a light path): another
 * scramble of the same point set, independent of the first. */
sampler sampler_stream(const sampler *s, uint32_t stream);

/* The sample's coordinate in dimension `dim`, in [0, 1). */
double sampler_get(const sampler *s, uint32_t dim);

/* Dimensions dim and dim + 1 at once (identical to two sampler_get calls,
 * cheaper when dim is even: the pair shares one Sobol block). */
void sampler_get2(const sampler *s, uint32_t dim, double *u, double *v);

static inline uint32_t bounce_dim(int bounce, int which)
{
    return (uint32_t)(DIM_BOUNCE_BASE + DIM_PER_BOUNCE * bounce + which);
}

#endif
