/* ring: converted frames handed from the render thread to an encoder
 * thread, a few in flight.
 *
 *     ring *q = NULL;
 *     if (ring_start(e, width, height, nframes, &q, &err) < 0) goto fail;
 *     for each frame k:
 *         enc_frame *f = ring_next(q, &done);   // waits for a free one
 *         if (!f) break;                        // the encoder failed
 *         enc_convert(e, pixels, f, &err);
 *         ring_push(q);                         // the encoder thread takes it
 *     ring_finish(q, &err);     // waits for the last frame; the encoder's error
 *     ring_destroy(q);          // stops the thread if it still runs
 *
 * The thread calls enc_write_frame on each frame in order, so the frames'
 * producer may only enc_convert (encoder.h: it may run beside enc_write_frame).
 * Ownership: the ring owns its frames; the caller keeps e, which must
 * outlive the ring, and calls enc_finish after ring_finish.
 */
#ifndef MR_RENDER_RING_H
#define MR_RENDER_RING_H

#include "render/encoder.h"
#include "core/err.h"

typedef struct ring ring;

/* Allocates the frames in flight for e's frames of width x height pixels
 * and starts the thread that will encode `total` frames. Returns 0, or
 * MR_ENOMEM (nothing then runs and *out is untouched). */
int ring_start(enc *e, int width, int height, int total, ring **out, mr_err *err);

/* The free frame to convert the next frame into, waiting while every frame
 * is still to be encoded; NULL once the encoder has failed (ring_finish
 * reports why). *done: the frames encoded so far. */
enc_frame *ring_next(ring *q, int *done);

/* Hands the frame ring_next returned to the encoder thread. */
void ring_push(ring *q);

/* Waits for the encoder thread to end (every frame encoded, or a failure).
 * Returns 0, or the encoder's error code with its message copied to err. */
int ring_finish(ring *q, mr_err *err);

/* The encode thread's seconds in the encoder so far (read after
 * ring_finish); 0 for NULL. */
double ring_encode_seconds(const ring *q);

/* Stops the encoder thread if it still runs (frames not yet encoded are
 * dropped) and frees the ring. NULL is a no-op. */
void ring_destroy(ring *q);

#endif
