/* traverse.h — the traversals of the triangle BVH's wide forms, one per
 * SIMD width (internal/wide_box.h and internal/wide_traverse.h are their
 * one text): four-wide with
 * SSE, which every x86-64 CPU runs, and eight-wide with AVX2, compiled with
 * -mavx2 on its own and used only where the CPU has it (scene_geometry.c
 * asks). Both find the nearest hit the linear loop finds; where two
 * triangles tie exactly in t, which is reported may depend on the width. */
#ifndef RT_TRAVERSE_H
#define RT_TRAVERSE_H

#include "triangle_leaf.h"

#ifdef __SSE2__
void traverse4_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best);
bool traverse4_occluded(const scene_geometry *g, const rt_ray *r, double tmax);
/* The four-wide box test alone, for the tests: bit k set when child k may
 * overlap [tmin, tmax], entry[k] a lower bound of its entry distance. */
int traverse4_box_mask(const bvh_quad *node, const rt_ray *r, float tmin, float tmax, float entry[4]);
#endif

/* Whether traverse8.c was compiled for AVX2 (the Makefile compiles it with
 * -mavx2 on x86-64); the CPU must also have it before anything below is
 * called. */
bool traverse8_compiled(void);
void traverse8_nearest(const scene_geometry *g, const rt_ray *r, double tmin, nearest *best);
bool traverse8_occluded(const scene_geometry *g, const rt_ray *r, double tmax);
/* The eight-wide box test alone, for the tests: traverse4_box_mask's
 * contract for eight children. */
int traverse8_box_mask(const bvh_oct *node, const rt_ray *r, float tmin, float tmax, float entry[8]);

#endif
