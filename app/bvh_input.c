/* bvh_input: BVH motions in their declared units, or refused when the
 * cgspeed assumption gives no person's height. See bvh_input.h. */
#include "app/bvh_input.h"

#include <stdio.h>
#include <string.h>

#include "model/bvh.h"

/* The refusal: the height under every unit, the key, the motion's line. */
static int height_err(const cfg *c, const cfg_file *f, double units, mr_err *err)
{
    char others[400] = "";
    size_t n = 0;
    for (int u = BVH_UNIT_CGSPEED + 1; u < BVH_NUNITS && n < sizeof others; u++)
        n += (size_t)snprintf(others + n, sizeof others - n, "%s%.1f cm if %s",
                              n ? ", " : "", units * bvh_unit_cm((bvh_unit)u),
                              bvh_unit_name((bvh_unit)u));
    return mr_err_set(err, MR_ERANGE, f->path, 0,
                      "the skeleton is %.1f cm tall if its units are cgspeed (%s), not the "
                      "%g to %g cm of a person: set [data] bvh_units (%s:%d names the motion)",
                      units * bvh_unit_cm(BVH_UNIT_CGSPEED), others, BVH_INPUT_MIN_CM,
                      BVH_INPUT_MAX_CM, c->path, f->line);
}

int bvh_input_load(const cfg *c, const cfg_file *f, mr_skel **skel, mr_motion *out,
                   mr_err *err)
{
    bvh_unit u = c->bvh_units > 0 ? (bvh_unit)(c->bvh_units - 1) : BVH_UNIT_CGSPEED;
    int ret = bvh_load_ex(f->path, bvh_unit_cm(u), skel, out, err);
    if (ret < 0 || c->bvh_units > 0)
        return ret;
    double h = 0;
    if ((ret = bvh_rest_height(*skel, &h)) < 0)
        ret = mr_err_set(err, ret, f->path, 0, "out of memory");
    else if (!(h * bvh_unit_cm(u) >= BVH_INPUT_MIN_CM && h * bvh_unit_cm(u) <= BVH_INPUT_MAX_CM))
        ret = height_err(c, f, h, err);
    if (ret < 0) {
        motion_free(out);
        skel_destroy(*skel);
        *skel = NULL;
    }
    return ret;
}
