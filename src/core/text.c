/* text.c — see internal/text.h. */
#include "internal/text.h"

#include <stdarg.h>
#include <stdio.h>

void text_format(char *out, size_t size, const char *fmt, ...)
{
    va_list args;
    va_start(args, fmt);
    text_vformat(out, size, fmt, args);
    va_end(args);
}

void text_vformat(char *out, size_t size, const char *fmt, va_list args) { vsnprintf(out, size, fmt, args); }
