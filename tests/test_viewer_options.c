/* test_viewer_options.c — src/viewer/options.c and viewport.c: rtview's
 * command line, the letterboxed viewport and the HiDPI cursor mapping. */
#include <criterion/criterion.h>
#include <string.h>

#include "viewer/options.h"
#include "viewer/viewport.h"

static int parse(viewer_options *o, char *message, int argc, const char **argv)
{
    return viewer_options_parse(argc, (char **)argv, o, message, 256);
}

Test(viewer_options, defaults_and_values)
{
    viewer_options o;
    char message[256];
    const char *none[] = {"rtview"};
    cr_assert_eq(parse(&o, message, 1, none), VIEWER_EXIT_OK);
    cr_expect_null(o.scene_path);
    cr_expect_str_eq(o.shots_dir, ".");
    cr_expect_eq(o.exposure, 1.0f);
    cr_expect_eq(o.spp, 0);
    cr_expect(!o.stats);
    const char *all[] = {"rtview", "scenes/cornell.json", "--threads", "2", "--spp", "16",
                         "--shots", "/tmp", "--exposure", "2", "--light-step", "2.5", "--fps",
                         "30", "--frames", "100", "--quit-after-shots", "2", "--stats"};
    cr_assert_eq(parse(&o, message, 19, all), VIEWER_EXIT_OK, "%s", message);
    cr_expect_str_eq(o.scene_path, "scenes/cornell.json");
    cr_expect_eq(o.threads, 2);
    cr_expect_eq(o.spp, 16);
    cr_expect_str_eq(o.shots_dir, "/tmp");
    cr_expect_eq(o.exposure, 2.0f);
    cr_expect_eq(o.light_step, 2.5);
    cr_expect_eq(o.fps, 30.0);
    cr_expect_eq(o.frames, 100);
    cr_expect_eq(o.quit_after_shots, 2);
    cr_expect(o.stats);
}

Test(viewer_options, bad_input_is_named)
{
    viewer_options o;
    char message[256];
    const char *spp[] = {"rtview", "--spp", "0"};
    cr_expect_eq(parse(&o, message, 3, spp), VIEWER_EXIT_BAD_INPUT);
    cr_expect_str_eq(message, "rtview: --spp 0: expected an integer in [1, 1048576]");
    const char *unknown[] = {"rtview", "--wat"};
    cr_expect_eq(parse(&o, message, 2, unknown), VIEWER_EXIT_BAD_INPUT);
    cr_expect(strstr(message, "unknown option '--wat'") != NULL, "%s", message);
    const char *missing[] = {"rtview", "--shots"};
    cr_expect_eq(parse(&o, message, 2, missing), VIEWER_EXIT_BAD_INPUT);
    cr_expect(strstr(message, "--shots needs a value") != NULL, "%s", message);
    const char *two[] = {"rtview", "a.json", "b.json"};
    cr_expect_eq(parse(&o, message, 3, two), VIEWER_EXIT_BAD_INPUT);
    cr_expect(strstr(message, "'b.json'") != NULL, "%s", message);
    const char *exposure[] = {"rtview", "--exposure", "-1"};
    cr_expect_eq(parse(&o, message, 3, exposure), VIEWER_EXIT_BAD_INPUT);
    const char *frames[] = {"rtview", "--frames", "0"};
    cr_expect_eq(parse(&o, message, 3, frames), VIEWER_EXIT_BAD_INPUT);
    cr_expect_str_eq(message, "rtview: --frames 0: expected an integer in [1, 1000000000]");
    const char *fps[] = {"rtview", "--fps", "1001"};
    cr_expect_eq(parse(&o, message, 3, fps), VIEWER_EXIT_BAD_INPUT);
    cr_expect_str_eq(message, "rtview: --fps 1001: expected a number in (0, 1000]");
    const char *threads[] = {"rtview", "--threads", "257"};
    cr_expect_eq(parse(&o, message, 3, threads), VIEWER_EXIT_BAD_INPUT);
    cr_expect_str_eq(message, "rtview: --threads 257: expected an integer in [1, 256]");
    const char *help[] = {"rtview", "-h"};
    cr_expect_eq(parse(&o, message, 2, help), VIEWER_EXIT_OK);
    cr_expect(o.help);
}

Test(viewer_viewport, letterbox_keeps_the_aspect_ratio)
{
    viewport v = viewport_fit(512, 512, 800, 600);
    cr_expect(v.x == 100 && v.y == 0 && v.width == 600 && v.height == 600);
    v = viewport_fit(640, 480, 640, 960);
    cr_expect(v.x == 0 && v.y == 240 && v.width == 640 && v.height == 480);
    v = viewport_fit(512, 512, 1024, 1024); /* HiDPI 2×: exact, every pixel 2×2 */
    cr_expect(v.x == 0 && v.y == 0 && v.width == 1024 && v.height == 1024);
    v = viewport_fit(512, 512, 0, 0); /* minimised */
    cr_expect(v.width == 0 && v.height == 0);
    v = viewport_fit(4000, 10, 100, 100); /* never a zero-sized picture */
    cr_expect(v.width == 100 && v.height == 1);
}

Test(viewer_viewport, cursor_maps_through_hidpi_and_letterbox)
{
    double x, y;
    /* 256×256 window on a 512×512 framebuffer (2× HiDPI), 512×512 image. */
    viewport v = viewport_fit(512, 512, 512, 512);
    cr_assert(viewport_cursor_to_image(v, 512, 512, 256, 256, 512, 512, 128.0, 64.0, &x, &y));
    cr_expect_eq(x, 256.0);
    cr_expect_eq(y, 128.0);
    /* Letterboxed: 512×256 image in an 800×600 window, bars top and bottom. */
    v = viewport_fit(512, 256, 800, 600);
    cr_assert(viewport_cursor_to_image(v, 512, 256, 800, 600, 800, 600, 400.0, 100.0, &x, &y));
    cr_expect_eq(x, 256.0);
    cr_expect_eq(y, 0.0);
    cr_expect(!viewport_cursor_to_image(v, 512, 256, 800, 600, 800, 600, 400.0, 50.0, &x, &y),
              "in the bar above the picture");
}
