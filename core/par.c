/* par: see par.h. */
#include "core/par.h"

#include <pthread.h>

typedef struct part {
    void (*fn)(void *arg, int t, int nt);
    void *arg;
    int t, nt;
} part;

static void *part_main(void *p)
{
    part *pt = p;
    pt->fn(pt->arg, pt->t, pt->nt);
    return NULL;
}

void par_run(int nthreads, void (*fn)(void *arg, int t, int nt), void *arg)
{
    int nt = nthreads < 1 ? 1 : nthreads > PAR_MAX_THREADS ? PAR_MAX_THREADS : nthreads;
    part parts[PAR_MAX_THREADS];
    pthread_t tid[PAR_MAX_THREADS];
    int started[PAR_MAX_THREADS] = {0};
    for (int t = 0; t < nt; t++)
        parts[t] = (part){fn, arg, t, nt};
    for (int t = 1; t < nt; t++)
        started[t] = pthread_create(&tid[t], NULL, part_main, &parts[t]) == 0;
    fn(arg, 0, nt);
    for (int t = 1; t < nt; t++) {
        if (started[t])
            pthread_join(tid[t], NULL);
        else
            fn(arg, t, nt); /* could not start a thread: its part runs here */
    }
}
