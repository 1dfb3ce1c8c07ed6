/* smallpt_reference.h — an independent estimator of the image Kevin
 * Beason's smallpt computes (http://www.kevinbeason.com/smallpt/), in linear
 * radiance, that tests/test_smallpt.c compares rt's scenes/smallpt.json with.
 * It shares no code with rt. */
#ifndef RT_TEST_SMALLPT_REFERENCE_H
#define RT_TEST_SMALLPT_REFERENCE_H

#include <stdint.h>

/* Mean and variance of smallpt's estimate for the pixel in column x and row
 * `row` (row 0 = top of the picture) of a width×height image: 2×2
 * sub-pixels of `samples` samples each, as smallpt's main loop, but without
 * its clamp and gamma. variance[c] is the variance of the mean. Deterministic
 * for a given seed. */
void smallpt_pixel(int width, int height, int x, int row, int samples, uint64_t seed,
                   double mean[3], double variance[3]);

/* The camera ray smallpt traces for the image position (sx, sy), in pixels
 * from the left and from the BOTTOM edge (smallpt's own y), of a
 * width×height image: direction d/|d| and origin cam.o + 140·d/|d| (as
 * GCC-compiled smallpt computes Ray(cam.o + d*140, d.norm())). */
void smallpt_camera_ray(int width, int height, double sx, double sy, double origin[3],
                        double direction[3]);

#endif
