/* test_input_files.c — hostile input files given as the scene, a mesh or a
 * texture (input_file.c, texture.c, ply_check.c): each is refused with the
 * message that names its real cause, never a hang or a huge allocation;
 * paths longer than 1,023 bytes are followed whole; a texture named by
 * eight materials is decoded once; rt_scene_uses_file knows every file a
 * load read. The hostile files are made in a temporary directory. */
#include <criterion/criterion.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <stb_image_write.h>

#include "reference/scratch.h"
#include "core/internal/input_file.h"
#include "core/internal/texture.h"

static char dir[64];

static void make_dir(void) { scratch_make(dir, sizeof dir, "rt-input"); }

static void remove_dir(void) { scratch_remove(dir); }

/* dir/name, in one of a few static buffers. */
static const char *in_dir(const char *name)
{
    static char path[8][256];
    static int which;
    char *p = path[which++ % 8];
    snprintf(p, 256, "%s/%s", dir, name);
    return p;
}

static const char *write_file(const char *name, const void *data, size_t size)
{
    const char *p = name[0] == '/' ? name : in_dir(name);
    FILE *f = fopen(p, "wb");
    cr_assert(f, "%s: %s", p, strerror(errno));
    cr_assert_eq(fwrite(data, 1, size, f), size);
    fclose(f);
    return p;
}

static const char *write_text(const char *name, const char *text) { return write_file(name, text, strlen(text)); }

static const char *cube_obj =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 3 4 8\nf 3 8 7\nf 2 3 7\nf 2 7 6\n"
    "f 1 5 8\nf 1 8 4\n";

static const char *triangle_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

/* A real PNG of w×h texels (a gradient) through stb_image_write. */
static const char *write_png(const char *name, int w, int h)
{
    unsigned char *rgb = malloc((size_t)w * h * 3);
    cr_assert(rgb);
    for (int i = 0; i < w * h * 3; i++)
        rgb[i] = (unsigned char)(i * 37 + i / 7);
    const char *p = name[0] == '/' ? name : in_dir(name);
    cr_assert(stbi_write_png(p, w, h, 3, rgb, w * 3));
    free(rgb);
    return p;
}

/* Loads the file at `path` in the role: the scene itself, or the mesh or
 * the texture of a one-object scene written beside it. */
static rt_status load_as(const char *role, const char *path, rt_scene *scene, rt_error *err)
{
    if (strcmp(role, "scene") == 0)
        return rt_scene_load_file(scene, path, err);
    char json[4096];
    if (strcmp(role, "mesh") == 0)
        snprintf(json, sizeof json,
                 "{\"materials\": {\"m\": {\"type\": \"diffuse\"}}, \"objects\": [{\"type\": \"mesh\","
                 " \"file\": \"%s\", \"material\": \"m\"}]}",
                 path);
    else
        snprintf(json, sizeof json,
                 "{\"materials\": {\"m\": {\"type\": \"diffuse\", \"texture\": \"%s\"}}, \"objects\": "
                 "[{\"type\": \"sphere\", \"center\": [0, 0, -3], \"radius\": 1, \"material\": \"m\"}]}",
                 path);
    return rt_scene_load_file(scene, write_text("scene.json", json), err);
}

static void make_hostile_files(void)
{
    cr_assert_eq(mkfifo(in_dir("fifo.json"), 0600), 0);
    cr_assert_eq(mkfifo(in_dir("fifo.ply"), 0600), 0);
    cr_assert_eq(mkfifo(in_dir("fifo.png"), 0600), 0);
    cr_assert_eq(mkdir(in_dir("directory.ply"), 0700), 0);
    cr_assert_eq(mkdir(in_dir("directory.json"), 0700), 0);
    cr_assert_eq(symlink("/dev/zero", in_dir("zero.ply")), 0);
    cr_assert_eq(symlink("/dev/zero", in_dir("zero.png")), 0);
    write_text("empty.ply", "");
    /* 19 and 54 bytes claiming 16384² texels, with no pixel data. */
    write_text("lying.ppm", "P6\n16384 16384\n255\n");
    unsigned char bmp[54] = {'B', 'M'};
    const unsigned bmp_fields[][3] = {{2, 4, 54 + 16384u * 16384 * 3}, {10, 4, 54}, {14, 4, 40},
                                      {18, 4, 16384}, {22, 4, 16384}, {26, 2, 1}, {28, 2, 24}};
    for (size_t f = 0; f < sizeof bmp_fields / sizeof bmp_fields[0]; f++)
        for (unsigned b = 0; b < bmp_fields[f][1]; b++)
            bmp[bmp_fields[f][0] + b] = (unsigned char)(bmp_fields[f][2] >> (8 * b));
    write_file("lying.bmp", bmp, sizeof bmp);
    /* The texture fuzzer's first find: 0 bits per pixel, which stb_image
     * still allocated 805 MB for. */
    unsigned char zero_bits[102] = {0};
    memcpy(zero_bits, bmp, sizeof bmp);
    zero_bits[28] = 0;
    write_file("zero-bits.bmp", zero_bits, sizeof zero_bits);
    /* A PNG whose IHDR says 100000² (stb_image skips the CRCs). */
    const unsigned char huge[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H',
                                  'D', 'R', 0, 1, 0x86, 0xa0, 0, 1, 0x86, 0xa0, 8, 2, 0, 0, 0, 0, 0,
                                  0, 0, 0, 0, 0, 0, 'I', 'E', 'N', 'D', 0, 0, 0, 0};
    write_file("huge.png", huge, sizeof huge);
    /* A real PNG cut in half. */
    const char *whole = write_png("whole.png", 64, 64);
    FILE *f = fopen(whole, "rb");
    unsigned char bytes[65536];
    size_t n = fread(bytes, 1, sizeof bytes, f);
    fclose(f);
    write_file("truncated.png", bytes, n / 2);
}

/* The table of bad inputs: the role the file plays, the file, and what
 * the message must say. */
static const struct bad_input {
    const char *role, *file, *expect;
} bad_inputs[] = {
    {"scene", "fifo.json", "fifo.json: is a FIFO (named pipe), not a regular file"},
    {"mesh", "fifo.ply", "fifo.ply: is a FIFO (named pipe), not a regular file"},
    {"texture", "fifo.png", "fifo.png: is a FIFO (named pipe), not a regular file"},
    {"mesh", "directory.ply", "directory.ply: is a directory"},
    {"scene", "directory.json", "directory.json: is a directory"},
    {"mesh", "zero.ply", "zero.ply: is a character device, not a regular file"},
    {"texture", "zero.png", "zero.png: is a character device, not a regular file"},
    {"mesh", "empty.ply", "empty.ply: the file is empty"},
    /* /proc files report size 0 but have text: read to their end, then
     * refused for what they hold. */
    {"scene", "/proc/cpuinfo", "/proc/cpuinfo:1:1: invalid JSON"},
    {"texture", "lying.ppm",
     "the PNM header claims 16384×16384 texels, but the file's 19 bytes cannot hold them"},
    {"texture", "lying.bmp",
     "the BMP header claims 16384×16384 texels, but the file's 54 bytes cannot hold them"},
    {"texture", "zero-bits.bmp",
     "the BMP header claims 16384×16384 texels, but the file's 102 bytes cannot hold them"},
    {"texture", "huge.png", "a 100000×100000 PNG, more than the limit of 16384 texels per side"},
    {"texture", "truncated.png", "cannot decode the PNG: truncated or corrupt PNG data"},
};

Test(input_files, bad_files_are_refused_by_their_real_cause, .init = make_dir, .fini = remove_dir,
     .timeout = 60)
{
    make_hostile_files();
    for (size_t i = 0; i < sizeof bad_inputs / sizeof bad_inputs[0]; i++) {
        const struct bad_input *b = &bad_inputs[i];
        rt_scene scene;
        rt_error err = {{0}};
        const char *path = b->file[0] == '/' ? b->file : in_dir(b->file);
        rt_status status = load_as(b->role, path, &scene, &err);
        cr_expect_neq(status, RT_OK, "%s as a %s loads", b->file, b->role);
        cr_expect(strstr(err.message, b->expect) != NULL, "%s as a %s: \"%s\", expected \"%s\"",
                  b->file, b->role, err.message, b->expect);
        cr_expect(strstr(err.message, "empty") == NULL || strstr(b->expect, "empty"), "%s", err.message);
        cr_expect(strchr(err.message, '\n') == NULL);
        rt_scene_free(&scene);
    }
}

/* The 89-byte PLY the mesh fuzzer found assimp 5.2 looping on for ever
 * ("end_header" then a vertical tab; a vertex element without properties).
 * The timeout turns a hang into a failure. */
Test(input_files, ply_that_hung_assimp_is_refused, .init = make_dir, .fini = remove_dir, .timeout = 30)
{
    static const char hang[] = "ply\nformat ascii 1.0\nelement vertex 4\nend_header\v2 0 0\n\xc5\xdf"
                               "0 0\n1 \"10\n0 1 0\n3\x18"
                               "0  1 2\n3  2 3\n";
    cr_assert_eq(sizeof hang - 1, 89);
    rt_scene scene;
    rt_error err;
    cr_assert_neq(load_as("mesh", write_file("hang.ply", hang, sizeof hang - 1), &scene, &err), RT_OK);
    cr_expect(strstr(err.message, "hang.ply:4: a control or non-ASCII byte in the header") != NULL, "%s",
              err.message);
    rt_scene_free(&scene);
    /* With the tab fixed, the vertex element still has no properties. */
    cr_assert_neq(load_as("mesh",
                          write_text("props.ply", "ply\nformat ascii 1.0\nelement vertex 4\nend_header\n"
                                                  "2 0 0\n1 0 0\n0 1 0\n0 0 1\n"),
                          &scene, &err),
                  RT_OK);
    cr_expect(strstr(err.message, "props.ply:3: element \"vertex\" has no properties") != NULL, "%s",
              err.message);
    rt_scene_free(&scene);
}

/* A path of more than 1,023 bytes below dir, made of long directory names,
 * whose first 1,023 bytes (where the old fixed buffers cut) name another
 * existing file ending in `extension`: loading must find the long one. */
static void long_paths(const char *leaf, const char *extension, char *relative, char *decoy)
{
    size_t base = strlen(dir) + 1; /* the scene file's directory and '/' */
    char *at = relative;
    relative[0] = '\0';
    for (int level = 0; level < 4; level++) {
        at += sprintf(at, "%0200d/", level);
        char whole[4096];
        snprintf(whole, sizeof whole, "%s/%s", dir, relative);
        cr_assert(mkdir(whole, 0700) == 0 || errno == EEXIST, "%s", strerror(errno));
    }
    /* The fifth name holds the cut: its first part ends in the extension. */
    size_t before = base + strlen(relative), cut = 1023 - before;
    char fifth[400];
    memset(fifth, 'a', cut - strlen(extension));
    strcpy(fifth + cut - strlen(extension), extension);
    memset(fifth + cut, 'b', 40);
    fifth[cut + 40] = '\0';
    snprintf(decoy, 2048, "%s/%.*s%.*s", dir, (int)strlen(relative), relative, (int)cut, fifth);
    cr_assert_eq(strlen(decoy), 1023);
    at += sprintf(at, "%s/", fifth);
    char whole[4096];
    snprintf(whole, sizeof whole, "%s/%s", dir, relative);
    cr_assert_eq(mkdir(whole, 0700), 0, "%s", strerror(errno));
    strcat(relative, "cccccccccccccccccccccccccccccccccccccccccccccccccccccccccccc/");
    snprintf(whole, sizeof whole, "%s/%s", dir, relative);
    cr_assert_eq(mkdir(whole, 0700), 0, "%s", strerror(errno));
    strcat(relative, leaf);
    cr_assert_gt(base + strlen(relative), 1100);
}

Test(input_files, long_paths_are_never_cut, .init = make_dir, .fini = remove_dir)
{
    char relative[2048], decoy[2048], json[4096], whole[4096];
    long_paths("cube.obj", ".obj", relative, decoy);
    write_text(decoy, triangle_obj);
    snprintf(whole, sizeof whole, "%s/%s", dir, relative);
    write_text(whole, cube_obj);
    snprintf(json, sizeof json,
             "{\"materials\": {\"m\": {\"type\": \"diffuse\"}}, \"objects\": [{\"type\": \"mesh\","
             " \"file\": \"%s\", \"material\": \"m\"}]}",
             relative);
    rt_scene scene;
    rt_error err;
    cr_assert_eq(rt_scene_load_file(&scene, write_text("scene.json", json), &err), RT_OK, "%s", err.message);
    cr_expect_eq(rt_scene_triangle_total(&scene), 12, "the cube, not the one-triangle decoy");
    rt_scene_free(&scene);

    long_paths("texture.png", ".png", relative, decoy);
    write_png(decoy, 1, 1);
    snprintf(whole, sizeof whole, "%s/%s", dir, relative);
    write_png(whole, 2, 3);
    snprintf(json, sizeof json,
             "{\"materials\": {\"m\": {\"type\": \"diffuse\", \"texture\": \"%s\"}}, \"objects\": "
             "[{\"type\": \"sphere\", \"center\": [0, 0, -3], \"radius\": 1, \"material\": \"m\"}]}",
             relative);
    cr_assert_eq(rt_scene_load_file(&scene, write_text("scene.json", json), &err), RT_OK, "%s", err.message);
    cr_assert_eq(scene.texture_count, 1);
    cr_expect_eq(scene.textures[0].width, 2, "the 2×3 texture, not the 1×1 decoy");
    cr_expect_eq(scene.textures[0].height, 3);
    rt_scene_free(&scene);
}

Test(input_files, a_texture_named_by_eight_materials_is_decoded_once, .init = make_dir, .fini = remove_dir)
{
    write_png("shared.png", 32, 16);
    char json[4096] = "{\"materials\": {";
    for (int i = 0; i < 8; i++)
        sprintf(json + strlen(json), "%s\"m%d\": {\"type\": \"diffuse\", \"texture\": %s}", i ? ", " : "", i,
                i == 7 ? "{\"file\": \"./shared.png\", \"wrap\": \"clamp\"}" : "\"shared.png\"");
    strcat(json, "}, \"objects\": [{\"type\": \"sphere\", \"center\": [0, 0, -3], \"radius\": 1,"
                 " \"material\": \"m0\"}]}");
    rt_scene scene;
    rt_error err;
    cr_assert_eq(rt_scene_load_file(&scene, write_text("scene.json", json), &err), RT_OK, "%s", err.message);
    /* Seven references with the same wrap share one texture; the clamped
     * one is a second texture on the same texels. */
    cr_assert_eq(scene.texture_count, 2);
    cr_expect_eq(scene.texture_bytes, 32 * 16 * 3, "one decode's bytes");
    for (int i = 0; i < 7; i++)
        cr_expect_eq(scene.materials[i].texture, 1);
    cr_expect_eq(scene.materials[7].texture, 2);
    cr_expect(scene.textures[1].borrowed);
    cr_expect_eq(scene.textures[1].wrap, RT_WRAP_CLAMP);
    cr_expect_eq(scene.textures[0].texels, scene.textures[1].texels, "the same texels");
    rt_scene_free(&scene);
}

Test(input_files, the_texture_budget_is_enforced, .init = make_dir, .fini = remove_dir)
{
    const char *png = write_png("small.png", 8, 8);
    rt_scene scene;
    rt_scene_init(&scene);
    rt_error err;
    int texture = 0;
    /* 8×8 texels need 192 bytes; leave 191 of the budget. */
    scene.texture_bytes = RT_TEXTURE_BUDGET_BYTES - 191;
    cr_assert_eq(texture_load_file(&scene, png, "small.png", "small.png", RT_WRAP_REPEAT, TEXTURE_SRGB,
                                   &texture, &err),
                 RT_ERR_NOMEM);
    cr_expect(strstr(err.message, "small.png: a 8×8 texture needs 192 bytes, over the texture budget of 4294967296 bytes") !=
                  NULL,
              "%s", err.message);
    scene.texture_bytes = RT_TEXTURE_BUDGET_BYTES - 192;
    cr_assert_eq(texture_load_file(&scene, png, "small.png", "small.png", RT_WRAP_REPEAT, TEXTURE_SRGB,
                                   &texture, &err),
                 RT_OK, "%s", err.message);
    cr_expect_eq(scene.texture_bytes, RT_TEXTURE_BUDGET_BYTES);
    rt_scene_free(&scene);
}

Test(input_files, the_scene_knows_every_file_it_read, .init = make_dir, .fini = remove_dir)
{
    write_png("albedo.png", 4, 4);
    write_png("kd.png", 4, 4);
    write_text("cube.mtl", "newmtl red\nKd 0.9 0.1 0.2\nmap_Kd kd.png\n");
    char obj[1024] = "mtllib cube.mtl\nusemtl red\n";
    strcat(obj, "vt 0 0\n");
    strcat(obj, cube_obj);
    write_text("cube.obj", obj);
    write_text("other.txt", "not read");
    const char *scene_path = write_text(
        "scene.json", "{\"materials\": {\"m\": {\"type\": \"diffuse\", \"texture\": \"albedo.png\"}},"
                      " \"objects\": [{\"type\": \"mesh\", \"file\": \"cube.obj\"},"
                      " {\"type\": \"sphere\", \"center\": [0, 0, -3], \"radius\": 1, \"material\": \"m\"}]}");
    cr_assert_eq(symlink("cube.obj", in_dir("alias.obj")), 0);
    rt_scene scene;
    rt_error err;
    cr_assert_eq(rt_scene_load_file(&scene, scene_path, &err), RT_OK, "%s", err.message);
    const char *used[] = {"scene.json", "cube.obj", "cube.mtl", "kd.png", "albedo.png", "alias.obj"};
    for (size_t i = 0; i < sizeof used / sizeof used[0]; i++)
        cr_expect(rt_scene_uses_file(&scene, in_dir(used[i])), "%s", used[i]);
    cr_expect_not(rt_scene_uses_file(&scene, in_dir("other.txt")));
    cr_expect_not(rt_scene_uses_file(&scene, in_dir("missing.png")));
    cr_expect_not(rt_scene_uses_file(&scene, dir), "the directory is no input");
    rt_scene_free(&scene);
}
