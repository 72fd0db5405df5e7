/* gnuplot runner (plot.h): fork + execvp, so no path is ever parsed by a
 * shell; the PNGs come from gnuplot's pngcairo terminal. Also the output
 * directory and the progress clock. */
#include "plot.h"

#include "cli_args.h"

#include <errno.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

int plot_run_gnuplot(const char *prog, const char *script)
{
    const pid_t pid = fork();
    if (pid < 0) {
        cli_error(prog, "cannot start gnuplot: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        char *const argv[] = {(char *)"gnuplot", (char *)script, NULL};
        execvp("gnuplot", argv);
        _exit(127);
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR) {
            cli_error(prog, "waiting for gnuplot: %s", strerror(errno));
            return -1;
        }
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        cli_error(prog, "gnuplot %s failed (exit %d; is gnuplot-nox installed? `make deps`)", script,
                  WIFEXITED(st) ? WEXITSTATUS(st) : -1);
        return -1;
    }
    return 0;
}

int figures_ensure_dir(const char *d)
{
    if (mkdir(d, 0755) == 0 || errno == EEXIST) {
        struct stat st;
        return (stat(d, &st) == 0 && S_ISDIR(st.st_mode)) ? 0 : -1;
    }
    return -1;
}

int figures_take_dir(const char *prog, int argc, char **argv, int *i, const char **out, const char **tables)
{
    const char *a = argv[*i];
    if (!cli_is_flag(a, "--out") && !cli_is_flag(a, "--tables"))
        return 0;
    const char *v;
    if (cli_take_string(prog, argc, argv, i, &v))
        return -1;
    if (!v[0] || strlen(v) > 3000) {
        cli_error(prog, "%s expects a directory", a);
        return -1;
    }
    if (!strcmp(a, "--out"))
        *out = v;
    else
        *tables = v;
    return 1;
}

int figures_out_ready(const char *prog, const char *out)
{
    if (!out) {
        cli_error(prog, "--out DIR is required (see --help)");
        return CLI_EXIT_USAGE;
    }
    if (figures_ensure_dir(out)) {
        cli_error(prog, "cannot create the directory %s", out);
        return 1;
    }
    return 0;
}
