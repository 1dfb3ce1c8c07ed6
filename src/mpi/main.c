/* main.c — `rt-mpi`: MPI start-up and shut-down around one render job.
 * MPI errors return codes (MPI_ERRORS_RETURN) that link.c turns into one
 * clear message and an aborted job, never a hang or a bare crash. */
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include "rt_mpi.h"

static int world_rank(void)
{
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    return rank;
}

static int ranks_on_this_node(void)
{
    MPI_Comm node;
    int n = 1;
    if (MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node) ==
        MPI_SUCCESS) {
        MPI_Comm_size(node, &n);
        MPI_Comm_free(&node);
    }
    return n;
}

static const char *signal_name(int signal)
{
    return signal == SIGINT ? "SIGINT" : "SIGTERM";
}

/* On the watch thread: the first signal is only counted (the coordinator
 * and the workers poll the count); a second ends the rank at once, which
 * ends the job, unless rank 0 is writing: then the write stops cleanly. */
static void on_interrupt(void *context, int count, int signal)
{
    mpi_interrupt *mi = context;
    if (count < 2)
        return;
    pthread_mutex_lock(&mi->lock);
    bool writing = mi->writing;
    pthread_mutex_unlock(&mi->lock);
    if (!writing) {
        fprintf(stderr, "rt-mpi: rank %d: %s again: aborted, nothing written\n", world_rank(),
                signal_name(signal));
        _exit(128 + signal);
    }
}

static int render(int argc, char **argv)
{
    bool root = world_rank() == 0;
    mpi_options o;
    char why[RT_ERROR_SIZE];
    int parsed = mpi_options_parse(argc, argv, &o, why, sizeof why);
    if (parsed == OPTIONS_HELP) {
        if (root)
            mpi_render_usage(stdout);
        return EXIT_OK;
    }
    int threads = o.threads ? o.threads : rank_default_threads(ranks_on_this_node());
    mpi_link l;
    if (!link_init(&l, o.timeout)) {
        fprintf(stderr, "rt-mpi: rank %d: out of memory\n", world_rank());
        MPI_Abort(MPI_COMM_WORLD, EXIT_FAILURE_RUN);
    }
    render_thread t;
    if (parsed != OPTIONS_OK) {
        /* Reported through the setup like any other bad input. */
        memset(&t, 0, sizeof t);
        t.setup_done = true;
        t.setup_status = parsed;
        text_copy(t.setup_message, sizeof t.setup_message, why);
        pthread_mutex_init(&t.lock, NULL);
        pthread_cond_init(&t.wake, NULL);
    } else if (!render_thread_start(&t, &o, threads)) {
        link_abort(&l, "cannot start the render thread");
    }
    mpi_interrupt mi = {.writing = false};
    pthread_mutex_init(&mi.lock, NULL);
    bool watching = interrupt_watch_start(&mi.watch, on_interrupt, &mi);
    int code = root ? coordinator_run(&l, &o, &t, &mi) : worker_run(&l, &t, &mi);
    if (watching)
        interrupt_watch_stop(&mi.watch);
    pthread_mutex_destroy(&mi.lock);
    render_thread_finish(&t);
    link_drain(&l);
    link_free(&l);
    return code;
}

int main(int argc, char **argv)
{
    /* Blocked before MPI starts its own threads, so that SIGINT and SIGTERM
     * reach only the watch thread (interrupt.h) render() starts. */
    sigset_t interrupts;
    sigemptyset(&interrupts);
    sigaddset(&interrupts, SIGINT);
    sigaddset(&interrupts, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &interrupts, NULL);
    int provided = 0;
    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
        fprintf(stderr, "rt-mpi: MPI_Init_thread failed (is this run by mpirun?)\n");
        return EXIT_FAILURE_RUN;
    }
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    bool root = world_rank() == 0;
    int code;
    if (provided < MPI_THREAD_FUNNELED) {
        if (root)
            fprintf(stderr, "rt-mpi: this MPI library offers no thread support "
                            "(MPI_THREAD_FUNNELED is needed)\n");
        code = EXIT_FAILURE_RUN;
    } else if (argc < 2) {
        if (root)
            mpi_usage(stderr);
        code = EXIT_BAD_INPUT;
    } else if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
               strcmp(argv[1], "help") == 0) {
        if (root)
            mpi_usage(stdout);
        code = EXIT_OK;
    } else if (strcmp(argv[1], "render") == 0) {
        code = render(argc - 1, argv + 1);
    } else {
        if (root)
            fprintf(stderr, "rt-mpi: unknown command '%s' (try rt-mpi --help)\n", argv[1]);
        code = EXIT_BAD_INPUT;
    }
    MPI_Finalize();
    return code;
}
