/* ring: see ring.h. */
#include "render/ring.h"

#include "core/clock.h"

#include <pthread.h>
#include <stdlib.h>

/* Frames in flight: up to RING_MAX, within RING_BYTES of yuv420p frames,
 * at least 2. x264 (veryfast, slice threads) spends 20-30 ms on every
 * fourth frame it is handed and 4-10 ms on the others (the default
 * example); a ring of 8 lets the render thread run on through the long
 * ones instead of waiting with a core idle (bench_render, four interleaved
 * pairs against a ring of 3: whole / encode alone, medians of the rounds,
 * 93.7-102.2 % against 91.9-94.3 %). */
#define RING_MAX 8
#define RING_BYTES ((size_t)64 << 20)

struct ring {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    enc_frame *buf[RING_MAX];
    int nbuf;             /* frames in the ring, 2 to RING_MAX */
    int head, tail;       /* frames produced / consumed (monotonic) */
    int total, done;      /* done: frames encoded */
    int stop;             /* producer gave up: consumer quits */
    int failed;           /* consumer failed */
    enc *e;
    mr_err err;
    int ret;
    pthread_t th;
    int sync_up, thread_up;
    double encode_s;      /* the encode thread's seconds in enc_write_frame */
};

static void *encode_main(void *arg)
{
    ring *q = arg;
    for (;;) {
        pthread_mutex_lock(&q->mu);
        while (q->tail == q->head && !q->stop && q->tail < q->total)
            pthread_cond_wait(&q->cv, &q->mu);
        if (q->stop || q->tail >= q->total) { pthread_mutex_unlock(&q->mu); break; }
        enc_frame *b = q->buf[q->tail % q->nbuf];
        pthread_mutex_unlock(&q->mu);

        double t0 = mr_now_s();
        int r = enc_write_frame(q->e, b, &q->err);
        double dt = mr_now_s() - t0;

        pthread_mutex_lock(&q->mu);
        if (r < 0) { q->failed = 1; q->ret = r; }
        else { q->tail++; q->done++; q->encode_s += dt; }
        pthread_cond_broadcast(&q->cv);
        pthread_mutex_unlock(&q->mu);
        if (r < 0) break;
    }
    return NULL;
}

int ring_start(enc *e, int width, int height, int total, ring **out, mr_err *err)
{
    int ret;
    ring *q = calloc(1, sizeof *q);
    if (!q) return mr_err_set(err, MR_ENOMEM, NULL, 0, "video: out of memory");
    q->e = e;
    q->total = total;
    size_t fit = RING_BYTES / ((size_t)width * (size_t)height * 3 / 2);
    q->nbuf = fit < 2 ? 2 : fit > RING_MAX ? RING_MAX : (int)fit;
    for (int i = 0; i < q->nbuf; i++)
        if ((ret = enc_frame_alloc(e, &q->buf[i], err)) < 0) goto fail;
    if (pthread_mutex_init(&q->mu, NULL) != 0) { ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "video: mutex"); goto fail; }
    if (pthread_cond_init(&q->cv, NULL) != 0) {
        pthread_mutex_destroy(&q->mu);
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "video: condition variable");
        goto fail;
    }
    q->sync_up = 1;
    if (pthread_create(&q->th, NULL, encode_main, q) != 0) {
        ret = mr_err_set(err, MR_ENOMEM, NULL, 0, "video: cannot start the encoder thread");
        goto fail;
    }
    q->thread_up = 1;
    *out = q;
    return 0;
fail:
    ring_destroy(q);
    return ret;
}

enc_frame *ring_next(ring *q, int *done)
{
    pthread_mutex_lock(&q->mu);
    while (q->head - q->tail >= q->nbuf && !q->failed) pthread_cond_wait(&q->cv, &q->mu);
    int failed = q->failed;
    *done = q->done;
    pthread_mutex_unlock(&q->mu);
    return failed ? NULL : q->buf[q->head % q->nbuf];
}

void ring_push(ring *q)
{
    pthread_mutex_lock(&q->mu);
    q->head++;
    pthread_cond_broadcast(&q->cv);
    pthread_mutex_unlock(&q->mu);
}

int ring_finish(ring *q, mr_err *err)
{
    if (q->thread_up) {
        pthread_join(q->th, NULL);
        q->thread_up = 0;
    }
    if (!q->failed) return 0;
    if (err) *err = q->err;
    return q->ret;
}

double ring_encode_seconds(const ring *q)
{
    return q ? q->encode_s : 0;
}

void ring_destroy(ring *q)
{
    if (!q) return;
    if (q->thread_up) {
        pthread_mutex_lock(&q->mu);
        q->stop = 1;
        pthread_cond_broadcast(&q->cv);
        pthread_mutex_unlock(&q->mu);
        pthread_join(q->th, NULL);
    }
    if (q->sync_up) {
        pthread_mutex_destroy(&q->mu);
        pthread_cond_destroy(&q->cv);
    }
    for (int i = 0; i < RING_MAX; i++) enc_frame_free(&q->buf[i]);
    free(q);
}
