/* testutil: scratch folders, file helpers, spawning and waiting for the
 * tests (see testutil.h). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "tests/common/testutil.h"

/* ---- folders and files ---------------------------------------------------- */

const char *tmpdir(void)
{
    static int made;
    const char *t = getenv("MR_TEST_TMP");
    if (!t || !*t)
        t = "out/test-tmp";
    if (!made)
        made = make_dirs(t) == 0;
    return t;
}

char *abs_path(const char *path, char *buf, size_t cap)
{
    char cwd[4096];
    int n;
    if (path[0] == '/')
        n = snprintf(buf, cap, "%s", path);
    else if (getcwd(cwd, sizeof cwd))
        n = snprintf(buf, cap, "%s/%s", cwd, path);
    else
        return NULL;
    return n >= 0 && (size_t)n < cap ? buf : NULL;
}

char *env_path(const char *var, const char *dflt, char *buf, size_t cap)
{
    const char *v = getenv(var);
    return abs_path(v && *v ? v : dflt, buf, cap);
}

char *scratch_dir(const char *name, char *buf, size_t cap)
{
    char rel[4096];
    int n = snprintf(rel, sizeof rel, "%s/%s", tmpdir(), name);
    if (n < 0 || (size_t)n >= sizeof rel || !abs_path(rel, buf, cap))
        return NULL;
    if (remove_tree(buf) != 0 || make_dirs(buf) != 0)
        return NULL;
    return buf;
}

int make_dirs(const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0)
        return S_ISDIR(st.st_mode) ? 0 : -1;
    /* the parent first, then this folder (another process may make it
     * meanwhile: EEXIST is fine) */
    char *parent = strdup(path);
    if (!parent)
        return -1;
    char *slash = strrchr(parent, '/');
    while (slash && slash > parent && slash[1] == 0) { /* trailing '/' */
        *slash = 0;
        slash = strrchr(parent, '/');
    }
    int ret = 0;
    if (slash && slash > parent) {
        *slash = 0;
        ret = make_dirs(parent);
    }
    free(parent);
    if (ret == 0 && mkdir(path, 0777) != 0 && errno != EEXIST)
        ret = -1;
    return ret;
}

int remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return errno == ENOENT ? 0 : -1;
    if (!S_ISDIR(st.st_mode))
        return unlink(path) == 0 ? 0 : -1;
    DIR *d = opendir(path);
    if (!d)
        return -1;
    int ret = 0;
    for (struct dirent *e; (e = readdir(d));) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        size_t n = strlen(path) + strlen(e->d_name) + 2;
        char *child = malloc(n);
        if (!child) {
            ret = -1;
            break;
        }
        snprintf(child, n, "%s/%s", path, e->d_name);
        if (remove_tree(child) != 0)
            ret = -1;
        free(child);
    }
    closedir(d);
    if (ret == 0 && rmdir(path) != 0)
        ret = -1;
    return ret;
}

int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        fail_msg("write_file: cannot create '%s': %s", path, strerror(errno));
    size_t n = strlen(text);
    int ok = fwrite(text, 1, n, f) == n;
    if (fclose(f) != 0 || !ok)
        fail_msg("write_file: cannot write '%s': %s", path, strerror(errno));
}

void *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t n = 0, cap = 0;
    if (len)
        *len = 0;
    if (!f)
        return NULL;
    for (;;) {
        if (cap - n < 4096 + 1) {
            cap = cap ? 2 * cap : 65536;
            char *b = realloc(buf, cap);
            if (!b)
                goto fail;
            buf = b;
        }
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(f))
        goto fail;
    fclose(f);
    buf[n] = 0;
    if (len)
        *len = n;
    return buf;
fail:
    free(buf);
    fclose(f);
    return NULL;
}

char *list_dir(const char *dir)
{
    struct dirent **ents;
    int n = scandir(dir, &ents, NULL, alphasort);
    size_t cap = 64, len = 0;
    char *s = calloc(1, cap);
    for (int i = 0; i < n; i++) {
        size_t l = strlen(ents[i]->d_name);
        if (s && len + l + 2 > cap) {
            cap = 2 * (len + l + 2);
            char *t = realloc(s, cap);
            if (!t)
                free(s);
            s = t;
        }
        if (s) {
            memcpy(s + len, ents[i]->d_name, l);
            len += l;
            s[len++] = '/';
            s[len] = 0;
        }
        free(ents[i]);
    }
    if (n >= 0)
        free(ents);
    if (!s)
        fail_msg("list_dir: out of memory listing '%s'", dir);
    return s;
}

/* ---- running programs ----------------------------------------------------- */

/* argv for execv: prog, then args or the words of argline; NULL-terminated.
 * The words live in *words (one buffer); the caller frees both. */
static char **build_argv(const spawn_desc *d, char **words)
{
    size_t n = 0, cap = 2;
    const char *line = d->argline ? d->argline : "";
    *words = strdup(line);
    for (const char *p = line; *p; p++)
        cap += *p == ' ';
    for (int i = 0; d->args && d->args[i]; i++)
        cap++;
    char **argv = calloc(cap + 1, sizeof *argv);
    if (!argv || !*words)
        fail_msg("spawn: out of memory");
    argv[n++] = (char *)d->prog;
    if (d->args) {
        for (int i = 0; d->args[i]; i++)
            argv[n++] = (char *)d->args[i];
    } else {
        for (char *w = strtok(*words, " "); w; w = strtok(NULL, " "))
            argv[n++] = w;
    }
    argv[n] = NULL;
    return argv;
}

/* Points fd (1 or 2) at path, created or truncated. 0 or -1. */
static int redirect(int fd, const char *path)
{
    int f = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (f < 0)
        return -1;
    int ret = dup2(f, fd) < 0 ? -1 : 0;
    close(f);
    return ret;
}

pid_t spawn(const spawn_desc *d)
{
    char *words;
    char **argv = build_argv(d, &words);
    fflush(NULL); /* nothing buffered is written twice */
    pid_t pid = fork();
    if (pid < 0)
        fail_msg("spawn: fork: %s", strerror(errno));
    if (pid == 0) {
        if (d->cwd && chdir(d->cwd) != 0)
            _exit(126);
        if (d->out && redirect(1, d->out) != 0)
            _exit(126);
        if (d->err && d->out && !strcmp(d->err, d->out)) {
            if (dup2(1, 2) < 0)
                _exit(126);
        } else if (d->err && redirect(2, d->err) != 0) {
            _exit(126);
        }
        for (int i = 0; d->env && d->env[i]; i++)
            putenv((char *)d->env[i]);
        execv(d->prog, argv);
        _exit(127);
    }
    free(argv);
    free(words);
    return pid;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void pause_10ms(void)
{
    struct timespec t = {0, 10 * 1000 * 1000};
    nanosleep(&t, NULL);
}

static int status_of(int st)
{
    return WIFEXITED(st) ? WEXITSTATUS(st) : WAIT_SIGNALED + WTERMSIG(st);
}

int wait_exit(pid_t pid, double timeout_s)
{
    int st;
    pid_t r;
    if (timeout_s <= 0) {
        while ((r = waitpid(pid, &st, 0)) < 0 && errno == EINTR)
            ;
        if (r != pid)
            fail_msg("wait_exit: waitpid(%ld): %s", (long)pid, strerror(errno));
        return status_of(st);
    }
    double deadline = now_s() + timeout_s;
    for (;;) {
        r = waitpid(pid, &st, WNOHANG);
        if (r == pid)
            return status_of(st);
        if (r < 0 && errno != EINTR)
            fail_msg("wait_exit: waitpid(%ld): %s", (long)pid, strerror(errno));
        if (now_s() > deadline)
            break;
        pause_10ms();
    }
    kill(pid, SIGKILL);
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR)
        ;
    return WAIT_TIMEOUT;
}

int spawn_wait(const spawn_desc *d, double timeout_s)
{
    return wait_exit(spawn(d), timeout_s);
}

/* ---- waiting -------------------------------------------------------------- */

int wait_until(int (*cond)(void *arg), void *arg, double timeout_s)
{
    double deadline = now_s() + timeout_s;
    while (now_s() < deadline) {
        if (cond(arg))
            return 1;
        pause_10ms();
    }
    return cond(arg) ? 1 : 0;
}

static int path_appeared(void *path)
{
    return file_exists(path);
}

int wait_for_path(const char *path, double timeout_s)
{
    return wait_until(path_appeared, (void *)path, timeout_s);
}
