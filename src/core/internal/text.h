/* text.h — bounded formatting for messages and names, where cutting a long
 * text short is the intended behaviour rather than a bug. */
#ifndef RT_TEXT_H
#define RT_TEXT_H

#include <stdarg.h>
#include <stddef.h>

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
void text_format(char *out, size_t size, const char *fmt, ...);
/* The same with the arguments as a va_list. */
void text_vformat(char *out, size_t size, const char *fmt, va_list args);

#endif
