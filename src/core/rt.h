/* rt.h — the whole public API of the rt core.
 *
 * The core is headless: it loads a scene into plain data (rt_scene), prepares a
 * renderer for it (rt_renderer), adds samples to a per-pixel accumulation, and
 * hands out the result as linear radiance. It never includes GL, never touches
 * global mutable state, and every function is safe to call from any thread
 * unless its comment says otherwise.
 *
 * Units and conventions (see README "Units and conventions"):
 *   - lengths are scene units; radiance is W/(sr·m²) per RGB channel, linear;
 *   - a point light's power I is in watts, radiated uniformly: intensity I/(4π);
 *   - diffuse BRDF is albedo/π, so a point light gives
 *         L = albedo/π · max(0, l·n) · I / (4π d²);
 *   - the camera looks down −z in its own frame, fov is vertical in degrees;
 *   - images are stored row 0 = top of the picture.
 */
#ifndef RT_H
#define RT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- basics */

typedef struct rt_vec3 {
    double x, y, z;
} rt_vec3;

typedef enum rt_status {
    RT_OK = 0,
    RT_ERR_IO,       /* a file could not be read or written */
    RT_ERR_PARSE,    /* a file is not valid JSON (or is truncated) */
    RT_ERR_INVALID,  /* a value is out of range, of the wrong type, unknown */
    RT_ERR_NOMEM,    /* an allocation failed or a size is beyond the limits */
    RT_ERR_CANCELLED /* a render was cancelled by rt_renderer_cancel */
} rt_status;

/* Every fallible function fills one of these; the message is one line that
 * names the file, the place in it and the problem. */
#define RT_ERROR_SIZE 512
typedef struct rt_error {
    char message[RT_ERROR_SIZE];
} rt_error;

/* Asked now and then by long work (between the rows or chunks of a file
 * being written, between a denoise's pieces): true stops it. Called on the
 * working thread. */
typedef bool (*rt_write_cancelled_fn)(void *context);

/* Limits that keep hostile input from exhausting memory or time. */
#define RT_MAX_IMAGE_SIDE 16384
#define RT_MAX_IMAGE_PIXELS (64u * 1024u * 1024u)
#define RT_MAX_OBJECTS 1000000
#define RT_MAX_LIGHTS 65536
#define RT_MAX_MATERIALS 65536
#define RT_MAX_SPP 1048576
#define RT_MAX_DEPTH 1024
#define RT_MAX_THREADS 256
#define RT_NAME_SIZE 64

/* Limits that keep the arithmetic finite (docs/scene-format.md, "Numbers
 * and their limits"): coordinates and lengths up to 1e30, so that squares,
 * sums of squares and products of three coordinates stay far inside a
 * double and the BVH's float boxes stay finite; sphere radii of at least
 * 1e-30, so that R² and a light's (R/d)² ≥ 1e-122 stay normal and its
 * solid-angle pdf squared (MIS) stays finite; emission, radiance and
 * background up to 1e20 (a point light's P/(4πd²) is capped there), so
 * that a sample (at most 2 · 65536 lights, each at most 4 · 1e20) times
 * RT_MAX_SPP samples stays below FLT_MAX in the float display sums and in
 * every 32-bit float output; light power up to 1e30 W. */
#define RT_MAX_COORDINATE 1e30
#define RT_MIN_RADIUS 1e-30
#define RT_MAX_RADIANCE 1e20
#define RT_MAX_POWER 1e30

/* ---------------------------------------------------------------- scene */

typedef enum rt_material_type {
    RT_MATERIAL_DIFFUSE,    /* Lambertian, BRDF albedo/π */
    RT_MATERIAL_MIRROR,     /* perfect specular reflection scaled by albedo */
    RT_MATERIAL_DIELECTRIC, /* glass: smooth (roughness 0: Fresnel-weighted reflection/refraction)
                               or rough (GGX, Walter et al. 2007) */
    RT_MATERIAL_CONDUCTOR,  /* metal: GGX with complex Fresnel (eta, k); roughness 0 is a mirror
                               with that Fresnel */
    RT_MATERIAL_PLASTIC,    /* a dielectric coat (ior, roughness) over Lambert (albedo) */
    RT_MATERIAL_GLTF,       /* glTF 2.0 metallic–roughness (the specification's appendix B) */
    RT_MATERIAL_PHONG,      /* the course's normalised Blinn–Phong (lecture 6) */
    RT_MATERIAL_INTERFACE   /* no surface at all (index-matched): rays pass straight through and
                               only the medium changes (a sphere's or mesh's inside medium) */
} rt_material_type;

typedef enum rt_fresnel {
    RT_FRESNEL_SCHLICK, /* Schlick's approximation (the course, smallpt) */
    RT_FRESNEL_EXACT    /* unpolarised dielectric Fresnel equations */
} rt_fresnel;

/* glTF's alphaMode: MASK cuts the surface out where alpha < alpha_cutoff
 * (camera, bounce and shadow rays alike); BLEND is rendered as OPAQUE, with
 * a warning at load. */
typedef enum rt_alpha_mode {
    RT_ALPHA_OPAQUE,
    RT_ALPHA_MASK
} rt_alpha_mode;

typedef struct rt_material {
    char name[RT_NAME_SIZE];
    rt_material_type type;
    rt_vec3 albedo;   /* diffuse reflectance, mirror reflectance, glass or metal tint,
                         plastic's diffuse, glTF base colour, Phong's diffuse; in [0,1] */
    double ior;       /* dielectric, plastic's coat, glTF (KHR_materials_ior, default 1.5) */
    rt_fresnel fresnel;
    rt_vec3 emission; /* emitted radiance, both sides of the surface (glTF: emissive ×
                         KHR_materials_emissive_strength) */
    int texture;      /* 1 + index into rt_scene.textures (albedo × texture); 0 = none */

    /* Microfacet lobes (dielectric, conductor, plastic, glTF): GGX roughness in
     * [0,1] along the shading frame's tangent and bitangent, α = roughness²;
     * both 0 is the smooth (delta) limit. */
    double roughness_u, roughness_v;
    rt_vec3 eta, k;           /* conductor: complex index of refraction per RGB channel */
    bool energy_compensation; /* microfacet lobes: add the multiple-scattering energy
                                 (Kulla and Conty 2017); false leaves the single-scattering lobe */
    /* Blinn–Phong: specular reflectance and exponent. */
    rt_vec3 specular;
    double exponent;
    /* glTF metallic–roughness and its KHR extensions. */
    double metallic;
    double transmission;                   /* KHR_materials_transmission, [0,1] */
    double clearcoat, clearcoat_roughness; /* KHR_materials_clearcoat, [0,1] */
    double alpha;                          /* baseColorFactor's alpha, [0,1] */
    rt_alpha_mode alpha_mode;
    double alpha_cutoff;                   /* MASK: cut where alpha < this (glTF default 0.5) */
    /* 1 + index into rt_scene.textures; 0 = none. metallic_roughness: B is
     * metallic, G roughness (linear); normal: tangent space, scaled by
     * normal_scale; emission: multiplies `emission` (sRGB). */
    int metallic_roughness_texture, normal_texture, emission_texture;
    double normal_scale;
} rt_material;

/* Motion blur (README "Motion blur"): every object may move in a straight
 * line while the shutter is open. At time t (rt_camera's shutter) it is
 * translated by velocity · t; velocity 0 is a still object, which costs
 * nothing (docs/geometry.md, "Moving primitives"). An emitter may not move
 * while the shutter is open (rt_scene_validate refuses it). */

/* Participating media (README "Media"): `medium` on a closed surface (a
 * sphere, a closed mesh) is 1 + the index into rt_scene.media of the
 * medium filling its inside, 0 = none (the medium outside, the scene's
 * global one, continues through it). */

typedef struct rt_sphere {
    rt_vec3 center;
    double radius;
    int material; /* index into rt_scene.materials */
    int medium;   /* 1 + index into rt_scene.media of the inside; 0 = none */
    rt_vec3 velocity; /* scene units per unit of shutter time */
} rt_sphere;

/* An infinite plane through `point`; `normal` (need not be unit) is its front.
 * Texture coordinates run along a tangent frame of the normal, one texture
 * tile per `uv_scale` scene units. */
typedef struct rt_plane {
    rt_vec3 point;
    rt_vec3 normal;
    double uv_scale;
    int material;
    rt_vec3 velocity;
} rt_plane;

/* Texture coordinates (u, v); v = 0 is the bottom row of an image. */
typedef struct rt_uv {
    double u, v;
} rt_uv;

/* One triangle; counter-clockwise vertices seen from the front. */
typedef struct rt_triangle {
    rt_vec3 vertex[3];
    rt_uv uv[3];
    int material;
    rt_vec3 velocity;
} rt_triangle;

/* A triangle mesh: vertex p is at origin + p in scene space (the loader
 * stores the transform's translation in `origin` and the rest, applied, in
 * the floats, so a mesh far from the scene's origin keeps its float
 * precision). normals and uvs are NULL or one per vertex. The scene owns
 * the arrays. */
typedef struct rt_mesh {
    float *positions;  /* 3 per vertex, relative to origin */
    float *normals;    /* 3 per vertex, unit, or NULL (flat shading) */
    float *tangents;   /* 4 per vertex (xyz, w = handedness ±1) or NULL: glTF's TANGENT,
                          bitangent = w · normal × tangent; NULL ones of a normal-mapped mesh
                          are computed when the render is prepared (mesh_tangents.c) */
    float *uvs;        /* 2 per vertex, or NULL */
    uint32_t *indices; /* 3 per triangle */
    int vertex_count;
    int triangle_count;
    int material;
    rt_vec3 origin;    /* scene position of the positions' (0, 0, 0); zero: they are scene space */
    int medium;        /* closed meshes: 1 + index into rt_scene.media of the inside; 0 = none */
    rt_vec3 velocity;
} rt_mesh;

typedef enum rt_wrap {
    RT_WRAP_REPEAT, /* tile the plane */
    RT_WRAP_CLAMP,  /* repeat the edge texels */
    RT_WRAP_MIRROR  /* tile, flipping every other copy */
} rt_wrap;

/* An image texture: 8-bit RGB texels as the file holds them (row 0 at the
 * top) and the table that turns a byte into its linear value; the alpha of
 * an image that has one in a plane of its own, so RGB textures keep their
 * three bytes a texel. */
typedef struct rt_texture {
    char name[RT_NAME_SIZE]; /* file name, for messages */
    unsigned char *texels;   /* 3 per texel */
    unsigned char *alpha;    /* 1 per texel (linear, /255), or NULL: opaque */
    float decode[256];       /* byte → linear, by the texture's encoding */
    int width, height;
    rt_wrap wrap;
    /* The decoded file (stat identity) and its colour encoding, so that
     * every material naming the file shares one decode; `borrowed` texels
     * belong to an earlier texture of the scene (same file, other wrap). */
    uint64_t device, inode;
    int encoding;
    bool borrowed;
} rt_texture;

#define RT_MAX_TRIANGLES (64 * 1024 * 1024)
#define RT_MAX_TEXTURES 4096
#define RT_MAX_TEXTURE_SIDE 16384
/* The decoded texels of all a scene's textures together (3 bytes a texel,
 * 4 with an alpha plane):
 * 4 GiB, five textures of 16384² (805 MB each). */
#define RT_TEXTURE_BUDGET_BYTES (4ULL * 1024 * 1024 * 1024)

/* Punctual lights (glTF KHR_lights_punctual's three kinds; the name is the
 * course's). */
typedef enum rt_light_type {
    RT_LIGHT_POINT,      /* radiates power/(4π) W/sr in every direction */
    RT_LIGHT_SPOT,       /* a point light limited to a cone, with glTF's smooth falloff */
    RT_LIGHT_DIRECTIONAL /* a distant light (a sun): a delta direction, or a disc of
                            angular_diameter sampled by its cone */
} rt_light_type;

typedef struct rt_point_light {
    rt_vec3 position;
    rt_vec3 power; /* point, spot: watts per channel (spot: the point light's on-axis
                      intensity power/(4π)); directional: irradiance W/m² on a surface
                      facing it */
    rt_light_type type;
    rt_vec3 direction;               /* spot, directional: where the light travels, unit */
    double inner_angle, outer_angle; /* spot: cone half-angles, degrees, 0 ≤ inner < outer ≤ 90 */
    double angular_diameter;         /* directional: degrees, 0 = delta */
} rt_point_light;

/* Image-based lighting: an equirectangular HDR image seen in every
 * direction rays escape to (docs/scene-format.md, "Environment"). texels is
 * NULL when there is none: then escaping rays see rt_scene.background. */
typedef struct rt_environment {
    char name[RT_NAME_SIZE]; /* file name, for messages */
    float *texels;           /* width×height×3 linear RGB, row 0 at the top (+y, "up") */
    int width, height;
    double intensity;        /* scales every texel */
    double rotation;         /* degrees about +y */
} rt_environment;

/* How next-event estimation picks one of the area lights (emissive spheres
 * and triangles) at a shading point. */
typedef enum rt_light_selection {
    RT_LIGHT_SELECT_POWER,   /* by emitted power, through an alias table */
    RT_LIGHT_SELECT_UNIFORM, /* each with the same probability */
    RT_LIGHT_SELECT_TREE     /* a light BVH: by estimated contribution at the point
                                (Conty Estevez and Kulla 2018) */
} rt_light_selection;

/* Where primary rays start, `near` from the lens: on a plane across the
 * view axis, or on a sphere around the lens (what smallpt compiled by GCC
 * does: Ray(cam.o + d·140, d.norm()) normalises d in place first). */
typedef enum rt_near_shape {
    RT_NEAR_PLANE, /* `near` along the view axis */
    RT_NEAR_SPHERE /* `near` along each ray */
} rt_near_shape;

typedef struct rt_camera {
    rt_vec3 position;
    rt_vec3 look_at;
    rt_vec3 up;
    double fov;            /* vertical field of view, degrees, in (0, 180) */
    double aperture;       /* thin-lens radius; 0 is a pinhole */
    double focus_distance; /* along the view axis; 0 means |look_at − position| */
    double near;           /* primary rays start this far ahead (near_shape says how) */
    rt_near_shape near_shape;
    /* Motion blur: the shutter is open over [shutter_open, shutter_close]
     * (shutter_close ≥ shutter_open; equal: an instant, today's still
     * image), each camera sample at a time drawn uniformly in it; the
     * camera (position and look_at together) moves at `velocity`. */
    double shutter_open, shutter_close;
    rt_vec3 velocity;
} rt_camera;

typedef enum rt_integrator_type {
    RT_INTEGRATOR_DIRECT, /* point lights (+ shadows), mirrors and glass followed */
    RT_INTEGRATOR_PATH    /* full global illumination */
} rt_integrator_type;

typedef enum rt_sampler_type {
    RT_SAMPLER_SOBOL,      /* Owen-scrambled Sobol (Burley 2020) */
    RT_SAMPLER_INDEPENDENT /* hashed independent uniforms, the baseline */
} rt_sampler_type;

typedef enum rt_filter_type {
    RT_FILTER_BOX,    /* uniform over the pixel */
    RT_FILTER_TENT,   /* triangle of radius 1 pixel */
    RT_FILTER_GAUSSIAN, /* truncated Gaussian, σ = 0.5 pixel, radius 1.5 */
    RT_FILTER_SMALLPT /* smallpt's 2×2 sub-pixel tents */
} rt_filter_type;

/* How shadow rays estimate the transmittance of heterogeneous media. */
typedef enum rt_transmittance {
    RT_TRANSMITTANCE_RATIO, /* ratio tracking (Novák et al. 2014): a product of null-collision
                               probabilities, never 0 by chance */
    RT_TRANSMITTANCE_DELTA  /* delta tracking: 1 or 0, the baseline */
} rt_transmittance;

typedef struct rt_integrator {
    rt_integrator_type type;
    bool shadows;         /* direct: trace shadow rays toward point lights */
    int max_depth;        /* path: most scattering events (1 = direct light); direct: specular chain */
    int rr_depth;         /* path: Russian roulette starts after this many bounces */
    bool light_sampling;  /* path: next-event estimation + MIS (false = BSDF only) */
    rt_light_selection light_selection; /* path: how NEE picks an area light */
    bool caustics;        /* path, with light_sampling: connect eye paths to light paths that
                             leave an area light through mirror or glass spheres */
    double caustic_paths; /* share of samples that trace such a light path, in (0, 1];
                             0.25 unless the scene says (README "Caustics") */
    rt_sampler_type sampler;
    rt_filter_type filter;
    bool jitter;          /* direct: antialiasing jitter (forces several samples) */
    int spp;              /* samples per pixel asked for */
    double target_error;  /* adaptive sampling: stop a pixel below this relative error; 0 = off */
    int min_spp;          /* adaptive: never stop a pixel before this many samples */
    uint32_t seed;
    /* Media (path integrator): equiangular sampling toward point and small
     * lights combined by MIS with distance sampling (Kulla and Fajardo
     * 2012); false samples distances alone. */
    bool equiangular;
    rt_transmittance transmittance;
} rt_integrator;

/* A participating medium (README "Media"): absorption σa and scattering σs
 * per scene unit, per RGB channel, and a Henyey–Greenstein phase function.
 * Heterogeneous media scale both by a density in [0, ∞) defined inside an
 * axis-aligned box (0 outside it). */
typedef enum rt_medium_type {
    RT_MEDIUM_HOMOGENEOUS,
    RT_MEDIUM_GRID,      /* density from a voxel grid (docs/scene-format.md, "Density grids") */
    RT_MEDIUM_PROCEDURAL /* density from a built-in function (rt_procedural_density) */
} rt_medium_type;

typedef enum rt_procedural_density {
    RT_DENSITY_SMOKE,    /* a plume of fractal noise, denser near its axis */
    RT_DENSITY_GRADIENT  /* linear in y across the box: a known integral, for tests */
} rt_procedural_density;

#define RT_MAX_MEDIA 4096
#define RT_MAX_GRID_VOXELS (256u * 1024u * 1024u)
#define RT_MAX_NOISE_OCTAVES 12

typedef struct rt_medium {
    char name[RT_NAME_SIZE];
    rt_medium_type type;
    rt_vec3 sigma_a, sigma_s; /* ≥ 0, per scene unit (heterogeneous: at density 1) */
    double g;                 /* Henyey–Greenstein asymmetry, in (−1, 1); 0 isotropic */
    /* Heterogeneous only. */
    rt_vec3 bounds_min, bounds_max; /* where the density is defined */
    double density_scale;           /* multiplies the density (1 by default) */
    int grid_x, grid_y, grid_z;     /* GRID: voxel counts */
    float *density;                 /* GRID: grid_x·grid_y·grid_z values ≥ 0, x fastest, owned */
    rt_procedural_density procedural; /* PROCEDURAL */
    int octaves;   /* PROCEDURAL smoke: noise octaves, 1..RT_MAX_NOISE_OCTAVES; 0 = 5 */
    uint32_t seed; /* PROCEDURAL smoke: which noise (any value) */
} rt_medium;

typedef struct rt_scene {
    char description[256];
    /* What the load read but does not render as the file says (an
     * unsupported glTF feature or extension, ...): one line per warning,
     * "file: what", each ending in '\n', for the front ends to print; ""
     * when none. */
    char warnings[2048];
    int width, height;
    rt_camera camera;
    rt_integrator integrator;
    rt_vec3 background; /* radiance of rays that escape (when there is no environment) */
    rt_environment environment;

    rt_material *materials;
    int material_count;
    rt_sphere *spheres;
    int sphere_count;
    rt_point_light *point_lights;
    int point_light_count;
    rt_plane *planes;
    int plane_count;
    rt_triangle *triangles;
    int triangle_count;
    rt_mesh *meshes;
    int mesh_count;
    rt_texture *textures;
    int texture_count;
    size_t texture_bytes; /* decoded texels, within RT_TEXTURE_BUDGET_BYTES */
    rt_medium *media;
    int medium_count;
    int medium; /* 1 + index into media of the medium filling the scene (fog); 0 = vacuum */

    /* Every file the load read (scene, meshes and the files beside them,
     * textures), by stat device and inode: rt_scene_uses_file. */
    struct rt_input_file {
        uint64_t device, inode;
    } *inputs;
    int input_count;
} rt_scene;

/* Fills *scene with defaults (the lecture's camera, 512×512, direct
 * integrator, no objects). Never fails. */
void rt_scene_init(rt_scene *scene);

/* Loads a JSON scene file. On error returns non-RT_OK, leaves *scene empty
 * (safe to rt_scene_free) and writes "file: json.path: problem" to err. */
rt_status rt_scene_load_file(rt_scene *scene, const char *path, rt_error *err);

/* Same, from a buffer; `name` is used in error messages in place of a path. */
rt_status rt_scene_load_string(rt_scene *scene, const char *json, size_t length,
                               const char *name, rt_error *err);

/* Checks the whole scene (after edits by a front end); same error style. */
rt_status rt_scene_validate(const rt_scene *scene, const char *name, rt_error *err);

/* Appends to the scene's growable arrays; return the new index or −1 when out
 * of memory or past the limits. */
int rt_scene_add_material(rt_scene *scene, const rt_material *material);
int rt_scene_add_sphere(rt_scene *scene, const rt_sphere *sphere);
int rt_scene_add_point_light(rt_scene *scene, const rt_point_light *light);
/* The scene takes ownership of the medium's density grid, also on failure. */
int rt_scene_add_medium(rt_scene *scene, const rt_medium *medium);

/* A glTF KHR_lights_punctual light, as the file gives it (photometric), placed
 * by its node: glTF's defaults are color 1, intensity 1, range 0 (absent),
 * inner_cone_angle 0, outer_cone_angle π/4. */
typedef struct rt_gltf_light {
    rt_light_type type;
    rt_vec3 color;           /* linear RGB, each in [0, 1] by glTF (any ≥ 0 is taken) */
    double intensity;        /* point, spot: candela (lm/sr); directional: lux (lm/m²) */
    double range;            /* glTF's cut-off distance; 0 = absent. rt ignores it */
    double inner_cone_angle; /* spot: radians, 0 ≤ inner < outer */
    double outer_cone_angle; /* spot: radians, in (0, π/2] */
    rt_vec3 position;        /* the node's world-space origin (point, spot) */
    rt_vec3 direction;       /* the node's world-space −z (spot, directional), any length > 0 */
} rt_gltf_light;

/* The rt light of a glTF punctual light (docs/scene-format.md, "Lights from
 * glTF"): rt is radiometric, and KHR_lights_punctual gives no spectrum, so a
 * lumen is taken as 1/683 W (555 nm) in every channel: point and spot power
 * = 4π · color · intensity / 683 W, directional irradiance = color ·
 * intensity / 683 W/m², cone angles in degrees, a delta sun (glTF's has no
 * size). range has no physical meaning (rt's lights fall off as 1/d² to any
 * distance): it is ignored, and *range_ignored (may be NULL) says that the
 * caller should warn. Fails with RT_ERR_INVALID and a one-line message (no
 * file name: the caller prefixes one) for values outside glTF's ranges or
 * rt's (rt_scene_validate's light checks). */
rt_status rt_light_from_gltf(const rt_gltf_light *gltf, rt_point_light *out, bool *range_ignored,
                             rt_error *err);

int rt_scene_add_plane(rt_scene *scene, const rt_plane *plane);
int rt_scene_add_triangle(rt_scene *scene, const rt_triangle *triangle);
/* The scene takes ownership of the mesh's and texture's arrays, also on
 * failure (they are freed then). */
int rt_scene_add_mesh(rt_scene *scene, const rt_mesh *mesh);
int rt_scene_add_texture(rt_scene *scene, const rt_texture *texture);

/* True when `path` names (by stat device and inode, so through any link
 * or spelling) the scene file or a mesh, a file beside one, or a texture
 * that the load read; false when it names none or cannot be stat'ed. */
bool rt_scene_uses_file(const rt_scene *scene, const char *path);

/* Total triangles: single ones plus those of every mesh. */
size_t rt_scene_triangle_total(const rt_scene *scene);

/* Loads a mesh file (OBJ with its MTL, PLY, glTF 2.0 .gltf/.glb, through
 * assimp) into the scene: one rt_mesh per material of the file, each point
 * p placed at translate + rotate(scale · p) (rotate: degrees about x, then
 * y, then z). OBJ/MTL diffuse colours and textures become new materials
 * unless `material` ≥ 0 overrides them. Errors name the mesh file and,
 * where known, its line. */
typedef enum rt_mesh_normals {
    RT_NORMALS_FILE,   /* the file's vertex normals if it has them, else flat */
    RT_NORMALS_SMOOTH, /* the file's, or area-weighted vertex normals computed when absent */
    RT_NORMALS_FLAT    /* ignore vertex normals: facets */
} rt_mesh_normals;
typedef struct rt_mesh_options {
    rt_vec3 scale, rotate_degrees, translate;
    int material; /* −1: the file's materials */
    rt_mesh_normals normals;
} rt_mesh_options;
rt_status rt_scene_load_mesh(rt_scene *scene, const char *path, const rt_mesh_options *options,
                             rt_error *err);

/* Loads a whole glTF 2.0 scene (.gltf or .glb, through assimp) as an rt
 * scene (README "Whole glTF scenes"): every mesh instance of the default
 * scene's node hierarchy with its glTF material and textures, the
 * KHR_lights_punctual lights, and a camera. The image is `width` pixels
 * wide (0: 512) and as high as the camera's aspectRatio makes it (square
 * without one). No camera: a three-quarter view of the bounding sphere
 * (from +z turned 30° to +x, 25° up, 40° field of view); no
 * light and no emission: a white background (radiance 1), with a warning.
 * The path integrator, 64 samples per pixel. Unsupported features go to
 * scene->warnings. */
typedef struct rt_gltf_options {
    const char *camera; /* a camera's or its node's name; NULL: the file's first perspective one */
    int width;          /* 0: 512 */
} rt_gltf_options;
rt_status rt_scene_load_gltf(rt_scene *scene, const char *path, const rt_gltf_options *options,
                             rt_error *err);

/* Index of the material called `name`, or −1. */
int rt_scene_find_material(const rt_scene *scene, const char *name);

void rt_scene_free(rt_scene *scene);

/* Command-line overrides of a scene's settings, shared by the front ends. */
typedef struct rt_scene_overrides {
    int width, height, spp; /* 0: keep the scene's */
    long seed;              /* −1: keep */
    double time_budget;     /* > 0 with spp 0: spp becomes RT_MAX_SPP (the clock decides) */
    double target_error;    /* > 0: adaptive sampling at this error; otherwise keep */
    int sampler;            /* −1: keep, else an rt_sampler_type */
    int light_sampling;     /* −1: keep, 0 off, 1 on */
} rt_scene_overrides;

void rt_scene_apply_overrides(rt_scene *scene, const rt_scene_overrides *overrides);

/* The built-in default scene (scenes/lecture1.json compiled in). */
const char *rt_default_scene_json(void);

/* ---------------------------------------------------------------- rays */

typedef struct rt_ray {
    rt_vec3 origin;
    rt_vec3 direction; /* unit length */
    double time;       /* within the camera's shutter interval (motion blur) */
} rt_ray;

/* The primary ray through image position (x, y) in pixels: x to the right
 * from the left edge, y down from the top edge, so pixel (i, j) of row j
 * (row 0 = top) has its centre at (i + 0.5, j + 0.5). (lu, lv) in [0,1)² is
 * the lens sample, used only when the aperture is non-zero. */
rt_ray rt_camera_ray(const rt_camera *camera, int width, int height, double x, double y,
                     double lu, double lv);

/* ---------------------------------------------------------------- renderer */

typedef struct rt_renderer rt_renderer;

typedef struct rt_render_stats {
    uint64_t samples_total; /* camera samples traced into the image, all pixels */
    uint64_t deciding_samples; /* adaptive: samples traced only to decide when to stop */
    uint64_t rays_total;    /* every ray traced: camera, shadow, bounce */
    int spp_min, spp_max;   /* per-pixel sample counts so far */
    double seconds;         /* wall time spent in rt_renderer_render */
    double active_fraction; /* pixels still sampling (adaptive), 0..1 */
    uint64_t nonfinite_samples; /* NaN/Inf samples, counted and dropped (should be 0) */
} rt_render_stats;

/* What the renderer decided the scene needs (rt_renderer_plan). */
typedef struct rt_render_plan {
    bool deterministic;   /* every sample gives the same value: 1 spp is exact */
    int samples_per_pixel;/* what a full render will take (1 if deterministic) */
    bool trace_shadows;
    bool light_sampling;  /* NEE toward point or area lights */
    bool mis;             /* multiple importance sampling (area lights only) */
    int caustic_pairs;    /* (area light, mirror or glass sphere) pairs light paths start from */
    bool caustic_splats;  /* light paths seen by the camera add to the pixels they land on */
    int max_depth;
    int area_light_count;
    int threads;
} rt_render_plan;

/* Prepares a renderer for `scene`, which must stay alive and unchanged while
 * the renderer renders; after editing the scene call rt_renderer_reset.
 * threads = 0 uses every core. */
rt_status rt_renderer_create(const rt_scene *scene, int threads, rt_renderer **out,
                             rt_error *err);
void rt_renderer_free(rt_renderer *renderer);

/* Re-reads the scene (camera, lights, materials may have changed) and clears
 * the accumulation. Must not run concurrently with rt_renderer_render. */
rt_status rt_renderer_reset(rt_renderer *renderer, rt_error *err);

/* Like rt_renderer_reset, for edits that leave every object where it is
 * (camera, point lights, materials, integrator settings): the acceleration
 * structure is kept, so it costs microseconds even for a big mesh. */
rt_status rt_renderer_reset_view(rt_renderer *renderer, rt_error *err);

/* Like rt_renderer_reset_view, for edits that also move or resize spheres
 * (a sphere light dragged in the viewer): only the spheres' acceleration
 * structure is rebuilt, the triangles' and meshes' is kept. */
rt_status rt_renderer_reset_spheres(rt_renderer *renderer, rt_error *err);

/* Clears the accumulation only; the scene must be unchanged. */
void rt_renderer_clear(rt_renderer *renderer);

/* Changes the thread count for later renders (0 = every core). */
void rt_renderer_set_threads(rt_renderer *renderer, int threads);

void rt_renderer_plan_get(const rt_renderer *renderer, rt_render_plan *plan);

/* Adds `count` samples to every pixel that still needs them: samples
 * [n, n+count) where n is what the pixel has. Blocking; the work is split in
 * tiles over the threads. The result depends only on the scene, the seed and
 * the sample indices: never on thread count or pass sizes. Returns
 * RT_ERR_CANCELLED if rt_renderer_cancel was called meanwhile (finished tiles
 * keep their samples). */
rt_status rt_renderer_render(rt_renderer *renderer, int count);

/* Same, for a reduced-resolution preview: one sample per block of
 * `block`×`block` pixels, written to the display buffer only (the
 * accumulation is untouched). Used by interactive front ends. */
rt_status rt_renderer_render_preview(rt_renderer *renderer, int block);

/* True when every pixel has reached the plan's sample count or its target
 * error. */
bool rt_renderer_done(const rt_renderer *renderer);

/* Thread-safe: asks a running rt_renderer_render to stop soon. Cleared by the
 * next rt_renderer_render or rt_renderer_reset. */
void rt_renderer_cancel(rt_renderer *renderer);

void rt_renderer_stats_get(const rt_renderer *renderer, rt_render_stats *stats);

/* Thread-safe, also during a render: copies the display buffer, width×height
 * RGBA floats with row 0 at the top, where RGB is the sum of the pixel's
 * samples and A their count (A = 0: nothing yet; under adaptive sampling
 * RGB is the pixel's value × A, A its samples per half). Divide to get
 * radiance. */
void rt_renderer_copy_display(rt_renderer *renderer, float *rgba);

/* Mean linear radiance, width×height×3 floats, row 0 at the top. */
void rt_renderer_copy_radiance(const rt_renderer *renderer, float *rgb);

/* The image size the renderer renders (the scene's width and height). */
void rt_renderer_size(const rt_renderer *renderer, int *width, int *height);

/* Makes the next samples of every pixel start at sample index `first`
 * instead of 0, so that processes can render disjoint sample ranges of one
 * image (process k: indices [k·n, (k+1)·n)) and sum their accumulations.
 * Call on a fresh or reset renderer; adaptive sampling should be off. */
void rt_renderer_set_sample_base(rt_renderer *renderer, uint32_t first);

/* Per-pixel double-precision sums and counts (for reducing renders made in
 * several processes): sums is width×height×3, counts width×height; sums /
 * counts is the pixel's value (adaptive sampling: the value × count). */
const double *rt_renderer_sums(const rt_renderer *renderer);
const uint32_t *rt_renderer_counts(const rt_renderer *renderer);

/* ---------------------------------------------------------------- features */

/* Feature buffers (AOVs, README "Feature buffers"), each a per-pixel mean
 * over the same samples as the colour, bit-identical for any thread count
 * and process split: the albedo at the first non-specular vertex (followed
 * through mirrors and glass), its shading normal (world space, unit before
 * averaging), the depth of the first hit (its distance from the camera's
 * position, through a mirror the mirror's; 0 for escaped rays), and the
 * colour of the even and of the odd sample indices (under adaptive
 * sampling: the film's two sample streams), two independent halves from
 * which the error is estimated without bias. */
typedef enum rt_aov {
    RT_AOV_ALBEDO,
    RT_AOV_NORMAL,
    RT_AOV_DEPTH,
    RT_AOV_HALF_EVEN,
    RT_AOV_HALF_ODD,
    RT_AOV_COUNT
} rt_aov;
#define RT_AOV_BIT(aov) (1u << (aov))

int rt_aov_channels(rt_aov aov);     /* 3, or 1 for depth */
const char *rt_aov_name(rt_aov aov); /* "albedo", "normal", "depth", "even", "odd" */

/* Asks for the feature buffers in `mask` (RT_AOV_BIT bits) from now on, and
 * clears the accumulation; 0 turns them off (a render without them does no
 * feature work). RT_ERR_NOMEM leaves them off. Not during a render. */
rt_status rt_renderer_set_aovs(rt_renderer *renderer, unsigned mask, rt_error *err);
unsigned rt_renderer_aovs(const rt_renderer *renderer);

/* Per-pixel means of a requested buffer, width×height×rt_aov_channels
 * floats, row 0 at the top; false if it was not requested. Not during a
 * render. */
bool rt_renderer_copy_aov(const rt_renderer *renderer, rt_aov aov, float *out);

/* Per-pixel double sums of a requested buffer (channels per pixel as
 * above) and the sample counts they divide by (one per pixel), for
 * reducing renders made in several processes; NULL if not requested. */
const double *rt_renderer_aov_sums(const rt_renderer *renderer, rt_aov aov);
const uint32_t *rt_renderer_aov_counts(const rt_renderer *renderer, rt_aov aov);

/* ---------------------------------------------------------------- denoising */

/* What the denoiser reads (README "Denoising"): the image and its two
 * halves (means of the even and odd samples), the albedo, normal and depth
 * buffers, width×height pixels each, row 0 at the top. */
typedef struct rt_denoise_input {
    int width, height;
    const float *color;   /* RGB */
    const float *half[2]; /* RGB, even and odd samples */
    const float *albedo;  /* RGB */
    const float *normal;  /* xyz */
    const float *depth;   /* 1 per pixel */
} rt_denoise_input;

typedef struct rt_denoise_options {
    int threads;                     /* 0: every core; the result does not depend on it */
    rt_write_cancelled_fn cancelled; /* asked now and then: true stops (RT_ERR_CANCELLED); may be NULL */
    void *context;
    float *error;                    /* may be NULL: the estimated squared error of each
                                        denoised pixel's channels (width×height×3, RGB), at
                                        most about the raw image's; noisy, so a value may be
                                        negative: average it over a region or the image
                                        (rt_denoised_relmse) */
    float *standin;                  /* may be NULL: also the image with what the filter
                                        moved or cut returned within RT_DENOISE_STANDIN_RADIUS
                                        pixels (out gets it back over the whole image, the
                                        better image): the stand-in for the true image that
                                        rt_renderer_estimate_relmse is given by `rt render`
                                        (width×height×3; may not overlap out) */
} rt_denoise_options;

/* The box radius of options->standin (README "Error estimate"). */
#define RT_DENOISE_STANDIN_RADIUS 16

/* Feature-guided regression (NFOR, Bitterli et al. 2016) of the input into
 * out (width×height×3 floats, may not alias the input). Deterministic: the
 * result does not depend on options->threads. RT_ERR_INVALID for a NULL
 * buffer, a size beyond RT_MAX_IMAGE_*, an output overlapping an input or
 * a non-finite value in any buffer (the message names buffer and pixel);
 * RT_ERR_NOMEM, RT_ERR_CANCELLED (options->cancelled, asked by the worker
 * threads, possibly several at once). out is undefined after a failure. */
rt_status rt_denoise(const rt_denoise_input *input, const rt_denoise_options *options,
                     float *out, rt_error *err);

/* The renderer's own buffers denoised (it must have RT_AOV_BIT of every
 * buffer rt_denoise reads: rt_renderer_set_aovs(r, RT_DENOISE_AOVS)).
 * Not during a render. */
#define RT_DENOISE_AOVS                                                                  \
    (RT_AOV_BIT(RT_AOV_ALBEDO) | RT_AOV_BIT(RT_AOV_NORMAL) | RT_AOV_BIT(RT_AOV_DEPTH) | \
     RT_AOV_BIT(RT_AOV_HALF_EVEN) | RT_AOV_BIT(RT_AOV_HALF_ODD))
rt_status rt_renderer_denoise(const rt_renderer *renderer, const rt_denoise_options *options,
                              float *out, rt_error *err);

/* The denoised image's relMSE estimated from rt_denoise's per-pixel error
 * (options->error, RGB) and the denoised image rgb (width×height×3): per
 * pixel and channel, the error over m² + 1e-2 with m the channel's mean
 * over the pixel's 8 neighbours,
 * averaged over the image (README "Error estimate"), or where that mean
 * is not above 0 its standard error √(Σ term²)/pixels; −1 for a NULL
 * buffer or an empty size. */
double rt_denoised_relmse(const float *rgb, const float *error, int width, int height);

/* ---------------------------------------------------------------- error estimate */

/* The relative mean squared error of an image estimated from its two
 * independent halves a and b (README "Error estimate"): per pixel, the
 * variance of the mean (a+b)/2 is estimated by (a−b)²/4, divided by the
 * squared value plus 1e-2 as in the benchmarks' relMSE, the value's
 * stand-in being its 8 neighbours' mean or, given `denoised` (the same
 * render denoised, rt_renderer_denoise, at this or an earlier sample count;
 * may be NULL), the pixel's denoised value plus what the denoiser took from
 * its 24 neighbours within 2 pixels (where positive), or the neighbours'
 * mean where the denoiser cut the pixel's own rare bright paths and the
 * neighbours saw them (src/core/film/error_estimate.c says when and why);
 * the image's is the mean over pixels and channels. per_pixel (may be
 * NULL) gets each pixel's. A noise-free image (a = b) gives exactly 0;
 * −1 for a NULL half, an empty size or no memory for five rows' terms. */
double rt_estimate_relmse(const float *half_a, const float *half_b, const float *denoised,
                          int width, int height, float *per_pixel);

/* The renderer's estimated relMSE from its halves (RT_AOV_HALF_EVEN and
 * _ODD requested), or −1 without them (or a sample in each, or memory for
 * five rows' terms); `denoised` as above (may be NULL).
 * Not during a render. */
double rt_renderer_estimate_relmse(const rt_renderer *renderer, const float *denoised);

/* ---------------------------------------------------------------- images */

/* The display transfer: exposure scale, clamp to [0,1], sRGB encode, round
 * to 8 bits. The viewer's fragment shader implements the same curve. */
uint8_t rt_tonemap_srgb8(float linear, float exposure);
float rt_srgb_encode(float linear); /* [0,1] → [0,1] */

typedef enum rt_image_format {
    RT_IMAGE_PNG, /* 8-bit sRGB, clamped */
    RT_IMAGE_HDR, /* Radiance RGBE */
    RT_IMAGE_PFM, /* little-endian float RGB, rows bottom to top */
    RT_IMAGE_EXR  /* OpenEXR: 32-bit float RGB, ZIP (lossless), one scanline part */
} rt_image_format;

/* Format from the file name's extension; false if unknown. */
bool rt_image_format_from_path(const char *path, rt_image_format *format);

/* Writes width×height×3 linear floats (row 0 at the top) to `path`, through a
 * temporary file renamed at the end, so `path` is either the old file or the
 * whole new one. exposure applies to PNG only. */
rt_status rt_image_write(const char *path, rt_image_format format, const float *rgb,
                         int width, int height, float exposure, rt_error *err);

/* Same, but never replaces an existing file: fails with RT_ERR_IO if `path`
 * exists (used for screenshots). */
rt_status rt_image_write_new(const char *path, rt_image_format format, const float *rgb,
                             int width, int height, float exposure, rt_error *err);


/* rt_image_write that stops once cancelled(context) says true: then it
 * returns RT_ERR_CANCELLED, the temporary removed, `path` untouched. */
rt_status rt_image_write_cancellable(const char *path, rt_image_format format, const float *rgb,
                                     int width, int height, float exposure,
                                     rt_write_cancelled_fn cancelled, void *context,
                                     rt_error *err);

/* One named float channel of a multi-channel image: pixel i of it is
 * data[i × stride] (row 0 at the top), e.g. the G of interleaved RGB is
 * {"G", rgb + 1, 3}. Feature buffers use OpenEXR's layer names
 * ("albedo.R", "normal.X", "depth.Z"; README "Feature buffers"). */
typedef struct rt_image_channel {
    const char *name;
    const float *data;
    int stride;
} rt_image_channel;

/* Writes the channels as one OpenEXR file (32-bit float, ZIP, one scanline
 * part) whatever `path`'s extension, atomically as rt_image_write does,
 * stopping once cancelled(context) (may be NULL) says true (RT_ERR_CANCELLED).
 * RT_ERR_INVALID for no channels, a missing or repeated name; RT_ERR_IO. */
rt_status rt_image_write_channels(const char *path, const rt_image_channel *channels, int count,
                                  int width, int height, rt_write_cancelled_fn cancelled,
                                  void *context, rt_error *err);

/* Whether an output can be created at `path` (a temporary is made there
 * and removed): RT_OK, or RT_ERR_IO with the cause. For front ends that
 * check before hours of rendering. */
rt_status rt_image_output_check(const char *path, rt_error *err);

/* The temporaries: "<name, shortened to fit NAME_MAX>.rt-tmp-<host>-<pid>-<random>",
 * mode 0666 & ~umask like any tool's output. One left by a writer that was
 * killed (SIGKILL) is removed by the next write into its directory from the
 * same host once that process is gone. */

/* ---------------------------------------------------------------- values */

/* Parsers of command-line values shared by the front ends; each accepts the
 * whole text or fails (returns false, *out untouched). */
bool rt_parse_long(const char *text, long lo, long hi, long *out); /* integer in [lo, hi] */
bool rt_parse_positive(const char *text, double *out);              /* finite and > 0 */
/* "10", "10s", "250ms", "2.5m", "2min", "1h" → seconds (> 0). */
bool rt_parse_duration(const char *text, double *seconds);

#ifdef __cplusplus
}
#endif

#endif
