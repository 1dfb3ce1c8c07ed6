/* sampler.c — Owen-scrambled Sobol points and the hashed independent baseline.
 *
 * Sobol: Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020. The
 * sample index is shuffled per pixel by a nested uniform (Owen) scramble, a
 * 4-D Sobol point is taken at the shuffled index, and each coordinate is Owen
 * scrambled with its own seed. Dimensions past 4 are "padded": block k of four
 * dimensions uses an independent shuffle and scramble, which keeps each 4-D
 * block well stratified and the blocks decorrelated.
 *
 * Past SOBOL_DIMENSIONS (the pixel filter, the lens and the first bounce) the
 * Sobol sampler hands out the hashed independent numbers: stratifying deep
 * bounces gains little (their contributions are already averaged over many
 * paths) and a scrambled Sobol coordinate costs ~3× a hash, so the padding
 * made QMC lose to the independent sampler at equal time (bench/README.md).
 *
 * The even and the odd samples of a pixel are two independently scrambled
 * Sobol sequences (sample i is point i/2 of half i mod 2), not one sequence
 * split in two: the film keeps the halves apart to estimate the variance of
 * the mean as (a − b)²/4, which is unbiased only when the halves are
 * independent. Halves of one net are anti-correlated (each takes one point
 * of every consecutive pair of the net), which made that estimate read up to
 * 1.9× the true error at 256 spp (bench/README.md, "Error estimate"); two
 * independent scrambles cost the combined image little of its stratification
 * (Owen 1997: the variance of the mean of independent replicates is the
 * replicates' variance over their count, exactly). */
#include "../internal/sampler.h"

#include "../internal/sobol_tables.h"

uint32_t hash_u32(uint32_t x)
{
    /* lowbias32 (Chris Wellons' hash prospector): a full-avalanche bijection. */
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

uint32_t hash_combine(uint32_t seed, uint32_t v)
{
    return seed ^ (hash_u32(v) + 0x9e3779b9u + (seed << 6) + (seed >> 2));
}

static inline uint32_t reverse_bits(uint32_t x)
{
    /* Bits within each byte, then the bytes with one bswap instruction. */
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    return __builtin_bswap32(x);
}

/* Burley's improvement of the Laine–Karras permutation: a hash in which each
 * bit depends only on the bits below it, so applied to bit-reversed values it
 * permutes like an Owen scramble. */
static inline uint32_t laine_karras_permutation(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

/* A nested uniform scramble is reverse ∘ LK ∘ reverse. The shuffled index
 * is only ever fed to the Sobol tables and the Sobol value only ever to the
 * value's scramble, so the tables take the index bit-reversed and give the
 * value bit-reversed (tools/gen_sobol_tables.py): two of the four
 * reversals per coordinate fall away, with the same numbers out. */
static inline uint32_t shuffled_index_reversed(uint32_t index, uint32_t seed)
{
    return laine_karras_permutation(reverse_bits(index), seed);
}

static inline uint32_t scramble_reversed(uint32_t x_reversed, uint32_t seed)
{
    return reverse_bits(laine_karras_permutation(x_reversed, seed));
}

/* The bit-reversed Sobol coordinate `dim` at the index whose bit reversal
 * is `index_reversed`: the XOR of the direction numbers its bits select,
 * four bytes at a time. */
static inline uint32_t sobol_sample_reversed(uint32_t index_reversed, uint32_t dim)
{
    const uint32_t (*table)[256] = sobol_reversed_tables[dim];
    return table[0][index_reversed & 0xffu] ^ table[1][(index_reversed >> 8) & 0xffu] ^
           table[2][(index_reversed >> 16) & 0xffu] ^ table[3][index_reversed >> 24];
}

void sampler_start(sampler *s, rt_sampler_type type, uint32_t pixel, uint32_t index,
                   uint32_t seed)
{
    s->type = type;
    s->pixel_seed = hash_combine(hash_u32(seed), pixel);
    s->index = index;
    s->sample_seed = hash_combine(s->pixel_seed, index);
    s->point = index >> 1;
    s->half_seed = hash_combine(s->pixel_seed, index & 1u);
}

sampler sampler_stream(const sampler *s, uint32_t stream)
{
    sampler out = *s;
    out.pixel_seed = hash_combine(s->pixel_seed, stream);
    out.sample_seed = hash_combine(out.pixel_seed, out.index);
    out.half_seed = hash_combine(out.pixel_seed, out.index & 1u);
    return out;
}

static double to_unit(uint32_t x) { return (double)x * 0x1p-32; }

double sampler_get(const sampler *s, uint32_t dim)
{
    if (s->type == RT_SAMPLER_INDEPENDENT || dim >= SOBOL_DIMENSIONS) {
        uint32_t h = hash_combine(s->sample_seed, dim);
        return to_unit(hash_u32(h));
    }
    uint32_t block_seed = hash_combine(s->half_seed, dim / 4u);
    uint32_t shuffled = shuffled_index_reversed(s->point, block_seed);
    uint32_t x = sobol_sample_reversed(shuffled, dim % 4u);
    return to_unit(scramble_reversed(x, hash_combine(block_seed, dim % 4u + 1u)));
}

void sampler_get2(const sampler *s, uint32_t dim, double *u, double *v)
{
    if (s->type == RT_SAMPLER_INDEPENDENT || dim % 2u != 0 || dim >= SOBOL_DIMENSIONS) {
        *u = sampler_get(s, dim);
        *v = sampler_get(s, dim + 1);
        return;
    }
    /* Both coordinates share the block's shuffled index: one scramble less. */
    uint32_t block_seed = hash_combine(s->half_seed, dim / 4u);
    uint32_t shuffled = shuffled_index_reversed(s->point, block_seed);
    uint32_t x = sobol_sample_reversed(shuffled, dim % 4u);
    uint32_t y = sobol_sample_reversed(shuffled, dim % 4u + 1u);
    *u = to_unit(scramble_reversed(x, hash_combine(block_seed, dim % 4u + 1u)));
    *v = to_unit(scramble_reversed(y, hash_combine(block_seed, dim % 4u + 2u)));
}
