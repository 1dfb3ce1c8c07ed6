/* render_loop.h — the viewer's render thread. It owns the scene and the
 * renderer; the main thread posts edits (camera, lights) and reads the
 * display buffer, and never waits for a tile:
 *   - an edit cancels the running pass; the thread copies the edit into its
 *     scene, resets the renderer and renders a reduced-resolution preview,
 *     then refines in passes of 1, 1, 2, 4 … samples up to the target;
 *   - every state change bumps a generation number, so the main thread can
 *     tell which edit the picture it uploads already shows;
 *   - with the denoiser on, between two passes it copies the accumulation
 *     into a denoise job when the schedule says so (denoise_schedule.h) and
 *     goes on refining while the denoise thread works (denoise_thread.h);
 *     an edit cancels that job. */
#ifndef RT_VIEWER_RENDER_LOOP_H
#define RT_VIEWER_RENDER_LOOP_H

#include "../core/rt.h"
#include "denoise_thread.h"
#include "light_handle.h"

typedef struct render_loop render_loop;

/* Called from the render thread after each preview or pass (e.g.
 * glfwPostEmptyEvent, to wake a main thread waiting for events). */
typedef void (*render_loop_wake_fn)(void *arg);

typedef struct render_loop_status {
    uint64_t generation;  /* newest edit the display buffer shows */
    uint64_t posted;      /* newest edit posted */
    int spp;              /* samples per pixel accumulated for `generation` */
    int spp_target;
    bool done;            /* spp reached the target (or adaptive stop) */
    bool paused;
    bool busy;            /* a preview or pass is running: the display changes */
    uint64_t updates;     /* bumped after every preview and pass */
    double mrays_per_second;  /* of the current accumulation */
    double refine_seconds;    /* time spent in full passes since the start */
    uint64_t refine_samples;  /* camera samples those passes added */
    double accumulate_seconds; /* time spent on the current accumulation */
    int sphere_resets;         /* edits that moved a sphere light (rt_renderer_reset_spheres) */
    double sphere_reset_seconds; /* their reset time, summed */
    int view_resets;           /* the other edits (rt_renderer_reset_view) */
    double view_reset_seconds;
    int full_resets;           /* edits of the shutter (rt_renderer_reset: the BVH
                                  bounds the objects' motion over it) */
    double full_reset_seconds;
    double relmse;             /* estimated from the halves after the last pass; < 0: none */
    int relmse_standin_spp;    /* its stand-in for the true image: the denoised picture made
                                  at this many spp, 0: the neighbours' mean alone */
    bool denoising;            /* a denoise job is due, runs or waits */
    int denoise_jobs;          /* jobs taken since the start */
} render_loop_status;

/* The halves the error estimate reads (rt_renderer_estimate_relmse). */
#define RENDER_LOOP_ESTIMATE_AOVS (RT_AOV_BIT(RT_AOV_HALF_EVEN) | RT_AOV_BIT(RT_AOV_HALF_ODD))

/* Takes ownership of *scene (freed by render_loop_stop) and starts the
 * thread, which renders the first preview at once, accumulating the
 * feature buffers in `aovs` (RT_AOV_BIT bits: RENDER_LOOP_ESTIMATE_AOVS for
 * the estimate, RT_DENOISE_AOVS to denoise from the start, 0 for none). */
rt_status render_loop_start(rt_scene *scene, int threads, unsigned aovs,
                            render_loop_wake_fn wake, void *wake_arg, render_loop **out,
                            rt_error *err);

/* Stops the thread (cancelling any pass) and frees everything. */
void render_loop_stop(render_loop *loop);

int render_loop_width(const render_loop *loop);
int render_loop_height(const render_loop *loop);

/* Posts a new camera and new lights: light_handles_list of the scene as
 * loaded, edited (at most that many are taken). The thread writes them into
 * its scene; when a sphere light moved it re-places the spheres
 * (rt_renderer_reset_spheres), else it keeps all the geometry
 * (rt_renderer_reset_view). Returns the edit's generation. */
uint64_t render_loop_edit(render_loop *loop, const rt_camera *camera,
                          const light_handle *lights, int light_count);

/* Restarts the accumulation with the current scene; returns its generation. */
uint64_t render_loop_restart(render_loop *loop);

/* Paused: edits still show their preview, but no pass refines them. */
void render_loop_pause(render_loop *loop, bool paused);

/* Turns the denoiser on or off (D). The first time on, it starts the
 * denoise thread (`denoise` NULL: rt_denoise) and, if the feature buffers
 * were not accumulated yet, restarts the accumulation with them (*restarted
 * then gets the edit's generation, else 0). Off only stops taking jobs: the
 * last result stays for the next time on. False, with a message, when out
 * of memory. */
bool render_loop_set_denoise(render_loop *loop, bool on, denoise_fn denoise,
                             uint64_t *restarted, rt_error *err);

/* Never blocks: the newest denoised picture of the newest edit, if newer
 * than *seen (see denoise_thread_take); false without a denoiser. */
bool render_loop_take_denoised(render_loop *loop, float *rgba, denoise_result *result,
                               uint64_t *seen);

/* Also re-sends the cancel for an edit the thread has not picked up yet (a
 * cancel that lands just before a pass starts would otherwise be lost). */
void render_loop_status_get(render_loop *loop, render_loop_status *status);

/* Copies the display buffer (width×height RGBA floats: RGB sums, A counts,
 * row 0 at the top) without ever blocking: returns false, copying nothing,
 * while the thread is between a reset and the end of its preview (the
 * buffer is black then). *generation receives what the copy shows. */
bool render_loop_try_copy(render_loop *loop, float *rgba, uint64_t *generation);

#endif
