/* metrics: RMS of values and of wrapped angle differences, and joint-position
 * errors (RMS, MPJPE); see metrics.h. */
#include "analysis/metrics.h"
#include "core/angle.h"

#include <math.h>

double metrics_rms(const double *a, const double *b, size_t n)
{
    if (n == 0)
        return 0.0;
    double s = 0.0;
    for (size_t i = 0; i < n; i++) {
        double d = a[i] - b[i];
        s += d * d;
    }
    return sqrt(s / (double)n);
}


double metrics_angle_rms_deg(const double *a, const double *b, size_t n)
{
    if (n == 0)
        return 0.0;
    double s = 0.0;
    for (size_t i = 0; i < n; i++) {
        double d = angle_wrap_deg(a[i] - b[i]);
        s += d * d;
    }
    return sqrt(s / (double)n);
}

void metrics_positions(const double *P, const double *Q, int nframes, int njoints,
                       double *rms, double *mean)
{
    metrics_positions_from(P, Q, nframes, njoints, 0, rms, mean);
}

void metrics_positions_from(const double *P, const double *Q, int nframes, int njoints, int first,
                            double *rms, double *mean)
{
    double s2 = 0.0, s1 = 0.0;
    size_t m = 0;
    if (first < 0)
        first = 0;
    for (int f = 0; f < nframes; f++)
        for (int j = first; j < njoints; j++) {
            size_t i = (size_t)f * (size_t)njoints + (size_t)j;
            double dx = P[3 * i] - Q[3 * i];
            double dy = P[3 * i + 1] - Q[3 * i + 1];
            double dz = P[3 * i + 2] - Q[3 * i + 2];
            double e2 = dx * dx + dy * dy + dz * dz;
            s2 += e2;
            s1 += sqrt(e2);
            m++;
        }
    if (rms)
        *rms = m ? sqrt(s2 / (double)m) : 0.0;
    if (mean)
        *mean = m ? s1 / (double)m : 0.0;
}
