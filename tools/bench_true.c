/* fbbench-true: the start-up baseline of fbbench --startup, and its launcher.
 *   fbbench-true                    does nothing (the trivial program whose start is the baseline)
 *   fbbench-true --spawn CMD ARG... runs CMD once (fork, exec, wait4; output to /dev/null) and
 *                                   prints "<wall ms> <peak RSS kB> <exit status>"
 * fbbench itself links OpenImageIO (its --write mode compares writers), and a child's peak RSS
 * counts the image it was forked from, so the children are forked from this small program. */
#define _DEFAULT_SOURCE /* wait4 */
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

int main(int argc, char** argv) {
    if (argc < 3 || strcmp(argv[1], "--spawn") != 0) return 0;
    const double start = now_ms();
    const pid_t pid = fork();
    if (pid == 0) {
        const int null = open("/dev/null", O_WRONLY);
        dup2(null, STDOUT_FILENO);
        dup2(null, STDERR_FILENO);
        execv(argv[2], argv + 2);
        _exit(127);
    }
    int status = 0;
    struct rusage usage;
    memset(&usage, 0, sizeof usage);
    if (pid < 0 || wait4(pid, &status, 0, &usage) != pid) return 1;
    const double ms = now_ms() - start;
    printf("%.3f %ld %d\n", ms, usage.ru_maxrss, WIFEXITED(status) ? WEXITSTATUS(status) : 128);
    return 0;
}
