/* files.c — an output that is one of the render's inputs is refused before
 * any work (files.h): `-o scene.json` would replace the scene with an image. */
#include <stdio.h>
#include <sys/stat.h>

#include "files.h"

bool output_is_not_an_input(const char *output, const char *const *inputs, size_t count,
                            char *why, size_t why_size)
{
    struct stat out;
    if (stat(output, &out) != 0)
        return true; /* a new file: the writer reports any other problem */
    for (size_t i = 0; i < count; i++) {
        struct stat in;
        if (inputs[i] && stat(inputs[i], &in) == 0 && in.st_dev == out.st_dev &&
            in.st_ino == out.st_ino) {
            snprintf(why, why_size,
                     "-o %s: that is the input file %s; writing the image would destroy it "
                     "(choose another output name)",
                     output, inputs[i]);
            return false;
        }
    }
    return true;
}

bool output_is_not_a_scene_input(const char *output, const rt_scene *scene, char *why,
                                 size_t why_size)
{
    if (!rt_scene_uses_file(scene, output))
        return true;
    snprintf(why, why_size,
             "-o %s: that is the input file of a mesh or texture the scene reads; writing the "
             "image would destroy it (choose another output name)",
             output);
    return false;
}
