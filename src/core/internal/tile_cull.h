/* tile_cull.h — which spheres the camera rays of one image tile can hit. */
#ifndef RT_TILE_CULL_H
#define RT_TILE_CULL_H

#include "camera.h"
#include "scene.h"

/* Tiles with more spheres than this skip culling (a BVH serves them). */
#define TILE_CULL_MAX_SPHERES 64

/* Fills `out` with the indices of the spheres that a camera ray through
 * image positions [x0 − 2, x1 + 2] × [y0 − 2, y1 + 2] can hit, and returns
 * how many; −1 when culling does not apply (no shared camera origin:
 * `camera_origin` NULL; spheres in a BVH; too many spheres). The camera is
 * `camera`, its rays' per-sphere origin terms `camera_origin`. Conservative: a sphere left out is
 * one no such ray can reach, so results stay bit-identical. Ordered by
 * where the tile's central ray meets them, nearest first (then the ones it
 * misses, by index): a pixel's first test then usually finds its nearest
 * hit, and the spheres behind it are rejected before their square root. */
int tile_cull_spheres(const scene_geometry *g, const camera_frame *camera,
                      const origin_cache *camera_origin, int x0, int y0, int x1, int y1,
                      int *out);

#endif
