/* test_mesh_load.c — mesh files through assimp: a cube round-trips in OBJ,
 * PLY (text and binary) and glTF; the transform is applied; and broken
 * files (missing, a bad OBJ line, an index out of range, a NaN vertex, an
 * empty mesh, a PLY header promising 10 million faces, PLY headers with a
 * mangled keyword or version, ASCII PLY bodies that do not match their
 * header) give one clear line
 * naming the file and the line, never a crash. */
#include <criterion/criterion.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "reference/scratch.h"
#include "core/internal/mesh.h"

static const float cube_v[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                   {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
static const unsigned cube_f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                       {2, 3, 7}, {2, 7, 6}, {1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}};

static char dir[64];

static void make_dir(void) { scratch_make(dir, sizeof dir, "rt-mesh"); }

static void remove_dir(void) { scratch_remove(dir); }

static const char *write_file(const char *name, const void *data, size_t size)
{
    static char path[4][128];
    static int which;
    char *p = path[which++ % 4];
    snprintf(p, 128, "%s/%s", dir, name);
    FILE *f = fopen(p, "wb");
    cr_assert(f);
    cr_assert_eq(fwrite(data, 1, size, f), size);
    fclose(f);
    return p;
}

static const char *write_text(const char *name, const char *text)
{
    return write_file(name, text, strlen(text));
}

static char *cube_obj(void)
{
    static char text[1024];
    size_t n = 0;
    for (int i = 0; i < 8; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "v %g %g %g\n", cube_v[i][0], cube_v[i][1], cube_v[i][2]);
    for (int i = 0; i < 12; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "f %u %u %u\n", cube_f[i][0] + 1, cube_f[i][1] + 1, cube_f[i][2] + 1);
    return text;
}

static rt_mesh_options plain(void)
{
    return (rt_mesh_options){{1, 1, 1}, {0, 0, 0}, {0, 0, 0}, 0, RT_NORMALS_FILE};
}

static void scene_with_material(rt_scene *scene)
{
    rt_scene_init(scene);
    rt_material grey = {.type = RT_MATERIAL_DIFFUSE, .albedo = {0.5, 0.5, 0.5}};
    rt_scene_add_material(scene, &grey);
}

/* 12 triangles whose vertices are the cube's corners (after `scale` and
 * `shift`), each corner used. */
static void expect_cube(const rt_scene *scene, double scale, rt_vec3 shift)
{
    cr_assert_eq(rt_scene_triangle_total(scene), 12);
    int used[8] = {0};
    for (int m = 0; m < scene->mesh_count; m++) {
        const rt_mesh *mesh = &scene->meshes[m];
        for (int i = 0; i < 3 * mesh->triangle_count; i++) {
            const float *f = &mesh->positions[3 * mesh->indices[i]];
            const double p[3] = {mesh->origin.x + f[0], mesh->origin.y + f[1], mesh->origin.z + f[2]};
            int corner = -1;
            for (int c = 0; c < 8; c++)
                if (fabs(p[0] - (cube_v[c][0] * scale + shift.x)) < 1e-6 &&
                    fabs(p[1] - (cube_v[c][1] * scale + shift.y)) < 1e-6 &&
                    fabs(p[2] - (cube_v[c][2] * scale + shift.z)) < 1e-6)
                    corner = c;
            cr_assert_geq(corner, 0, "vertex (%g %g %g) is not a cube corner", p[0], p[1], p[2]);
            used[corner]++;
        }
    }
    for (int c = 0; c < 8; c++)
        cr_expect_gt(used[c], 0, "corner %d unused", c);
}

static void load_ok(const char *path, const rt_mesh_options *o, rt_scene *scene)
{
    rt_error err;
    scene_with_material(scene);
    cr_assert_eq(rt_scene_load_mesh(scene, path, o, &err), RT_OK, "%s", err.message);
}

Test(mesh_load, obj_round_trips_with_transform, .init = make_dir, .fini = remove_dir)
{
    rt_scene scene;
    rt_mesh_options o = plain();
    load_ok(write_text("cube.obj", cube_obj()), &o, &scene);
    expect_cube(&scene, 1, vec3(0, 0, 0));
    rt_scene_free(&scene);
    o.scale = vec3(2, 2, 2);
    o.translate = vec3(1, 2, 3);
    load_ok(write_text("cube.obj", cube_obj()), &o, &scene);
    expect_cube(&scene, 2, vec3(1, 2, 3));
    rt_scene_free(&scene);
    /* 90° about z maps (1, 0, 0) to (0, 1, 0): corners stay corners. */
    o = plain();
    o.rotate_degrees = vec3(0, 0, 90);
    load_ok(write_text("cube.obj", cube_obj()), &o, &scene);
    expect_cube(&scene, 1, vec3(0, 0, 0));
    rt_scene_free(&scene);
}

Test(mesh_load, ply_text_and_binary_round_trip, .init = make_dir, .fini = remove_dir)
{
    char text[2048];
    size_t n = (size_t)snprintf(text, sizeof text,
                                "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 12\n"
                                "property list uchar int vertex_indices\nend_header\n");
    for (int i = 0; i < 8; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "%g %g %g\n", cube_v[i][0], cube_v[i][1], cube_v[i][2]);
    for (int i = 0; i < 12; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "3 %u %u %u\n", cube_f[i][0], cube_f[i][1], cube_f[i][2]);
    rt_scene scene;
    rt_mesh_options o = plain();
    load_ok(write_text("cube.ply", text), &o, &scene);
    expect_cube(&scene, 1, vec3(0, 0, 0));
    rt_scene_free(&scene);

    unsigned char binary[1024];
    const char *header = "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\n"
                         "property float y\nproperty float z\nelement face 12\n"
                         "property list uchar int vertex_indices\nend_header\n";
    n = strlen(header);
    memcpy(binary, header, n);
    memcpy(binary + n, cube_v, sizeof cube_v);
    n += sizeof cube_v;
    for (int i = 0; i < 12; i++) {
        binary[n++] = 3;
        memcpy(binary + n, cube_f[i], 12);
        n += 12;
    }
    load_ok(write_file("cube_binary.ply", binary, n), &o, &scene);
    expect_cube(&scene, 1, vec3(0, 0, 0));
    rt_scene_free(&scene);
}

static void base64(const unsigned char *in, size_t n, char *out)
{
    static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)in[i] << 16 | (i + 1 < n ? (unsigned)in[i + 1] << 8 : 0) |
                     (i + 2 < n ? in[i + 2] : 0);
        out[o++] = table[v >> 18 & 63];
        out[o++] = table[v >> 12 & 63];
        out[o++] = i + 1 < n ? table[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? table[v & 63] : '=';
    }
    out[o] = '\0';
}

Test(mesh_load, gltf_round_trips, .init = make_dir, .fini = remove_dir)
{
    unsigned char buffer[sizeof cube_v + 36 * 2];
    memcpy(buffer, cube_v, sizeof cube_v);
    for (int i = 0; i < 36; i++) {
        uint16_t index = (uint16_t)cube_f[i / 3][i % 3];
        memcpy(buffer + sizeof cube_v + 2 * i, &index, 2);
    }
    char data[512];
    base64(buffer, sizeof buffer, data);
    char text[2048];
    snprintf(text, sizeof text,
             "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0, \"scenes\": [{\"nodes\": [0]}],"
             " \"nodes\": [{\"mesh\": 0}],"
             " \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 1}]}],"
             " \"buffers\": [{\"byteLength\": %zu, \"uri\": \"data:application/octet-stream;base64,%s\"}],"
             " \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": %zu},"
             "                  {\"buffer\": 0, \"byteOffset\": %zu, \"byteLength\": 72}],"
             " \"accessors\": [{\"bufferView\": 0, \"componentType\": 5126, \"count\": 8, \"type\": \"VEC3\","
             "                  \"min\": [-1, -1, -1], \"max\": [1, 1, 1]},"
             "                 {\"bufferView\": 1, \"componentType\": 5123, \"count\": 36, \"type\": \"SCALAR\"}]}",
             sizeof buffer, data, sizeof cube_v, sizeof cube_v);
    rt_scene scene;
    rt_mesh_options o = plain();
    load_ok(write_text("cube.gltf", text), &o, &scene);
    expect_cube(&scene, 1, vec3(0, 0, 0));
    rt_scene_free(&scene);
}

/* The load fails; the one-line message names the file and holds `what`. */
static void expect_error(const char *path, const char *what)
{
    rt_scene scene;
    scene_with_material(&scene);
    rt_error err = {{0}};
    rt_mesh_options o = plain();
    cr_expect_neq(rt_scene_load_mesh(&scene, path, &o, &err), RT_OK, "%s loaded", path);
    cr_expect(strstr(err.message, path) != NULL, "no file name in: %s", err.message);
    cr_expect(strstr(err.message, what) != NULL, "expected \"%s\" in: %s", what, err.message);
    cr_expect(strchr(err.message, '\n') == NULL, "not one line: %s", err.message);
    cr_expect_eq(rt_scene_triangle_total(&scene), 0);
    rt_scene_free(&scene);
}

/* A scale or translation that puts vertices past the coordinate limit that
 * every other position keeps (so no sum rt forms overflows) is refused. */
Test(mesh_load, placement_beyond_the_coordinate_limit_is_refused, .init = make_dir,
     .fini = remove_dir)
{
    const char *path = write_text("cube.obj", cube_obj());
    rt_mesh_options o = plain();
    o.scale = vec3(2e30, 1, 1);
    rt_scene scene;
    rt_error err;
    scene_with_material(&scene);
    cr_expect_eq(rt_scene_load_mesh(&scene, path, &o, &err), RT_ERR_INVALID);
    cr_expect_not_null(strstr(err.message, "after the transform: vertex"), "%s", err.message);
    cr_expect_not_null(strstr(err.message, "within ±1e+30"), "%s", err.message);
    rt_scene_free(&scene);
    o = plain();
    o.translate = vec3(0, -1.5e30, 0);
    scene_with_material(&scene);
    cr_expect_eq(rt_scene_load_mesh(&scene, path, &o, &err), RT_ERR_INVALID);
    cr_expect_not_null(strstr(err.message, "the translation is not a finite number within"), "%s",
                       err.message);
    rt_scene_free(&scene);
    o.scale = vec3(1e29, 1e29, 1e29);
    o.translate = vec3(0, 0, 0);
    load_ok(path, &o, &scene);
    rt_scene_free(&scene);
}

Test(mesh_load, broken_files_give_clear_errors, .init = make_dir, .fini = remove_dir)
{
    char missing[128];
    snprintf(missing, sizeof missing, "%s/nowhere.obj", dir);
    expect_error(missing, "cannot open");
    expect_error(write_text("bad_line.obj", "v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n"), ":3: expected 3 numbers");
    expect_error(write_text("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n"),
                 ":5: vertex index 9 out of range");
    expect_error(write_text("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), ":2: coordinate 1 is not a finite");
    expect_error(write_text("empty.obj", "# nothing\nv 0 0 0\n"), "an empty mesh");
    expect_error(write_text("zero.obj", ""), "empty");
    expect_error(write_text("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                                        "property float x\nproperty float y\nproperty float z\n"
                                        "element face 10000000\nproperty list uchar int vertex_indices\n"
                                        "end_header\n"),
                 ":7: the header declares 10000000 \"face\" elements");
    expect_error(write_text("cube.stl", "solid"), "unknown mesh format");
    /* Headers the fuzzer found assimp 5.2 looping on for minutes: a mangled
     * keyword, a mangled version. */
    expect_error(write_text("keyword.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                                           "property float y\ny float z\nend_header\n"),
                 ":6: not a PLY header line: \"y float z\"");
    expect_error(write_text("version.ply", "ply\nformat ascii 1. .0\nelement vertex 0\nend_header\n"),
                 ":2: bad format line");
    expect_error(write_text("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
                 ":3: a property before any element");
    /* ASCII bodies are walked against the header (a face list longer than
     * the data was a third input assimp looped on). */
    const char *quad_header = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                              "property float y\nproperty float z\nelement face 2\n"
                              "property list uchar int vertex_indices\nend_header\n";
    char text[512];
    snprintf(text, sizeof text, "%s0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n30 0 2 3\n", quad_header);
    expect_error(write_text("short_list.ply", text), ":15: the data ends inside \"face\" element 2 of 2");
    snprintf(text, sizeof text, "%s0 0 0\n1 0 0\n1 1 0\n0 1 x\n3 0 1 2\n3 0 2 3\n", quad_header);
    expect_error(write_text("word.ply", text), ":13: \"x\" is not a number (\"vertex\" element 4)");
    snprintf(text, sizeof text, "%s0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n-3 0 2 3\n", quad_header);
    expect_error(write_text("negative.ply", text), ":15: bad list length \"-3\"");
}

Test(mesh_load, scene_file_errors_name_the_json_path_and_the_mesh_line, .init = make_dir, .fini = remove_dir)
{
    write_text("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    char scene_json[512];
    snprintf(scene_json, sizeof scene_json,
             "{\"materials\": {\"m\": {\"type\": \"diffuse\"}},"
             " \"objects\": [{\"type\": \"mesh\", \"file\": \"bad.obj\", \"material\": \"m\"}]}");
    const char *path = write_text("scene.json", scene_json);
    rt_scene scene;
    rt_error err;
    cr_assert_neq(rt_scene_load_file(&scene, path, &err), RT_OK);
    cr_expect(strstr(err.message, "scene.json: objects[0].file: ") != NULL, "%s", err.message);
    cr_expect(strstr(err.message, "bad.obj:3: vertex index 3 out of range") != NULL, "%s", err.message);
    /* And a good one, relative to the scene file, with a transform. */
    write_text("cube.obj", cube_obj());
    snprintf(scene_json, sizeof scene_json,
             "{\"materials\": {\"m\": {\"type\": \"diffuse\"}},"
             " \"objects\": [{\"type\": \"mesh\", \"file\": \"cube.obj\", \"material\": \"m\","
             "   \"transform\": {\"scale\": 2, \"translate\": [1, 2, 3]}, \"smooth_normals\": true}]}");
    path = write_text("scene.json", scene_json);
    cr_assert_eq(rt_scene_load_file(&scene, path, &err), RT_OK, "%s", err.message);
    expect_cube(&scene, 2, vec3(1, 2, 3));
    cr_expect_neq(scene.meshes[0].normals, NULL, "smooth_normals computes vertex normals");
    rt_scene_free(&scene);
}

Test(mesh_load, obj_mtl_colours_become_materials, .init = make_dir, .fini = remove_dir)
{
    write_text("cube.mtl", "newmtl red\nKd 0.9 0.1 0.2\n");
    char text[1200] = "mtllib cube.mtl\nusemtl red\n";
    strcat(text, cube_obj());
    const char *path = write_text("cube.obj", text);
    rt_scene scene;
    rt_mesh_options o = plain();
    o.material = -1;
    load_ok(path, &o, &scene);
    cr_assert_eq(scene.mesh_count, 1);
    const rt_material *m = &scene.materials[scene.meshes[0].material];
    cr_expect_float_eq(m->albedo.x, 0.9, 1e-6);
    cr_expect_float_eq(m->albedo.y, 0.1, 1e-6);
    cr_expect_float_eq(m->albedo.z, 0.2, 1e-6);
    rt_scene_free(&scene);
}

/* assimp reads our rewrite of a PLY file, never the file: our header lines,
 * one ASCII row a line with single spaces, comments dropped. */
Test(mesh_load, ply_is_rewritten_canonically)
{
    const char *in = "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 2\r\n"
                     "property\tfloat x\r\nproperty float y\r\nelement face 1\r\n"
                     "property list uchar int vertex_indices\r\nend_header\r\n"
                     "  1.5\t-2e3 0\v.5\f\n3 0\n1 1\n";
    char problem[200] = "";
    size_t n = 0;
    char *out = mesh_ply_canonical(in, strlen(in), &n, problem, sizeof problem);
    cr_assert(out, "%s", problem);
    const char *want = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                       "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "1.5 -2e3\n0 .5\n3 0 1 1\n";
    cr_expect_eq(n, strlen(want));
    cr_expect(n == strlen(want) && memcmp(out, want, n) == 0, "got \"%.*s\"", (int)n, out);
    free(out);

    /* Binary: exactly the bytes the header declares. */
    const char header[] = "ply\nformat binary_big_endian 1.0\nelement face 1\n"
                          "property list ushort uchar i\nend_header\n";
    char binary[sizeof header + 8];
    memcpy(binary, header, sizeof header - 1);
    memcpy(binary + sizeof header - 1, "\0\3abc", 5);
    out = mesh_ply_canonical(binary, sizeof header - 1 + 5, &n, problem, sizeof problem);
    cr_assert(out, "%s", problem);
    cr_expect_eq(n, sizeof header - 1 + 5);
    cr_expect(memcmp(out, binary, n) == 0);
    free(out);
}

/* What the rewrite refuses: each a file whose structure assimp could read
 * otherwise than its header says. */
Test(mesh_load, ply_bodies_must_be_what_the_header_says)
{
    static const struct {
        const char *text;
        size_t size; /* 0: strlen */
        const char *expect;
    } cases[] = {
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\v1\n", 0,
         "5: a control or non-ASCII byte in the header"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header junk\n1\n", 0,
         "5: not a PLY header line"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nelement face 1\nproperty float x\nend_header\n1\n", 0,
         "3: element \"vertex\" has no properties"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0x1p3\n", 0,
         "6: \"0x1p3\" is not a number"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\ninf\n", 0,
         "6: \"inf\" is not a number"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n2\n", 0,
         "7: data after the last element"},
        {"ply\nformat ascii 1.0\nelement f 1\nproperty list float int i\nend_header\n1 1\n", 0,
         "4: a list count must have an integer type"},
        {"ply\nformat binary_little_endian 1.0\nelement v 1\nproperty uchar x\nend_header\n\1\2", 0,
         "1 bytes of data after the last element"},
        {"ply\nformat binary_little_endian 1.0\nelement f 1\nproperty list uchar uchar i\nend_header\n"
         "\5\1\2",
         0, "the data ends inside \"f\" element 1 of 1"},
        {"ply\nformat binary_little_endian 1.0\nelement f 1\nproperty list char uchar i\nend_header\n"
         "\377",
         0, "bad list length -1"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", 0, "no end_header line"},
        {"ply\nelement vertex 1\nproperty float x\nend_header\n1\n", 0, "no format line"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char problem[200] = "";
        size_t size = cases[i].size ? cases[i].size : strlen(cases[i].text), n;
        char *out = mesh_ply_canonical(cases[i].text, size, &n, problem, sizeof problem);
        cr_expect_null(out, "case %zu accepted", i);
        free(out);
        cr_expect(strstr(problem, cases[i].expect) != NULL, "case %zu: \"%s\", expected \"%s\"", i,
                  problem, cases[i].expect);
    }
}

/* PLY rows may share a line (the format is whitespace-separated); assimp
 * reads one row a line and, given the file itself, made two degenerate
 * triangles of this quad out of the wrong numbers. Through the rewrite it
 * reads what the header says. */
Test(mesh_load, ply_rows_sharing_a_line_load_as_the_header_says, .init = make_dir, .fini = remove_dir)
{
    const char *path = write_text("oneline.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 2\n"
                                  "property list uchar int vertex_indices\nend_header\n"
                                  "0 0 0 1 0 0 1 1 0 0 1 0\n3 0 1 2 3 0 2 3\n");
    rt_scene scene;
    rt_mesh_options o = plain();
    load_ok(path, &o, &scene);
    cr_assert_eq(scene.mesh_count, 1);
    const rt_mesh *m = &scene.meshes[0];
    cr_assert_eq(m->triangle_count, 2);
    static const float want[6][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (int i = 0; i < 6; i++)
        for (int k = 0; k < 3; k++)
            cr_expect_eq(m->positions[3 * m->indices[i] + k], want[i][k], "corner %d axis %d", i, k);
    rt_scene_free(&scene);
}
