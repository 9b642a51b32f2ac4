/* angle: see angle.h. */
#include "core/angle.h"

#include <math.h>

double angle_wrap_deg(double d)
{
    if (!isfinite(d))
        return d;
    d = fmod(d, 360.0);          /* (-360, 360) */
    if (d > 180.0)
        d -= 360.0;
    else if (d <= -180.0)
        d += 360.0;
    return d;
}
