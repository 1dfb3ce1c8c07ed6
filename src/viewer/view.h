/* view.h — camera edits made by the viewer's controls: fly, orbit, look
 * around, zoom, and where a point lands in the image (picking a light; the
 * lights themselves are light_handle.h's). Pure geometry on the core's
 * plain scene structs, tested without a window. */
#ifndef RT_VIEWER_VIEW_H
#define RT_VIEWER_VIEW_H

#include "../core/rt.h"

#define VIEW_FOV_MIN 1.0
#define VIEW_FOV_MAX 160.0

/* Distance from the camera to what it looks at: the scale of the scene as
 * the user sees it, used for move speeds and the light step. */
double view_distance(const rt_camera *camera);

/* Translates the camera and its look-at point together: `forward` along the
 * view direction, `right` along the image's x axis, `up` along camera->up. */
void view_fly(rt_camera *camera, double forward, double right, double up);

/* Rotates the camera around its look-at point: yaw around camera->up, pitch
 * around the image's x axis (positive = the camera rises). The pitch stops
 * short of the up axis, where the view would flip. */
void view_orbit(rt_camera *camera, double yaw_degrees, double pitch_degrees);

/* Rotates the look-at point around the camera (turning the head). */
void view_look(rt_camera *camera, double yaw_degrees, double pitch_degrees);

/* Scroll zoom: each step narrows the field of view by 10 %, negative steps
 * widen it; the result stays in [VIEW_FOV_MIN, VIEW_FOV_MAX]. */
void view_zoom(rt_camera *camera, double steps);

/* Where the point `p` lands in a width×height image of `camera`, in pixels
 * (x right, y down, as rt_camera_ray). False if it is behind the camera. */
bool view_project(const rt_camera *camera, int width, int height, rt_vec3 p, double *x,
                  double *y);

#endif
