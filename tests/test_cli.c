/* test_cli.c — the real `rt` binary (path in $RT_BIN, set by `make test-unit`)
 * on bad and good input: exit status 2 and a one-line message naming the
 * file and the JSON path for bad input, nothing written (not even a
 * temporary file), status 1 when the output cannot be created, and the
 * output written whole on success. Skipped when RT_BIN is not set. */
#include <criterion/criterion.h>
#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define MAX_ARGS 16
#define OUTPUT_SIZE 8192

typedef struct run_result {
    int status; /* exit status, or −1 if killed by a signal */
    char out[OUTPUT_SIZE], err[OUTPUT_SIZE];
} run_result;

/* Scratch directories: `work` receives the outputs and must hold nothing
 * else, `logs` the child's stdout and stderr. */
static char work[64], logs[64];

static void make_scratch(void)
{
    if (!getenv("RT_BIN"))
        return; /* the test skips itself; nothing to clean up */
    strcpy(work, "/tmp/rt-test-cli-XXXXXX");
    strcpy(logs, "/tmp/rt-test-logs-XXXXXX");
    cr_assert_not_null(mkdtemp(work));
    cr_assert_not_null(mkdtemp(logs));
}

static void remove_tree(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (unlink(path) != 0)
            remove_tree(path);
    }
    closedir(d);
    rmdir(dir);
}

static void remove_scratch(void)
{
    if (!work[0])
        return;
    remove_tree(work);
    remove_tree(logs);
}

static const char *rt_bin(void)
{
    const char *bin = getenv("RT_BIN");
    if (!bin || !*bin)
        cr_skip_test("RT_BIN is not set (run through `make test-unit`)");
    return bin;
}

static void read_log(const char *path, char *out)
{
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(out, 1, OUTPUT_SIZE - 1, f) : 0;
    out[n] = '\0';
    if (f)
        fclose(f);
}

/* Runs $RT_BIN with the NULL-terminated arguments. */
static void run(run_result *r, const char *const *args)
{
    const char *argv[MAX_ARGS + 2] = {rt_bin()};
    int n = 0;
    while (args[n] && n < MAX_ARGS) {
        argv[n + 1] = args[n];
        n++;
    }
    char out_path[128], err_path[128];
    snprintf(out_path, sizeof out_path, "%s/stdout", logs);
    snprintf(err_path, sizeof err_path, "%s/stderr", logs);
    fflush(NULL);
    pid_t pid = fork();
    cr_assert_neq(pid, -1, "fork failed");
    if (pid == 0) {
        int out = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int err = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (out < 0 || err < 0 || dup2(out, 1) < 0 || dup2(err, 2) < 0)
            _exit(127);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    int wstatus;
    cr_assert_eq(waitpid(pid, &wstatus, 0), pid);
    r->status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
    read_log(out_path, r->out);
    read_log(err_path, r->err);
}

/* The names in `work`, space-separated ("" when empty). */
static void list_work(char *names, size_t size)
{
    names[0] = '\0';
    DIR *d = opendir(work);
    cr_assert_not_null(d);
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            size_t used = strlen(names);
            snprintf(names + used, size - used, "%s%s", used ? " " : "", e->d_name);
        }
    closedir(d);
}

static void expect_work_holds(const char *expected, const char *why)
{
    char names[1024];
    list_work(names, sizeof names);
    cr_expect_str_eq(names, expected, "%s: the output directory holds \"%s\", expected \"%s\"",
                     why, names, expected);
}

static bool one_line(const char *text)
{
    const char *newline = strchr(text, '\n');
    return newline && newline[1] == '\0' && newline != text;
}

/* A bad scene: status 2, one line on stderr holding every `needle`, and
 * nothing in the output directory. */
static void expect_bad_scene(const char *scene, const char *const *needles)
{
    char output[128];
    snprintf(output, sizeof output, "%s/out.png", work);
    run_result r;
    run(&r, (const char *const[]){"render", scene, "-o", output, NULL});
    cr_expect_eq(r.status, 2, "%s: exit status %d (stderr: %s)", scene, r.status, r.err);
    cr_expect(one_line(r.err), "%s: stderr is not one line: \"%s\"", scene, r.err);
    for (const char *const *needle = needles; *needle; needle++)
        cr_expect_not_null(strstr(r.err, *needle), "%s: stderr \"%s\" lacks \"%s\"", scene, r.err,
                           *needle);
    cr_expect_str_eq(r.out, "", "%s: stdout not empty", scene);
    expect_work_holds("", scene);
}

Test(cli, bad_scenes_exit_2_and_write_nothing, .init = make_scratch, .fini = remove_scratch)
{
    rt_bin();
    expect_bad_scene("tests/scenes/bad/negative_radius.json",
                     (const char *const[]){"tests/scenes/bad/negative_radius.json: objects[3].radius: "
                                           "expected a positive number, got -2", NULL});
    expect_bad_scene("tests/scenes/bad/unknown_key.json",
                     (const char *const[]){"tests/scenes/bad/unknown_key.json: camera.fvo: "
                                           "unknown key", NULL});
    expect_bad_scene("tests/scenes/bad/fov.json",
                     (const char *const[]){"tests/scenes/bad/fov.json: camera.fov: expected "
                                           "degrees in (0, 180), got 180", NULL});
    expect_bad_scene("tests/scenes/bad/huge_image.json",
                     (const char *const[]){"tests/scenes/bad/huge_image.json: image.width: "
                                           "expected an integer in [1, 16384], got 100000", NULL});
    expect_bad_scene("tests/scenes/bad/truncated.json",
                     (const char *const[]){"tests/scenes/bad/truncated.json:13:3: ",
                                           "ends early", NULL});
    expect_bad_scene("tests/scenes/bad/not_json.json",
                     (const char *const[]){"tests/scenes/bad/not_json.json:1:1: invalid JSON",
                                           NULL});
    expect_bad_scene("tests/scenes/bad/trailing_garbage.json",
                     (const char *const[]){"tests/scenes/bad/trailing_garbage.json:2:1: ",
                                           "text after the end", NULL});
    expect_bad_scene("tests/scenes/bad/empty.json",
                     (const char *const[]){"tests/scenes/bad/empty.json: the file is empty", NULL});
    expect_bad_scene("tests/scenes/bad/no-such-file.json",
                     (const char *const[]){"tests/scenes/bad/no-such-file.json: cannot open",
                                           NULL});
    expect_bad_scene("tests/scenes/bad",
                     (const char *const[]){"tests/scenes/bad: is a directory", NULL});
}

/* A failed render leaves the previous image exactly as it was. */
Test(cli, bad_scene_keeps_the_old_output, .init = make_scratch, .fini = remove_scratch)
{
    rt_bin();
    char output[128];
    snprintf(output, sizeof output, "%s/out.png", work);
    FILE *f = fopen(output, "wb");
    cr_assert_not_null(f);
    fputs("the old image", f);
    fclose(f);
    run_result r;
    run(&r, (const char *const[]){"render", "tests/scenes/bad/negative_radius.json", "-o",
                                  output, NULL});
    cr_expect_eq(r.status, 2);
    expect_work_holds("out.png", "after a bad scene");
    char content[64] = "";
    f = fopen(output, "rb");
    cr_assert_not_null(f);
    content[fread(content, 1, sizeof content - 1, f)] = '\0';
    fclose(f);
    cr_expect_str_eq(content, "the old image");
}

static void expect_bad_options(const char *const *args, const char *needle)
{
    run_result r;
    run(&r, args);
    cr_expect_eq(r.status, 2, "%s %s: exit status %d", args[0], args[1], r.status);
    cr_expect(one_line(r.err), "stderr is not one line: \"%s\"", r.err);
    cr_expect_not_null(strstr(r.err, needle), "stderr \"%s\" lacks \"%s\"", r.err, needle);
    expect_work_holds("", needle);
}

Test(cli, bad_options_exit_2, .init = make_scratch, .fini = remove_scratch)
{
    rt_bin();
    char jpg[128], png[128];
    snprintf(jpg, sizeof jpg, "%s/out.jpg", work);
    snprintf(png, sizeof png, "%s/out.png", work);
    expect_bad_options((const char *const[]){"render", "tests/scenes/tiny.json", "-o", jpg, NULL},
                       "unknown image format");
    expect_bad_options((const char *const[]){"render", "tests/scenes/tiny.json", "-o", png,
                                             "--width", "0", NULL},
                       "--width 0: expected an integer in [1, 16384]");
    expect_bad_options((const char *const[]){"render", "tests/scenes/tiny.json", "-o", png,
                                             "--spp", "many", NULL},
                       "--spp many");
    expect_bad_options((const char *const[]){"render", "tests/scenes/tiny.json", "-o", png,
                                             "--bogus", NULL},
                       "unknown option '--bogus'");
    expect_bad_options((const char *const[]){"frobnicate", NULL}, "unknown command 'frobnicate'");
}

/* The output cannot be created: status 1, one line, nothing left behind. */
Test(cli, output_in_a_missing_directory_exits_1, .init = make_scratch, .fini = remove_scratch)
{
    rt_bin();
    char output[160];
    snprintf(output, sizeof output, "%s/no/such/dir/out.png", work);
    run_result r;
    run(&r, (const char *const[]){"render", "tests/scenes/tiny.json", "-q", "-o", output, NULL});
    cr_expect_eq(r.status, 1, "exit status %d (stderr: %s)", r.status, r.err);
    cr_expect(one_line(r.err), "stderr is not one line: \"%s\"", r.err);
    cr_expect_not_null(strstr(r.err, output), "stderr \"%s\" does not name the output", r.err);
    expect_work_holds("", "a missing directory");
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

Test(cli, good_render_writes_the_file, .init = make_scratch, .fini = remove_scratch)
{
    rt_bin();
    char png[128], pfm[128];
    snprintf(png, sizeof png, "%s/tiny.png", work);
    snprintf(pfm, sizeof pfm, "%s/tiny.pfm", work);
    run_result r;
    run(&r, (const char *const[]){"render", "tests/scenes/tiny.json", "-q", "-o", png, NULL});
    cr_expect_eq(r.status, 0, "exit status %d (stderr: %s)", r.status, r.err);
    expect_work_holds("tiny.png", "after a PNG render");
    FILE *f = fopen(png, "rb");
    cr_assert_not_null(f);
    unsigned char head[24];
    cr_assert_eq(fread(head, 1, sizeof head, f), sizeof head);
    fclose(f);
    cr_expect(memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0, "not a PNG signature");
    /* IHDR: big-endian width and height at bytes 16..23. */
    cr_expect_eq(head[19], 16);
    cr_expect_eq(head[23], 16);

    /* Overrides reach the image; PFM is a 3-line header and raw floats. */
    run(&r, (const char *const[]){"render", "tests/scenes/tiny.json", "-q", "--width", "5",
                                  "--height", "3", "-o", pfm, NULL});
    cr_expect_eq(r.status, 0, "exit status %d (stderr: %s)", r.status, r.err);
    expect_work_holds("tiny.pfm tiny.png", "after a PFM render");
    f = fopen(pfm, "rb");
    cr_assert_not_null(f);
    char header[16] = "";
    cr_assert_eq(fread(header, 1, 12, f), 12);
    fclose(f);
    cr_expect(memcmp(header, "PF\n5 3\n-1.0\n", 12) == 0, "PFM header \"%.12s\"", header);
    cr_expect_eq(file_size(pfm), 12 + 5 * 3 * 3 * 4);

    /* Rendering again replaces the file (rename over it), leaving no temporary. */
    run(&r, (const char *const[]){"render", "tests/scenes/tiny.json", "-q", "--width", "2",
                                  "--height", "2", "-o", pfm, NULL});
    cr_expect_eq(r.status, 0);
    cr_expect_eq(file_size(pfm), 12 + 2 * 2 * 3 * 4);
    expect_work_holds("tiny.pfm tiny.png", "after replacing the PFM");
}

Test(cli, help_exits_0, .init = make_scratch, .fini = remove_scratch)
{
    rt_bin();
    run_result r;
    run(&r, (const char *const[]){"--help", NULL});
    cr_expect_eq(r.status, 0);
    cr_expect_not_null(strstr(r.out, "usage: rt <command>"), "rt --help printed \"%s\"", r.out);
    cr_expect_not_null(strstr(r.out, "render"));
    run(&r, (const char *const[]){"render", "--help", NULL});
    cr_expect_eq(r.status, 0);
    static const char *const options[] = {"usage: rt render", "--output", "--width", "--height",
                                          "--spp", "--threads", "--seed", ".png", ".hdr", ".pfm",
                                          "Exit status", NULL};
    for (const char *const *o = options; *o; o++)
        cr_expect_not_null(strstr(r.out, *o), "rt render --help lacks \"%s\"", *o);
    run(&r, (const char *const[]){NULL});
    cr_expect_eq(r.status, 2, "rt without a command");
}
