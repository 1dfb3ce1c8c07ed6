/* test_camera.c — primary rays against the lecture's formula
 * V = (j − W/2 + 0.5, i − H/2 + 0.5, −H/(2 tan(fov/2))), i counted from the
 * bottom row, and the generalised look-at, lens and near-plane (or near-sphere)
 * camera. */
#include <criterion/criterion.h>
#include <string.h>

#include "core/internal/camera.h"
#include "core/internal/sampling.h"

static const rt_camera lecture = {
    .position = {0, 0, 55}, .look_at = {0, 0, 0}, .up = {0, 1, 0}, .fov = 60};

static rt_vec3 lecture_direction(int row, int column, int width, int height, double fov)
{
    int i = height - 1 - row; /* the lecture counts rows from the bottom */
    rt_vec3 v = vec3(column - width / 2.0 + 0.5, i - height / 2.0 + 0.5,
                     -height / (2.0 * tan(fov * M_PI / 360.0)));
    return vec3_scale(v, 1.0 / vec3_norm(v));
}

Test(camera, corners_and_centre_match_the_lecture)
{
    const int width = 512, height = 384;
    const int pixels[][2] = {{0, 0}, {0, width - 1}, {height - 1, 0}, {height - 1, width - 1},
                             {height / 2, width / 2}, {17, 301}};
    for (size_t k = 0; k < sizeof pixels / sizeof *pixels; k++) {
        int row = pixels[k][0], column = pixels[k][1];
        rt_ray r = rt_camera_ray(&lecture, width, height, column + 0.5, row + 0.5, 0.5, 0.5);
        rt_vec3 expected = lecture_direction(row, column, width, height, 60.0);
        cr_expect(vec3_norm(vec3_sub(r.direction, expected)) < 1e-15,
                  "pixel (%d, %d): (%.17g %.17g %.17g)", row, column, r.direction.x,
                  r.direction.y, r.direction.z);
        cr_expect(r.origin.x == 0 && r.origin.y == 0 && r.origin.z == 55);
    }
    /* Row 0 is the top of the picture: its rays point up. */
    cr_expect(rt_camera_ray(&lecture, width, height, 10.5, 0.5, 0.5, 0.5).direction.y > 0);
}

Test(camera, look_at_frame_is_a_rotation_of_the_lecture_camera)
{
    /* Looking along +x from (10, 2, 3) with up +y: the lecture's direction
     * rotated by −90° about y. */
    rt_camera c = {.position = {10, 2, 3}, .look_at = {20, 2, 3}, .up = {0, 1, 0}, .fov = 45};
    rt_ray r = rt_camera_ray(&c, 64, 64, 7.5, 50.5, 0.5, 0.5);
    rt_vec3 v = lecture_direction(50, 7, 64, 64, 45);
    rt_vec3 rotated = vec3(-v.z, v.y, v.x);
    cr_expect(vec3_norm(vec3_sub(r.direction, rotated)) < 1e-15);
}

Test(camera, thin_lens_focuses_on_the_focus_plane)
{
    rt_camera c = lecture;
    c.aperture = 2.0;
    c.focus_distance = 40.0;
    rt_ray pinhole = rt_camera_ray(&lecture, 100, 100, 30.5, 60.5, 0.5, 0.5);
    rt_vec3 focus = vec3_madd(pinhole.origin, pinhole.direction, 40.0 / -pinhole.direction.z);
    for (int k = 0; k < 16; k++) {
        rt_ray r = rt_camera_ray(&c, 100, 100, 30.5, 60.5, (k % 4 + 0.5) / 4, (k / 4 + 0.5) / 4);
        cr_expect(fabs(r.origin.z - 55) < 1e-12, "the lens lies in the camera plane");
        cr_expect(vec3_norm(vec3_sub(r.origin, vec3(0, 0, 55))) <= 2.0 + 1e-12);
        rt_vec3 on_plane = vec3_madd(r.origin, r.direction, (r.origin.z - 15.0) / -r.direction.z);
        cr_expect(vec3_norm(vec3_sub(on_plane, focus)) < 1e-9, "rays meet on the focus plane");
    }
}

Test(camera, near_plane_moves_origins_along_the_view_axis)
{
    rt_camera c = lecture;
    c.near = 140;
    for (int k = 0; k < 4; k++) {
        rt_ray r = rt_camera_ray(&c, 64, 48, 0.5 + 20 * k, 0.5 + 15 * k, 0.5, 0.5);
        rt_ray p = rt_camera_ray(&lecture, 64, 48, 0.5 + 20 * k, 0.5 + 15 * k, 0.5, 0.5);
        cr_expect_float_eq(r.origin.z, 55.0 - 140.0, 1e-12);
        cr_expect(vec3_norm(vec3_sub(r.direction, p.direction)) < 1e-15);
    }
}

Test(camera, near_sphere_moves_origins_along_each_ray)
{
    /* smallpt's camera as GCC compiles it: every ray starts `near` from the
     * lens along itself, on a sphere around the camera; the directions stay
     * those of the pinhole. */
    rt_camera c = lecture;
    c.near = 140;
    c.near_shape = RT_NEAR_SPHERE;
    for (int k = 0; k < 4; k++) {
        rt_ray r = rt_camera_ray(&c, 64, 48, 0.5 + 20 * k, 0.5 + 15 * k, 0.5, 0.5);
        rt_ray p = rt_camera_ray(&lecture, 64, 48, 0.5 + 20 * k, 0.5 + 15 * k, 0.5, 0.5);
        cr_expect_float_eq(vec3_norm(vec3_sub(r.origin, lecture.position)), 140.0, 1e-12);
        cr_expect(vec3_norm(vec3_sub(r.direction, p.direction)) < 1e-15);
        rt_vec3 along = vec3_madd(p.origin, p.direction, 140.0);
        cr_expect(vec3_norm(vec3_sub(r.origin, along)) < 1e-12);
    }
}

Test(camera, near_shape_is_read_and_checked)
{
    const char *good = "{\"camera\": {\"near\": 2, \"near_shape\": \"sphere\"}}";
    const char *bad = "{\"camera\": {\"near\": 2, \"near_shape\": \"cone\"}}";
    const char *wrong_type = "{\"camera\": {\"near_shape\": 1}}";
    rt_scene s;
    rt_error err;
    cr_assert_eq(rt_scene_load_string(&s, good, strlen(good), "good.json", &err), RT_OK, "%s",
                 err.message);
    cr_expect_eq(s.camera.near_shape, RT_NEAR_SPHERE);
    rt_scene_free(&s);
    cr_expect_eq(rt_scene_load_string(&s, bad, strlen(bad), "bad.json", &err), RT_ERR_INVALID);
    cr_expect_str_eq(err.message,
                     "bad.json: camera.near_shape: expected one of \"plane\", \"sphere\", got \"cone\"");
    cr_expect_eq(rt_scene_load_string(&s, wrong_type, strlen(wrong_type), "t.json", &err),
                 RT_ERR_INVALID);
    cr_expect(strstr(err.message, "camera.near_shape: expected one of") != NULL, "%s", err.message);
    /* The default is the plane; an out-of-range value from the API is refused. */
    rt_scene_init(&s);
    cr_expect_eq(s.camera.near_shape, RT_NEAR_PLANE);
    s.camera.near_shape = (rt_near_shape)7;
    cr_expect_eq(rt_scene_validate(&s, "api", &err), RT_ERR_INVALID);
    cr_expect_str_eq(err.message, "api: camera.near_shape: expected RT_NEAR_PLANE or RT_NEAR_SPHERE");
    rt_scene_free(&s);
}
