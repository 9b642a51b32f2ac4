/* clock: the one monotonic clock, for the timings the program reports.
 *
 *     double t0 = mr_now_s();  ...  double took = mr_now_s() - t0;
 */
#ifndef MR_CLOCK_H
#define MR_CLOCK_H

/* Seconds on CLOCK_MONOTONIC (an arbitrary origin: only differences mean
 * anything). Never fails. */
double mr_now_s(void);

#endif
