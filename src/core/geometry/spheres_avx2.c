/* spheres_avx2.c — the linear sphere loop four spheres at a time, one AVX
 * instruction per operation of sphere.h for four of them (the text is
 * internal/spheres_wide_body.h, as for the two-wide loop of spheres_wide.c).
 * The Makefile compiles this file alone with -mavx2 (which enables no FMA:
 * the roundings stay sphere.h's); nothing here runs unless the CPU has
 * AVX2 (sphere_lanes_build checks), and without the flag the file compiles
 * to spheres4_kernels() = NULL. */
#include "../internal/spheres_wide.h"

#ifdef __AVX2__
#include <immintrin.h>

#define SW_W 4
typedef __m256d sw_vec;
#define sw_set1 _mm256_set1_pd
#define sw_load _mm256_load_pd
#define sw_store _mm256_storeu_pd
#define sw_add _mm256_add_pd
#define sw_sub _mm256_sub_pd
#define sw_mul _mm256_mul_pd
#define sw_div _mm256_div_pd
#define sw_sqrt _mm256_sqrt_pd
#define sw_and _mm256_and_pd
#define sw_or _mm256_or_pd
#define sw_andnot _mm256_andnot_pd
#define sw_xor _mm256_xor_pd
#define sw_lt(a, b) _mm256_cmp_pd(a, b, _CMP_LT_OQ)
#define sw_le(a, b) _mm256_cmp_pd(a, b, _CMP_LE_OQ)
#define sw_gt(a, b) _mm256_cmp_pd(a, b, _CMP_GT_OQ)
#define sw_ge(a, b) _mm256_cmp_pd(a, b, _CMP_GE_OQ)
#define sw_neq(a, b) _mm256_cmp_pd(a, b, _CMP_NEQ_UQ)
#define sw_min _mm256_min_pd
#define sw_max _mm256_max_pd
#define sw_eq(a, b) _mm256_cmp_pd(a, b, _CMP_EQ_OQ)
#define sw_mask _mm256_movemask_pd
#define sw_first _mm256_cvtsd_f64
#define sw_iota() _mm256_setr_pd(0.0, 1.0, 2.0, 3.0)
#define sw_swap_pairs(v) _mm256_permute_pd(v, 5)
#define sw_swap_halves(v) _mm256_permute2f128_pd(v, v, 1)
#define sw_blend _mm256_blendv_pd

#define SW_KERNELS spheres4_kernels
#include "../internal/spheres_wide_body.h"

#else

const sphere_kernels *spheres4_kernels(void) { return NULL; }

#endif
