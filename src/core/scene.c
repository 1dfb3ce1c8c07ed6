/* scene.c — the scene container: growable arrays of plain data (materials,
 * spheres, planes, triangles, meshes, textures, lights) and their owner's
 * init, add and free. What the integrators ask of a scene is in
 * scene_geometry.c. */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "internal/input_file.h"
#include "internal/scene.h"

void rt_scene_init(rt_scene *scene)
{
    memset(scene, 0, sizeof *scene);
    scene->width = 512;
    scene->height = 512;
    scene->camera = (rt_camera){
        .position = {0, 0, 0}, .look_at = {0, 0, -1}, .up = {0, 1, 0}, .fov = 60.0};
    scene->integrator = (rt_integrator){
        .type = RT_INTEGRATOR_DIRECT,
        .shadows = false,
        .max_depth = 8,
        .rr_depth = 4,
        .light_sampling = true,
        .caustics = true,
        .caustic_paths = 0.25,
        .sampler = RT_SAMPLER_SOBOL,
        .filter = RT_FILTER_BOX,
        .jitter = false,
        .spp = 64,
        .target_error = 0.0,
        .min_spp = 16,
        .seed = 0,
        .equiangular = true,
        .transmittance = RT_TRANSMITTANCE_RATIO,
    };
    scene->environment.intensity = 1.0;
}

static void mesh_arrays_free(rt_mesh *m)
{
    free(m->positions);
    free(m->normals);
    free(m->tangents);
    free(m->uvs);
    free(m->indices);
}

void rt_scene_free(rt_scene *scene)
{
    free(scene->materials);
    free(scene->spheres);
    free(scene->point_lights);
    free(scene->planes);
    free(scene->triangles);
    for (int i = 0; i < scene->mesh_count; i++)
        mesh_arrays_free(&scene->meshes[i]);
    free(scene->meshes);
    for (int i = 0; i < scene->texture_count; i++)
        if (!scene->textures[i].borrowed) {
            free(scene->textures[i].texels);
            free(scene->textures[i].alpha);
        }
    free(scene->textures);
    free(scene->environment.texels);
    for (int i = 0; i < scene->medium_count; i++)
        free(scene->media[i].density);
    free(scene->media);
    free(scene->inputs);
    rt_scene_init(scene);
}

/* Doubles the capacity when full; the capacity is the next power of two of
 * the count, so it need not be stored. */
static void *grow(void *array, int count, size_t item_size, int limit)
{
    if (count >= limit)
        return NULL;
    if (count == 0 || (count & (count - 1)) == 0) {
        size_t capacity = count == 0 ? 4 : (size_t)count * 2;
        return realloc(array, capacity * item_size);
    }
    return array;
}

#define SCENE_APPEND(array, count, item, limit)                                                \
    do {                                                                                       \
        void *grown = grow((array), (count), sizeof *(array), (limit));                        \
        if (!grown)                                                                            \
            return -1;                                                                         \
        (array) = grown;                                                                       \
        (array)[(count)] = *(item);                                                            \
        return (count)++;                                                                      \
    } while (0)

int rt_scene_add_material(rt_scene *scene, const rt_material *material)
{
    SCENE_APPEND(scene->materials, scene->material_count, material, RT_MAX_MATERIALS);
}

int rt_scene_add_sphere(rt_scene *scene, const rt_sphere *sphere)
{
    SCENE_APPEND(scene->spheres, scene->sphere_count, sphere, RT_MAX_OBJECTS);
}

int rt_scene_add_medium(rt_scene *scene, const rt_medium *medium)
{
    rt_medium *grown = grow(scene->media, scene->medium_count, sizeof *scene->media, RT_MAX_MEDIA);
    if (!grown) {
        free(medium->density); /* the scene owns the grid, also on failure (rt.h) */
        return -1;
    }
    scene->media = grown;
    scene->media[scene->medium_count] = *medium;
    return scene->medium_count++;
}

int rt_scene_add_point_light(rt_scene *scene, const rt_point_light *light)
{
    SCENE_APPEND(scene->point_lights, scene->point_light_count, light, RT_MAX_LIGHTS);
}

int rt_scene_add_plane(rt_scene *scene, const rt_plane *plane)
{
    SCENE_APPEND(scene->planes, scene->plane_count, plane, RT_MAX_OBJECTS);
}

int rt_scene_add_triangle(rt_scene *scene, const rt_triangle *triangle)
{
    SCENE_APPEND(scene->triangles, scene->triangle_count, triangle, RT_MAX_OBJECTS);
}

size_t rt_scene_triangle_total(const rt_scene *scene)
{
    size_t n = (size_t)scene->triangle_count;
    for (int i = 0; i < scene->mesh_count; i++)
        n += (size_t)scene->meshes[i].triangle_count;
    return n;
}

int rt_scene_add_mesh(rt_scene *scene, const rt_mesh *mesh)
{
    size_t total = rt_scene_triangle_total(scene) + (size_t)(mesh->triangle_count > 0 ? mesh->triangle_count : 0);
    void *grown = total > RT_MAX_TRIANGLES ? NULL
                  : grow(scene->meshes, scene->mesh_count, sizeof *scene->meshes, RT_MAX_OBJECTS);
    if (!grown) {
        rt_mesh copy = *mesh;
        mesh_arrays_free(&copy);
        return -1;
    }
    scene->meshes = grown;
    scene->meshes[scene->mesh_count] = *mesh;
    return scene->mesh_count++;
}

int rt_scene_add_texture(rt_scene *scene, const rt_texture *texture)
{
    void *grown = grow(scene->textures, scene->texture_count, sizeof *scene->textures, RT_MAX_TEXTURES);
    if (!grown) {
        if (!texture->borrowed) {
            free(texture->texels);
            free(texture->alpha);
        }
        return -1;
    }
    scene->textures = grown;
    scene->textures[scene->texture_count] = *texture;
    return scene->texture_count++;
}

bool scene_record_input(rt_scene *scene, uint64_t device, uint64_t inode)
{
    if (scene_has_input(scene, device, inode))
        return true;
    void *grown = grow(scene->inputs, scene->input_count, sizeof *scene->inputs, INT_MAX / 2);
    if (!grown)
        return false;
    scene->inputs = grown;
    scene->inputs[scene->input_count++] = (struct rt_input_file){device, inode};
    return true;
}

bool scene_has_input(const rt_scene *scene, uint64_t device, uint64_t inode)
{
    for (int i = 0; i < scene->input_count; i++)
        if (scene->inputs[i].device == device && scene->inputs[i].inode == inode)
            return true;
    return false;
}

bool rt_scene_uses_file(const rt_scene *scene, const char *path)
{
    uint64_t device, inode;
    return input_file_identity(path, &device, &inode) && scene_has_input(scene, device, inode);
}

int rt_scene_find_material(const rt_scene *scene, const char *name)
{
    for (int i = 0; i < scene->material_count; i++)
        if (strcmp(scene->materials[i].name, name) == 0)
            return i;
    return -1;
}

void rt_scene_apply_overrides(rt_scene *scene, const rt_scene_overrides *o)
{
    if (o->width)
        scene->width = o->width;
    if (o->height)
        scene->height = o->height;
    if (o->spp)
        scene->integrator.spp = o->spp;
    else if (o->time_budget > 0.0)
        scene->integrator.spp = RT_MAX_SPP;
    if (o->seed >= 0)
        scene->integrator.seed = (uint32_t)o->seed;
    if (o->target_error > 0.0)
        scene->integrator.target_error = o->target_error;
    if (o->sampler >= 0)
        scene->integrator.sampler = (rt_sampler_type)o->sampler;
    if (o->light_sampling >= 0)
        scene->integrator.light_sampling = o->light_sampling;
}
