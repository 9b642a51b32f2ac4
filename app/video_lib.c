/* video_lib: the video module, loaded when a run needs it; see video_lib.h. */
#include "app/video_lib.h"

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "render/gl.h"

/* Where the module is, from the folder of the running binary. */
#define VIDEO_LIB_REL "/../lib/mocaprender/video.so"

/* Defined when render/ is linked in statically (the tests, the
 * fault-injection binary: their Makefile rules ask for it); NULL in the
 * program, which loads the module instead. */
#pragma weak video_module_get

static struct {
    pthread_t th;
    int started;                 /* the thread runs or has not been joined */
    int tried;                   /* load() ran */
    int width, height;           /* for the module's GL start-up; 0: none */
    const video_module *mod;     /* loaded */
    mr_err err;                  /* why it could not be loaded */
} L;

static int module_path(char *buf, size_t cap, mr_err *err)
{
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0)
        return mr_err_set(err, MR_EIO, "mocaprender", 0, "cannot find the video module: "
                          "/proc/self/exe does not name the running binary");
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash)
        *slash = '\0';
    if ((size_t)snprintf(buf, cap, "%s%s", exe, VIDEO_LIB_REL) >= cap)
        return mr_err_set(err, MR_EIO, "mocaprender", 0, "cannot find the video module: the "
                          "binary's folder %s is too long a path", exe);
    return 0;
}

/* The module's path into buf, and whether it is there. */
static int find(char *buf, size_t cap, mr_err *err)
{
    int ret = module_path(buf, cap, err);
    if (ret == 0 && access(buf, R_OK) != 0)
        ret = mr_err_set(err, MR_EIO, "mocaprender", 0, "the video module %s is missing: "
                         "build it (make) or reinstall (make install), or set [video] "
                         "enabled = false", buf);
    return ret;
}

static int load(mr_err *err)
{
    L.tried = 1;
    if (video_module_get) { /* linked in */
        L.mod = video_module_get();
        return 0;
    }
    char path[PATH_MAX + sizeof VIDEO_LIB_REL];
    int ret = find(path, sizeof path, err);
    if (ret < 0)
        return ret;
    void *h = dlopen(path, RTLD_LAZY | RTLD_LOCAL);
    if (!h) /* e.g. a library of OSMesa's or FFmpeg's missing, or no room to map them */
        return mr_err_set(err, MR_EIO, "mocaprender", 0, "cannot load the video module: %s",
                          dlerror());
    const video_module *(*get)(void);
    *(void **)&get = dlsym(h, VIDEO_MODULE_SYMBOL); /* POSIX's way round ISO C's cast */
    const video_module *m = get ? get() : NULL;
    if (!m || m->abi != VIDEO_MODULE_ABI || m->desc_size != sizeof(video_desc)) {
        dlclose(h);
        return mr_err_set(err, MR_EIO, "mocaprender", 0, "the video module %s was built from "
                          "other sources than this binary: rebuild both (make) or reinstall "
                          "(make install)", path);
    }
    L.mod = m; /* never closed: OSMesa's LLVM does not unload cleanly */
    return 0;
}

static void *load_main(void *arg)
{
    (void)arg;
    if (load(&L.err) == 0 && L.width > 0)
        L.mod->prepare(L.width, L.height);
    return NULL;
}

int video_lib_start(int width, int height, mr_err *err)
{
    if (L.tried && !L.started && !L.mod) { /* found missing before */
        if (err)
            *err = L.err;
        return MR_EIO;
    }
    if (L.started || L.tried)
        return 0;
    char path[PATH_MAX + sizeof VIDEO_LIB_REL];
    if (!video_module_get && find(path, sizeof path, &L.err) < 0) {
        L.tried = 1; /* missing: said now, before the work whose video it is */
        if (err)
            *err = L.err;
        return MR_EIO;
    }
    L.width = width;
    L.height = height;
    /* The module's first GL start-up sets the environment (gl_preinit):
     * done here, before the thread, so that it runs beside no other. */
    gl_preinit();
    if (pthread_create(&L.th, NULL, load_main, NULL) == 0)
        L.started = 1;
    return 0; /* else video_lib_get loads it */
}

static void join(void)
{
    if (!L.started)
        return;
    pthread_join(L.th, NULL);
    L.started = 0;
}

const video_module *video_lib_get(mr_err *err)
{
    join();
    if (!L.tried) {
        gl_preinit();
        load(&L.err);
    }
    if (!L.mod && err)
        *err = L.err;
    return L.mod;
}

/* While the loading thread runs, L.mod is its to write. */
const video_module *video_lib_loaded(void) { return L.started ? NULL : L.mod; }

void video_lib_finish(void)
{
    join();
    if (L.mod)
        L.mod->prepare_wait();
}
