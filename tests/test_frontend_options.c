/* test_frontend_options.c — src/frontend/options.c: the shared option
 * table's ranges are the core's limits (rt.h), its messages name the
 * option, the value and the range, and the help is generated from it. */
#include <criterion/criterion.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rt.h"
#include "frontend/options.h"

static const option_use table[] = {
    {&option_output, NULL}, {&option_width, NULL},   {&option_height, NULL},
    {&option_spp, NULL},    {&option_threads, NULL}, {&option_seed, NULL},
    {&option_time, NULL},   {&option_target_error, NULL}, {&option_sampler, NULL},
    {&option_light_sampling, NULL}, {&option_exposure, NULL}, {&option_stats, NULL},
    {&option_quiet, NULL},  {&option_help, NULL},
};
#define COUNT (sizeof table / sizeof *table)

typedef struct seen {
    int id;
    option_value value;
    int calls;
} seen;

static void remember(void *context, int id, const option_value *v)
{
    seen *s = context;
    s->id = id;
    s->value = *v;
    s->calls++;
}

static int parse2(const char *option, const char *value, seen *s, char *why)
{
    char *argv[] = {"prog", (char *)option, (char *)value, NULL};
    const char *positional[1];
    int n;
    *s = (seen){0};
    return options_parse(value ? 3 : 2, argv, table, COUNT, "prog", remember, s, positional, 1,
                         &n, why, 256);
}

/* Every integer option takes exactly [lo, hi] of its rt.h limit. */
Test(frontend_options, integer_ranges_are_the_core_limits)
{
    const struct {
        const option_spec *spec;
        long lo, hi;
    } limits[] = {{&option_width, 1, RT_MAX_IMAGE_SIDE},
                  {&option_height, 1, RT_MAX_IMAGE_SIDE},
                  {&option_spp, 1, RT_MAX_SPP},
                  {&option_threads, 1, RT_MAX_THREADS},
                  {&option_seed, 0, INT32_MAX}};
    for (size_t i = 0; i < sizeof limits / sizeof *limits; i++) {
        const option_spec *o = limits[i].spec;
        char option[64], text[32], why[256], expected[128];
        snprintf(option, sizeof option, "--%s", o->name);
        long edges[] = {limits[i].lo, limits[i].hi};
        for (int e = 0; e < 2; e++) {
            seen s;
            snprintf(text, sizeof text, "%ld", edges[e]);
            cr_expect_eq(parse2(option, text, &s, why), OPTIONS_PARSED, "%s %s: %s", option, text,
                         why);
            cr_expect(s.calls == 1 && s.id == o->id && s.value.integer == edges[e], "%s %s",
                      option, text);
        }
        snprintf(expected, sizeof expected, "%s %ld: expected an integer in [%ld, %ld]", option,
                 limits[i].hi + 1, limits[i].lo, limits[i].hi);
        long outside[] = {limits[i].lo - 1, limits[i].hi + 1};
        for (int e = 0; e < 2; e++) {
            seen s;
            snprintf(text, sizeof text, "%ld", outside[e]);
            cr_expect_eq(parse2(option, text, &s, why), OPTIONS_BAD, "%s %s", option, text);
            cr_expect_eq(s.calls, 0);
            cr_expect_not_null(strstr(why, "expected an integer in ["), "%s", why);
        }
        cr_expect_str_eq(why, expected);
    }
}

Test(frontend_options, other_kinds_and_their_messages)
{
    seen s;
    char why[256];
    cr_expect_eq(parse2("--time", "2m", &s, why), OPTIONS_PARSED);
    cr_expect_eq(s.value.number, 120.0);
    cr_expect_eq(parse2("--time", "0", &s, why), OPTIONS_BAD);
    cr_expect_str_eq(why, "--time 0: expected a positive duration such as 10s, 2m or 1h");
    cr_expect_eq(parse2("--sampler", "independent", &s, why), OPTIONS_PARSED);
    cr_expect_eq(s.value.integer, 1);
    cr_expect_eq(parse2("--sampler", "halton", &s, why), OPTIONS_BAD);
    cr_expect_str_eq(why, "--sampler halton: expected sobol or independent");
    cr_expect_eq(parse2("--light-sampling", "maybe", &s, why), OPTIONS_BAD);
    cr_expect_str_eq(why, "--light-sampling maybe: expected on or off");
    cr_expect_eq(parse2("--exposure", "-1", &s, why), OPTIONS_BAD);
    cr_expect_str_eq(why, "--exposure -1: expected a positive number");
    cr_expect_eq(parse2("-o", "x.png", &s, why), OPTIONS_PARSED);
    cr_expect_str_eq(s.value.text, "x.png");
    cr_expect_eq(parse2("--width", NULL, &s, why), OPTIONS_BAD);
    cr_expect_str_eq(why, "--width needs a value");
    cr_expect_eq(parse2("--nope", NULL, &s, why), OPTIONS_BAD);
    cr_expect_str_eq(why, "unknown option '--nope' (try prog --help)");
    cr_expect_eq(parse2("-h", NULL, &s, why), OPTIONS_HELP_ASKED);
    cr_expect_eq(parse2("--stats", NULL, &s, why), OPTIONS_PARSED);
    cr_expect_eq(s.id, OPTION_STATS);
    option_spec fps = {999, "fps", 0, OPTION_NUMBER, "N", 0, 1000, 0, NULL, ""};
    char expected[64];
    option_expected(&fps, expected, sizeof expected);
    cr_expect_str_eq(expected, "a number in (0, 1000]");
    option_spec timeout = {999, "timeout", 0, OPTION_DURATION, "T", 0, 0, 0.1, NULL, ""};
    option_expected(&timeout, expected, sizeof expected);
    cr_expect_str_eq(expected, "a duration of at least 0.1s, such as 30s");
}

/* The help shows each option once, with the ranges of rt.h. */
Test(frontend_options, help_is_generated_from_the_table)
{
    char *text = NULL;
    size_t size = 0;
    FILE *out = open_memstream(&text, &size);
    cr_assert_not_null(out);
    options_print_help(out, table, COUNT);
    fclose(out);
    char range[64];
    snprintf(range, sizeof range, "--width N           image width in pixels, 1..%d",
             RT_MAX_IMAGE_SIDE);
    cr_expect_not_null(strstr(text, range), "%s", text);
    snprintf(range, sizeof range, "--spp N             samples per pixel, 1..%d", RT_MAX_SPP);
    cr_expect_not_null(strstr(text, range), "%s", text);
    snprintf(range, sizeof range, "--threads N         worker threads, 1..%d", RT_MAX_THREADS);
    cr_expect_not_null(strstr(text, range), "%s", text);
    cr_expect_not_null(strstr(text, "  -o, --output FILE       "), "%s", text);
    cr_expect_not_null(strstr(text, "--sampler S         sobol/independent"), "%s", text);
    int lines = 0;
    for (const char *p = text; *p; p++)
        lines += *p == '\n';
    cr_expect_eq(lines, (int)COUNT + 2, "one line per option, two with a second line: %s", text);
    free(text);
}
