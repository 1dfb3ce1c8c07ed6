/* camera.h — the camera's frame, computed once per render. */
#ifndef RT_CAMERA_H
#define RT_CAMERA_H

#include "ray.h"

typedef struct camera_frame {
    rt_vec3 position;
    rt_vec3 right, up, forward; /* orthonormal, right-handed: right × up = −forward */
    double half_width, half_height;
    double image_distance; /* height / (2 tan(fov/2)), the lecture's −V.z */
    double aperture;
    double focus_distance;
    double near;
    bool near_sphere; /* rays start `near` along themselves, not along the view axis */
} camera_frame;

void camera_frame_init(camera_frame *frame, const rt_camera *camera, int width, int height);

/* How far along a primary ray whose direction makes cos_axis with the view
 * axis it starts: on the near plane, or on the near sphere. */
static inline double camera_near_distance(const camera_frame *frame, double cos_axis)
{
    return frame->near_sphere ? frame->near : frame->near / cos_axis;
}

/* (px, py): position on the image in pixels, x to the right, y down from the
 * top edge; (lu, lv) the lens sample. */
rt_ray camera_frame_ray(const camera_frame *frame, double px, double py, double lu, double lv);

#endif
