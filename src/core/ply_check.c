/* ply_check.c — the pre-check of a PLY file before assimp reads it.
 *
 * assimp 5.2's PLY reader skips what it cannot read, and on some malformed
 * files loops for minutes (the fuzzer found a mangled header keyword, a
 * mangled version, and an ASCII face list longer than the data). So the
 * header is checked line by line (PLY's keywords only, one of the three
 * formats at version 1.0, known property types, counts the data can hold),
 * and an ASCII body is walked token by token against the header: every
 * element row holds its properties' numbers, every list as many numbers as
 * its count says. Only the structure is checked; assimp does the reading.
 * A problem reads "line: what", or "what" without a line. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal/mesh.h"
#include "internal/text.h"

#define PLY_MAX_ELEMENTS 16
#define PLY_MAX_PROPERTIES 64
/* A list longer than this is no face or strip of a mesh this renderer loads. */
#define PLY_MAX_LIST 1000000.0

typedef struct ply_element {
    char name[32];
    double count;
    long line;
    int property_count;
    bool list[PLY_MAX_PROPERTIES];
    double bytes; /* the least a binary row takes: scalars, and each list's count */
} ply_element;

typedef struct ply_header {
    bool binary;
    ply_element elements[PLY_MAX_ELEMENTS];
    int element_count;
    size_t body;     /* offset of the first byte after end_header's line */
    long body_line;  /* its line number */
} ply_header;

static int ply_type_size(const char *t)
{
    static const struct {
        const char *name;
        int size;
    } types[] = {{"char", 1},  {"uchar", 1}, {"int8", 1},   {"uint8", 1},  {"short", 2},
                 {"ushort", 2}, {"int16", 2}, {"uint16", 2}, {"int", 4},    {"uint", 4},
                 {"int32", 4}, {"uint32", 4}, {"float", 4},  {"float32", 4}, {"double", 8},
                 {"float64", 8}};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (strcmp(t, types[i].name) == 0)
            return types[i].size;
    return 0;
}

/* The words a PLY header line may start with ("ply" on the first line only). */
static bool ply_header_keyword(const char *word, long line)
{
    static const char *const keywords[] = {"format", "comment", "obj_info", "element", "property",
                                           "end_header"};
    if (line == 1)
        return strcmp(word, "ply") == 0;
    for (size_t i = 0; i < sizeof keywords / sizeof keywords[0]; i++)
        if (strcmp(word, keywords[i]) == 0)
            return true;
    return false;
}

/* Writes the problem; returns false, for `return fail(...)`. */
static bool fail(char *problem, size_t size, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

static bool fail(char *problem, size_t size, const char *fmt, ...)
{
    va_list args;
    va_start(args, fmt);
    text_vformat(problem, size, fmt, args);
    va_end(args);
    return false;
}

static bool header_element(ply_header *h, long line, int got, const char *name, const char *count,
                           char *problem, size_t size)
{
    if (h->element_count == PLY_MAX_ELEMENTS)
        return fail(problem, size, "%ld: more than %d elements", line, PLY_MAX_ELEMENTS);
    char *stop;
    double n = got >= 3 ? strtod(count, &stop) : -1.0;
    if (got < 3 || *stop || !(n >= 0.0) || n > 4.0 * RT_MAX_TRIANGLES || n != (double)(long long)n)
        return fail(problem, size, "%ld: bad element count \"%.31s\"", line, got >= 3 ? count : "");
    ply_element *e = &h->elements[h->element_count++];
    memset(e, 0, sizeof *e);
    text_format(e->name, sizeof e->name, "%s", name);
    e->count = n;
    e->line = line;
    return true;
}

static bool header_property(ply_header *h, long line, int got, const char *a, const char *b,
                            const char *c, const char *text, char *problem, size_t size)
{
    if (h->element_count == 0)
        return fail(problem, size, "%ld: a property before any element", line);
    ply_element *e = &h->elements[h->element_count - 1];
    if (e->property_count == PLY_MAX_PROPERTIES)
        return fail(problem, size, "%ld: more than %d properties of \"%s\"", line, PLY_MAX_PROPERTIES,
                    e->name);
    /* A list costs at least its count; a scalar its size. */
    bool list = got >= 2 && strcmp(a, "list") == 0;
    int bytes = got >= 2 ? ply_type_size(list ? b : a) : 0;
    if (bytes == 0 || (list && (got < 4 || ply_type_size(c) == 0)))
        return fail(problem, size, "%ld: unknown property type in \"%.60s\"", line, text);
    e->list[e->property_count++] = list;
    e->bytes += bytes;
    return true;
}

/* Reads the header up to end_header; checks that its counts fit the data. */
static bool read_header(const char *data, size_t size, ply_header *h, char *problem, size_t problem_size)
{
    memset(h, 0, sizeof *h);
    size_t at = 0;
    long line = 0;
    while (at < size) {
        const char *p = data + at, *nl = memchr(p, '\n', size - at);
        const char *end = nl ? nl : data + size;
        at = (size_t)(end - data) + 1;
        line++;
        char text[256];
        size_t n = (size_t)(end - p) < sizeof text - 1 ? (size_t)(end - p) : sizeof text - 1;
        memcpy(text, p, n);
        text[n] = '\0';
        char word[32], a[32], b[32], c[32];
        int got = sscanf(text, "%31s %31s %31s %31s", word, a, b, c);
        if (got < 1)
            continue;
        if (!ply_header_keyword(word, line))
            return fail(problem, problem_size, "%ld: not a PLY header line: \"%.60s\"", line, text);
        if (strcmp(word, "format") == 0) {
            if (got < 3 || strcmp(b, "1.0") != 0 ||
                (strcmp(a, "ascii") != 0 && strcmp(a, "binary_little_endian") != 0 &&
                 strcmp(a, "binary_big_endian") != 0))
                return fail(problem, problem_size,
                            "%ld: bad format line \"%.60s\" (expected ascii, binary_little_endian or "
                            "binary_big_endian, version 1.0)",
                            line, text);
            h->binary = strcmp(a, "ascii") != 0;
        } else if (strcmp(word, "element") == 0) {
            if (!header_element(h, line, got, a, b, problem, problem_size))
                return false;
        } else if (strcmp(word, "property") == 0) {
            if (!header_property(h, line, got, a, b, c, text, problem, problem_size))
                return false;
        } else if (strcmp(word, "end_header") == 0) {
            h->body = at < size ? at : size;
            h->body_line = line + 1;
            return true;
        }
    }
    return fail(problem, problem_size, "no end_header line");
}

/* The header's counts must fit the bytes after it: at least a row's
 * smallest size in binary, two bytes (a digit and a separator) per row in
 * ASCII; the element that needs the most is named. */
static bool counts_fit(const ply_header *h, size_t size, char *problem, size_t problem_size)
{
    double need = 0.0, largest = 0.0;
    const ply_element *worst = NULL;
    for (int i = 0; i < h->element_count; i++) {
        const ply_element *e = &h->elements[i];
        double bytes = e->count * (h->binary ? e->bytes : 2.0);
        need += bytes;
        if (bytes > largest)
            largest = bytes, worst = e;
    }
    double rest = (double)(size - h->body);
    if (worst && need > rest)
        return fail(problem, problem_size,
                    "%ld: the header declares %.0f \"%s\" elements, more than the %.0f bytes of data "
                    "can hold",
                    worst->line, worst->count, worst->name, rest);
    return true;
}

typedef struct token_reader {
    const char *p, *end;
    long line;       /* of the reading position */
    long token_line; /* of the last token read */
} token_reader;

static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

/* The next whitespace-separated token as a number; false at the end of the
 * data (*ended set) or on a token that is not one. */
static bool next_number(token_reader *r, double *value, bool *ended, char token[32])
{
    while (r->p < r->end && is_space(*r->p))
        r->line += *r->p++ == '\n';
    *ended = r->p == r->end;
    if (*ended)
        return false;
    r->token_line = r->line;
    size_t n = 0;
    while (r->p + n < r->end && !is_space(r->p[n]))
        n++;
    text_format(token, 32, "%.*s", (int)(n < 31 ? n : 31), r->p);
    for (size_t i = 0; token[i]; i++)
        if ((unsigned char)token[i] < 0x20 || (unsigned char)token[i] >= 0x7f)
            token[i] = '?';
    char buffer[64];
    if (n >= sizeof buffer)
        return false;
    memcpy(buffer, r->p, n);
    buffer[n] = '\0';
    r->p += n;
    char *stop;
    *value = strtod(buffer, &stop);
    return *stop == '\0';
}

/* Walks an ASCII body against the header. */
static bool body_fits(const char *data, size_t size, const ply_header *h, char *problem, size_t problem_size)
{
    token_reader r = {data + h->body, data + size, h->body_line, h->body_line};
    for (int i = 0; i < h->element_count; i++) {
        const ply_element *e = &h->elements[i];
        for (double row = 0; e->property_count > 0 && row < e->count; row++)
            for (int k = 0; k < e->property_count; k++) {
                double v, items = 0.0;
                bool ended;
                char token[32];
                for (double item = -1.0; item < items; item++) {
                    if (!next_number(&r, &v, &ended, token))
                        return ended ? fail(problem, problem_size,
                                            "%ld: the data ends inside \"%s\" element %.0f of %.0f",
                                            r.token_line, e->name, row + 1, e->count)
                                     : fail(problem, problem_size,
                                            "%ld: \"%s\" is not a number (\"%s\" element %.0f)", r.line,
                                            token, e->name, row + 1);
                    if (item < 0.0 && e->list[k]) {
                        if (!(v >= 0.0 && v <= PLY_MAX_LIST && v == (double)(long)v))
                            return fail(problem, problem_size,
                                        "%ld: bad list length \"%s\" (\"%s\" element %.0f)", r.line, token,
                                        e->name, row + 1);
                        items = v;
                    }
                }
            }
    }
    return true;
}

bool mesh_check_ply(const char *data, size_t size, char *problem, size_t problem_size)
{
    ply_header h;
    return read_header(data, size, &h, problem, problem_size) && counts_fit(&h, size, problem, problem_size) &&
           (h.binary || body_fits(data, size, &h, problem, problem_size));
}
