/* test_viewer_controls.c — src/viewer/controls.c and view.c: keys map to
 * the documented actions, and each action edits the camera, the lights or
 * the exposure by exactly what the controls promise. */
#include <criterion/criterion.h>
#include <math.h>
#include <string.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "core/rt.h"
#include "viewer/controls.h"
#include "viewer/view.h"

static void load_lecture1(rt_scene *scene)
{
    rt_error err;
    const char *json = rt_default_scene_json();
    cr_assert_eq(rt_scene_load_string(scene, json, strlen(json), "lecture1", &err), RT_OK, "%s",
                 err.message);
}

static double distance(rt_vec3 a, rt_vec3 b)
{
    return sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

Test(viewer_controls, keys_map_to_the_documented_actions)
{
    cr_expect_eq(controls_action_for_key(GLFW_KEY_S), ACTION_SCREENSHOT);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_J), ACTION_LIGHT_X_MINUS);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_L), ACTION_LIGHT_X_PLUS);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_I), ACTION_LIGHT_Y_PLUS);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_K), ACTION_LIGHT_Y_MINUS);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_U), ACTION_LIGHT_Z_MINUS);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_O), ACTION_LIGHT_Z_PLUS);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_EQUAL), ACTION_LIGHT_BRIGHTER);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_KP_SUBTRACT), ACTION_LIGHT_DIMMER);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_UP), ACTION_FORWARD);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_E), ACTION_UP);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_Q), ACTION_DOWN);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_R), ACTION_RESTART);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_P), ACTION_PAUSE);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_H), ACTION_HELP);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_ESCAPE), ACTION_QUIT);
    /* S is the screenshot, so no fly key may sit on W/A/D either. */
    cr_expect_eq(controls_action_for_key(GLFW_KEY_W), ACTION_NONE);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_A), ACTION_NONE);
    cr_expect_eq(controls_action_for_key(GLFW_KEY_D), ACTION_NONE);
}

Test(viewer_controls, every_action_has_a_key)
{
    bool bound[ACTION_COUNT] = {false};
    for (int key = GLFW_KEY_SPACE; key <= GLFW_KEY_LAST; key++)
        bound[controls_action_for_key(key)] = true;
    for (int a = ACTION_NONE + 1; a < ACTION_COUNT; a++)
        cr_expect(bound[a], "action %d has no key", a);
    for (int a = ACTION_NONE + 1; a < ACTION_COUNT; a++)
        cr_expect_eq(controls_action_is_held(a), a >= ACTION_FORWARD && a <= ACTION_DOWN);
}

Test(viewer_controls, light_keys_move_the_light_by_one_step)
{
    rt_scene scene;
    load_lecture1(&scene);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 0.0, 1.0f));
    /* 5 % of the camera's distance 55 to its look-at point. */
    cr_assert_float_eq(s.light_step, 2.75, 1e-12);
    cr_expect_eq(viewer_apply(&s, ACTION_LIGHT_X_MINUS), EFFECT_SCENE | EFFECT_LIGHT);
    cr_expect_eq(s.lights[0].position.x, -12.75);
    viewer_apply(&s, ACTION_LIGHT_Y_PLUS);
    viewer_apply(&s, ACTION_LIGHT_Y_PLUS);
    cr_expect_eq(s.lights[0].position.y, 25.5);
    viewer_apply(&s, ACTION_LIGHT_Z_MINUS);
    cr_expect_eq(s.lights[0].position.z, 37.25);
    viewer_apply(&s, ACTION_LIGHT_BRIGHTER);
    cr_expect_eq(s.lights[0].emitted.x, 125000.0);
    viewer_apply(&s, ACTION_LIGHT_DIMMER);
    viewer_apply(&s, ACTION_LIGHT_DIMMER);
    cr_expect_eq(s.lights[0].emitted.y, 80000.0);
    /* The scene itself is the render thread's: the state holds a copy. */
    cr_expect_eq(scene.point_lights[0].position.x, -10.0);
    cr_expect_eq(viewer_apply(&s, ACTION_HOME) & EFFECT_SCENE, EFFECT_SCENE);
    cr_expect_eq(s.lights[0].position.x, -10.0);
    cr_expect_eq(s.lights[0].emitted.z, 1e5);
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, explicit_step_exposure_pause_and_the_rest)
{
    rt_scene scene;
    load_lecture1(&scene);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 4.0, 1.0f));
    viewer_apply(&s, ACTION_LIGHT_X_PLUS);
    cr_expect_eq(s.lights[0].position.x, -6.0);
    cr_expect_eq(viewer_apply(&s, ACTION_EXPOSURE_UP), EFFECT_DISPLAY);
    viewer_apply(&s, ACTION_EXPOSURE_UP);
    cr_expect_float_eq(s.exposure, 2.0f, 1e-6);
    viewer_apply(&s, ACTION_EXPOSURE_DOWN);
    cr_expect_float_eq(s.exposure, 1.41421356f, 1e-6);
    cr_expect_eq(viewer_apply(&s, ACTION_PAUSE), EFFECT_PAUSE);
    cr_expect(s.paused);
    viewer_apply(&s, ACTION_PAUSE);
    cr_expect(!s.paused);
    cr_expect_eq(viewer_apply(&s, ACTION_RESTART), EFFECT_RESTART);
    cr_expect_eq(viewer_apply(&s, ACTION_SCREENSHOT), EFFECT_SCREENSHOT);
    cr_expect_eq(viewer_apply(&s, ACTION_QUIT), EFFECT_QUIT);
    cr_expect_eq(viewer_apply(&s, ACTION_FORWARD), 0u, "held keys go through viewer_fly");
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, light_keys_without_a_light_say_so)
{
    rt_scene scene;
    rt_scene_init(&scene);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 0.0, 1.0f));
    cr_expect_eq(viewer_apply(&s, ACTION_LIGHT_X_PLUS), EFFECT_NO_LIGHT);
    cr_expect_eq(viewer_apply(&s, ACTION_LIGHT_BRIGHTER), EFFECT_NO_LIGHT);
    cr_expect_eq(viewer_apply(&s, ACTION_LIGHT_NEXT), EFFECT_NO_LIGHT);
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, tab_cycles_and_click_picks_the_nearest_light)
{
    rt_scene scene;
    load_lecture1(&scene);
    rt_point_light second = {{10, -5, 20}, {1e4, 1e4, 1e4}};
    cr_assert_eq(rt_scene_add_point_light(&scene, &second), 1);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 0.0, 1.0f));
    viewer_apply(&s, ACTION_LIGHT_NEXT);
    cr_expect_eq(s.selected, 1);
    viewer_apply(&s, ACTION_LIGHT_NEXT);
    cr_expect_eq(s.selected, 0);
    double x, y;
    cr_assert(view_project(&s.camera, 512, 512, second.position, &x, &y));
    cr_expect_eq(viewer_pick_light(&s, 512, 512, x + 3.0, y - 2.0, 10.0), EFFECT_LIGHT);
    cr_expect_eq(s.selected, 1);
    cr_expect_eq(viewer_pick_light(&s, 512, 512, x + 40.0, y, 10.0), 0u);
    cr_expect_eq(s.selected, 1);
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, fly_moves_camera_and_target_together)
{
    rt_scene scene;
    load_lecture1(&scene);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 0.0, 1.0f));
    bool held[ACTION_COUNT] = {false};
    cr_expect_eq(viewer_fly(&s, held, 1.0, false), 0u);
    held[ACTION_FORWARD] = true;
    /* Half the view distance per second: 27.5 units toward −z. */
    cr_expect_eq(viewer_fly(&s, held, 1.0, false), EFFECT_SCENE);
    cr_expect_float_eq(s.camera.position.z, 27.5, 1e-12);
    cr_expect_float_eq(s.camera.look_at.z, -27.5, 1e-12);
    held[ACTION_FORWARD] = false;
    held[ACTION_RIGHT] = held[ACTION_UP] = true;
    viewer_fly(&s, held, 0.5, true); /* Shift: 4×, so 55 units each way */
    cr_expect_float_eq(s.camera.position.x, 55.0, 1e-12);
    cr_expect_float_eq(s.camera.position.y, 55.0, 1e-12);
    cr_expect_float_eq(s.camera.look_at.x, 55.0, 1e-12);
    cr_expect_float_eq(s.camera.position.z, 27.5, 1e-12);
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, orbit_keeps_the_distance_and_turns_the_scene_with_the_mouse)
{
    rt_scene scene;
    load_lecture1(&scene);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 0.0, 1.0f));
    /* 360 px right at 0.25°/px: a quarter turn; grabbing the scene and
     * turning it right carries the camera to its left, −x. */
    viewer_drag(&s, 360.0, 0.0, false);
    cr_expect_float_eq(s.camera.position.x, -55.0, 1e-9);
    cr_expect_float_eq(s.camera.position.z, 0.0, 1e-9);
    cr_expect_float_eq(distance(s.camera.position, s.camera.look_at), 55.0, 1e-9);
    /* A huge vertical drag stops 1° short of the pole. */
    viewer_drag(&s, 0.0, -100000.0, false);
    double elevation = asin(-s.camera.position.y / 55.0) * 180.0 / M_PI;
    cr_expect_float_eq(elevation, 89.0, 1e-6, "elevation %g", elevation);
    cr_expect_float_eq(distance(s.camera.position, s.camera.look_at), 55.0, 1e-9);
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, look_turns_the_target_around_the_camera)
{
    rt_scene scene;
    load_lecture1(&scene);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 0.0, 1.0f));
    viewer_drag(&s, 360.0, 0.0, true); /* look a quarter turn to the right: +x */
    cr_expect_eq(s.camera.position.z, 55.0);
    cr_expect_float_eq(s.camera.look_at.x, 55.0, 1e-9);
    cr_expect_float_eq(s.camera.look_at.z, 55.0, 1e-9);
    viewer_drag(&s, 0.0, -40.0, true); /* mouse up: look up by 10° */
    cr_expect_float_eq(s.camera.look_at.y, 55.0 * sin(10.0 * M_PI / 180.0), 1e-9);
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, scroll_zooms_within_limits)
{
    rt_scene scene;
    load_lecture1(&scene);
    viewer_state s;
    cr_assert(viewer_state_init(&s, &scene, 0.0, 1.0f));
    cr_expect_eq(viewer_scroll(&s, 1.0), EFFECT_SCENE);
    cr_expect_float_eq(s.camera.fov, 54.0, 1e-12);
    viewer_scroll(&s, 1000.0);
    cr_expect_eq(s.camera.fov, VIEW_FOV_MIN);
    cr_expect_eq(viewer_scroll(&s, 1.0), 0u, "no change, no restart");
    viewer_scroll(&s, -1000.0);
    cr_expect_eq(s.camera.fov, VIEW_FOV_MAX);
    viewer_state_free(&s);
    rt_scene_free(&scene);
}

Test(viewer_controls, projection_inverts_the_camera_ray)
{
    rt_camera camera = {.position = {3, -2, 40}, .look_at = {-5, 4, 0}, .up = {0, 1, 0}, .fov = 47};
    double px[] = {0.5, 100.25, 319.5}, py[] = {0.5, 40.75, 239.5};
    for (int i = 0; i < 3; i++) {
        rt_ray ray = rt_camera_ray(&camera, 320, 240, px[i], py[i], 0.5, 0.5);
        rt_vec3 p = {ray.origin.x + 30 * ray.direction.x, ray.origin.y + 30 * ray.direction.y,
                     ray.origin.z + 30 * ray.direction.z};
        double x, y;
        cr_assert(view_project(&camera, 320, 240, p, &x, &y));
        cr_expect_float_eq(x, px[i], 1e-9);
        cr_expect_float_eq(y, py[i], 1e-9);
    }
    double x, y;
    cr_expect(!view_project(&camera, 320, 240, (rt_vec3){3, -2, 50}, &x, &y), "behind");
}
