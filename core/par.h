/* par: the one thread fan-out: a function run on several threads at once,
 * the calling thread being one of them.
 *
 *     static void work(void *arg, int t, int nt) { ... part t of nt ... }
 *     par_run(threads, work, &ctx);
 *
 * Work is split by the callee, either statically (part t of nt) or
 * dynamically (an atomic counter in arg that each thread draws from). A
 * thread that cannot be started is not an error: its part t runs on the
 * calling thread after the others have been started, so the work done and
 * its split are the same whatever the system allows.
 */
#ifndef MR_PAR_H
#define MR_PAR_H

/* The most threads par_run starts (the machines this runs on have a few
 * cores; more would only add contention). */
#define PAR_MAX_THREADS 8

/* Calls fn(arg, t, nt) for t = 0 .. nt - 1, each on its own thread (t = 0 on
 * the caller's), and returns when all have returned. nt is nthreads clamped
 * to 1 .. PAR_MAX_THREADS. */
void par_run(int nthreads, void (*fn)(void *arg, int t, int nt), void *arg);

#endif
