/* interrupt.h — SIGINT and SIGTERM for the front ends, without a signal
 * handler: the signals are blocked in every thread and one watch thread
 * takes them with sigwait, so what a signal starts (cancelling a render,
 * printing, ending the process) runs as ordinary code, not in a handler.
 *
 * Start the watch before any other thread (threads inherit the blocked
 * mask). SIGKILL cannot be caught: see output_file.h for its leftovers. */
#ifndef RT_FRONTEND_INTERRUPT_H
#define RT_FRONTEND_INTERRUPT_H

#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>

/* Called on the watch thread for every signal: `count` is how many have
 * come so far (1 for the first). */
typedef void (*interrupt_fn)(void *context, int count, int signal);

typedef struct interrupt_watch {
    sigset_t signals;
    pthread_t thread;
    bool started;
    atomic_int count;  /* signals taken so far */
    atomic_int signal; /* the last one */
    interrupt_fn on_signal;
    void *context;
} interrupt_watch;

/* Blocks SIGINT and SIGTERM and starts the watch thread. False (signals
 * left as they were) if the thread cannot start. */
bool interrupt_watch_start(interrupt_watch *w, interrupt_fn on_signal, void *context);

/* How many signals have come, and the last one (0 if none). */
int interrupt_count(interrupt_watch *w);
int interrupt_signal(interrupt_watch *w);

/* Stops the watch thread and unblocks the signals; a signal still pending
 * is then delivered with its default action. */
void interrupt_watch_stop(interrupt_watch *w);

/* Ends the process as `signal` does by default (the shell sees 128 +
 * signal, and a script loop stops): the convention for a program that
 * caught SIGINT and finished what it had to do. */
_Noreturn void interrupt_die(int signal);

#endif
