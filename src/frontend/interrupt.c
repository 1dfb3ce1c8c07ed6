/* interrupt.c — the sigwait watch thread (interrupt.h). */
#include <stdlib.h>
#include <unistd.h>

#include "interrupt.h"

static void *watch(void *arg)
{
    interrupt_watch *w = arg;
    for (;;) {
        int signal = 0;
        if (sigwait(&w->signals, &signal) != 0)
            continue;
        atomic_store(&w->signal, signal);
        int count = atomic_fetch_add(&w->count, 1) + 1;
        if (w->on_signal)
            w->on_signal(w->context, count, signal);
    }
    return NULL;
}

bool interrupt_watch_start(interrupt_watch *w, interrupt_fn on_signal, void *context)
{
    w->started = false;
    w->on_signal = on_signal;
    w->context = context;
    atomic_init(&w->count, 0);
    atomic_init(&w->signal, 0);
    sigemptyset(&w->signals);
    sigaddset(&w->signals, SIGINT);
    sigaddset(&w->signals, SIGTERM);
    if (pthread_sigmask(SIG_BLOCK, &w->signals, NULL) != 0)
        return false;
    w->started = pthread_create(&w->thread, NULL, watch, w) == 0;
    if (!w->started)
        pthread_sigmask(SIG_UNBLOCK, &w->signals, NULL);
    return w->started;
}

int interrupt_count(interrupt_watch *w)
{
    return atomic_load(&w->count);
}

int interrupt_signal(interrupt_watch *w)
{
    return atomic_load(&w->signal);
}

void interrupt_watch_stop(interrupt_watch *w)
{
    if (!w->started)
        return;
    /* sigwait is a cancellation point, and the thread holds nothing else. */
    pthread_cancel(w->thread);
    pthread_join(w->thread, NULL);
    w->started = false;
    pthread_sigmask(SIG_UNBLOCK, &w->signals, NULL);
}

_Noreturn void interrupt_die(int signal)
{
    struct sigaction dfl = {.sa_handler = SIG_DFL};
    sigemptyset(&dfl.sa_mask);
    sigaction(signal, &dfl, NULL);
    sigset_t one;
    sigemptyset(&one);
    sigaddset(&one, signal);
    pthread_sigmask(SIG_UNBLOCK, &one, NULL);
    raise(signal);
    _exit(128 + signal); /* not reached: the default action ends the process */
}
