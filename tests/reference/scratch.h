/* scratch.h — a fresh directory for a test's files, and its removal with
 * everything in it, shared by the tests that write files. */
#ifndef RT_TEST_SCRATCH_H
#define RT_TEST_SCRATCH_H

#include <stddef.h>

/* Makes /tmp/PREFIX-XXXXXX (mkdtemp) into dir[0 .. size); asserts. */
void scratch_make(char *dir, size_t size, const char *prefix);

/* Removes dir and everything below it; a missing dir is no error. */
void scratch_remove(const char *dir);

#endif
