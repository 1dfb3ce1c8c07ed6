/* spheres_wide.c — the linear sphere loop two spheres at a time (SSE2, every
 * x86-64 CPU), and the structure-of-arrays layout both widths read
 * (internal/spheres_wide.h). A scene of a few spheres (smallpt's nine: walls
 * of radius 1e5, two balls and a light) tests every sphere for every ray;
 * one sphere's test is a short chain of dependent operations and branches
 * that the vector units can run side by side for several spheres. The
 * tests are sphere.h's, Haines et al., "Precision Improvements for
 * Ray/Sphere Intersection" (Ray Tracing Gems, ch. 7), the same operations
 * in the same order, so the hit is the scalar loop's to the last bit
 * (internal/spheres_wide_body.h). */
#include <stdlib.h>
#include <string.h>

#include "../internal/spheres_wide.h"

sphere_lanes *sphere_lanes_build(const rt_sphere *spheres, int count)
{
#ifdef __SSE2__
    bool avx2 = false;
#if defined(__x86_64__) && defined(__GNUC__)
    avx2 = spheres4_kernels() && __builtin_cpu_supports("avx2");
#endif
    /* Whole groups; a last one of three spheres on AVX2 too (one lane idle). */
    int width = avx2 ? 4 : 2, rest = count % width;
    count -= rest < 3 ? rest : 0;
    if (count <= 0)
        return NULL;
    sphere_lanes *lanes = malloc(sizeof *lanes);
    size_t blocks = ((size_t)count + SPHERE_LANES - 1) / SPHERE_LANES;
    /* A block is 160 bytes, a multiple of the alignment as aligned_alloc wants. */
    double *data = lanes ? aligned_alloc(32, sizeof(double) * SPHERE_BLOCK * blocks) : NULL;
    if (!data) {
        free(lanes);
        return NULL;
    }
    memset(data, 0, sizeof(double) * SPHERE_BLOCK * blocks);
    for (int k = 0; k < count; k++) {
        double *p = &data[k / SPHERE_LANES * SPHERE_BLOCK + k % SPHERE_LANES];
        p[0] = spheres[k].center.x;
        p[SPHERE_LANES] = spheres[k].center.y;
        p[2 * SPHERE_LANES] = spheres[k].center.z;
        p[3 * SPHERE_LANES] = spheres[k].radius;
        p[4 * SPHERE_LANES] = spheres[k].radius * spheres[k].radius;
    }
    *lanes = (sphere_lanes){data, count, avx2 ? spheres4_kernels() : spheres2_kernels()};
    return lanes;
#else
    (void)spheres, (void)count;
    return NULL;
#endif
}

void sphere_lanes_free(sphere_lanes *lanes)
{
    if (lanes)
        free(lanes->blocks);
    free(lanes);
}

#ifdef __SSE2__
#include <emmintrin.h>

#define SW_W 2
typedef __m128d sw_vec;
#define sw_set1 _mm_set1_pd
#define sw_load _mm_load_pd
#define sw_store _mm_storeu_pd
#define sw_add _mm_add_pd
#define sw_sub _mm_sub_pd
#define sw_mul _mm_mul_pd
#define sw_div _mm_div_pd
#define sw_sqrt _mm_sqrt_pd
#define sw_and _mm_and_pd
#define sw_or _mm_or_pd
#define sw_andnot _mm_andnot_pd
#define sw_xor _mm_xor_pd
#define sw_lt _mm_cmplt_pd
#define sw_le _mm_cmple_pd
#define sw_gt _mm_cmpgt_pd
#define sw_ge _mm_cmpge_pd
#define sw_neq _mm_cmpneq_pd
#define sw_min _mm_min_pd
#define sw_max _mm_max_pd
#define sw_eq _mm_cmpeq_pd
#define sw_mask _mm_movemask_pd
#define sw_first _mm_cvtsd_f64
#define sw_iota() _mm_setr_pd(0.0, 1.0)
#define sw_swap_pairs(v) _mm_shuffle_pd(v, v, 1)
/* SSE2 has no blendv. */
static inline sw_vec sw_blend(sw_vec a, sw_vec b, sw_vec m)
{
    return _mm_or_pd(_mm_and_pd(m, b), _mm_andnot_pd(m, a));
}

#define SW_KERNELS spheres2_kernels
#include "../internal/spheres_wide_body.h"

#else

const sphere_kernels *spheres2_kernels(void) { return NULL; }

#endif
