/* scene_rebase.h — the scene as the render sees it: positions relative to
 * an origin chosen once (scene_rebase.c). */
#ifndef RT_SCENE_REBASE_H
#define RT_SCENE_REBASE_H

#include <stdbool.h>

#include "vec3.h"

/* The origin of the render's coordinates: one of the objects' own points
 * (sphere centres, plane points, first triangle vertices, mesh origins) of
 * the objects that do not emit, the one nearest the middle of their bounds;
 * (0, 0, 0) without objects. An input point, not a computed one, so every
 * other input's difference to it is exact where they are close. It depends
 * on the dark objects alone, never on the camera or the lights, so a view
 * edit or a moved light keeps it, and rt_renderer_reset_view and
 * rt_renderer_reset_spheres render what a new renderer renders. */
rt_vec3 scene_rebase_origin(const rt_scene *scene);

/* A shallow copy of `scene` whose positions (camera, spheres, point
 * lights, planes, triangles, mesh origins) are relative to `origin`;
 * materials, textures and the mesh arrays stay the scene's. NULL when out
 * of memory. A validated scene's positions lie within ±RT_MAX_COORDINATE,
 * so every difference is finite. */
rt_scene *scene_rebased(const rt_scene *scene, rt_vec3 origin);
void scene_rebased_free(rt_scene *rebased);

#endif
