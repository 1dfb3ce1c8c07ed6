/* files.h — checks on the files a front end is given. */
#ifndef RT_FRONTEND_FILES_H
#define RT_FRONTEND_FILES_H

#include <stdbool.h>
#include <stddef.h>

#include "../core/rt.h"

/* False, with a one-line reason in `why`, if `output` is the same file as
 * one of the `count` inputs (same device and inode: through symbolic and
 * hard links too), which writing the image would destroy. An output that
 * does not exist yet, or a NULL input, is never the same. */
bool output_is_not_an_input(const char *output, const char *const *inputs, size_t count,
                            char *why, size_t why_size);

/* The same after the load, for the files the scene itself read (its
 * meshes, their MTL files and textures): rt_scene_uses_file. */
bool output_is_not_a_scene_input(const char *output, const rt_scene *scene, char *why,
                                 size_t why_size);

#endif
