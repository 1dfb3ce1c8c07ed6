/* tonemap.c — linear radiance to display values: exposure, clamp, the sRGB
 * transfer curve (IEC 61966-2-1) and rounding to 8 bits. shaders/display.frag
 * is the same curve on the GPU; tests/display checks that the two agree. */
#include <math.h>

#include "../rt.h"

float rt_srgb_encode(float linear)
{
    if (!(linear > 0.0f))
        return 0.0f; /* also maps NaN to black */
    if (linear >= 1.0f)
        return 1.0f;
    return linear <= 0.0031308f ? 12.92f * linear : 1.055f * powf(linear, 1.0f / 2.4f) - 0.055f;
}

uint8_t rt_tonemap_srgb8(float linear, float exposure)
{
    return (uint8_t)(rt_srgb_encode(linear * exposure) * 255.0f + 0.5f);
}
