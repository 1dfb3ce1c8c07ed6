/* scratch.c — test directories (scratch.h). */
#define _XOPEN_SOURCE 700
#include "scratch.h"

#include <criterion/criterion.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>

void scratch_make(char *dir, size_t size, const char *prefix)
{
    cr_assert_lt((size_t)snprintf(dir, size, "/tmp/%s-XXXXXX", prefix), size);
    cr_assert_not_null(mkdtemp(dir), "mkdtemp %s", dir);
}

static int remove_one(const char *path, const struct stat *st, int kind, struct FTW *ftw)
{
    (void)st, (void)kind, (void)ftw;
    return remove(path);
}

void scratch_remove(const char *dir)
{
    if (dir[0])
        nftw(dir, remove_one, 16, FTW_DEPTH | FTW_PHYS);
}
