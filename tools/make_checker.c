/* make_checker.c — build tool: writes the checkerboard floor texture of
 * scenes/bunny.json as an 8-bit sRGB PNG (made here rather than committed).
 * usage: make_checker OUT.png [SIZE [TILES]]   (default 256 pixels, 8 tiles) */
#include <stdio.h>
#include <stdlib.h>

#include <stb_image_write.h>

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 4) {
        fprintf(stderr, "usage: make_checker OUT.png [SIZE [TILES]]\n");
        return 2;
    }
    int size = argc > 2 ? atoi(argv[2]) : 256;
    int tiles = argc > 3 ? atoi(argv[3]) : 8;
    if (size < 1 || size > 8192 || tiles < 1 || tiles > size) {
        fprintf(stderr, "make_checker: SIZE must be 1..8192 and TILES 1..SIZE\n");
        return 2;
    }
    static const unsigned char light[3] = {230, 225, 210}, dark[3] = {60, 70, 90};
    unsigned char *rgb = malloc((size_t)size * (size_t)size * 3);
    if (!rgb) {
        fprintf(stderr, "make_checker: out of memory\n");
        return 1;
    }
    for (int y = 0; y < size; y++)
        for (int x = 0; x < size; x++) {
            const unsigned char *c = (x * tiles / size + y * tiles / size) % 2 == 0 ? light : dark;
            for (int k = 0; k < 3; k++)
                rgb[((size_t)y * (size_t)size + (size_t)x) * 3 + (size_t)k] = c[k];
        }
    /* A temporary name renamed into place: the file is absent or whole. */
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", argv[1]) >= (int)sizeof tmp) {
        fprintf(stderr, "make_checker: path too long\n");
        return 2;
    }
    int ok = stbi_write_png(tmp, size, size, 3, rgb, size * 3);
    free(rgb);
    if (!ok || rename(tmp, argv[1]) != 0) {
        perror(argv[1]);
        remove(tmp);
        return 1;
    }
    return 0;
}
