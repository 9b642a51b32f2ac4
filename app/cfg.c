/* cfg: the configuration's own helpers, below the files that read it
 * (cfg_load.c, cfg_value.c, cfg_check.c): error reporting while parsing,
 * the arrays the parser grows, lookups, cfg_free and the names of its enums.
 * See cfg.h and cfg_int.h.
 */
#include "app/cfg.h"
#include "app/cfg_int.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "core/vec.h"

int cfg_perr(cfg_pstate *p, int code, int line, const char *fmt, ...)
{
    if (p->code)
        return p->code;
    va_list ap;
    va_start(ap, fmt);
    mr_err_setv(p->err, code, p->name, line, fmt, ap);
    va_end(ap);
    p->code = code;
    p->errline = line;
    return code;
}

int cfg_oom(cfg_pstate *p)
{
    return cfg_perr(p, MR_ENOMEM, 0, "out of memory while reading the configuration");
}

int cfg_append_room(void *pp, int n, size_t size)
{
    int cap = 0; /* what vec_reserve left the last time: 8, then doubling */
    if (n > 0)
        for (cap = 8; cap < n; cap *= 2)
            ;
    return vec_reserve(pp, &cap, n + 1, size);
}

int cfg_seen_line(const cfg_pstate *p, const char *section, const char *key)
{
    for (int i = 0; i < p->nseen; i++)
        if (!strcmp(p->seen[i].section, section) && !strcmp(p->seen[i].key, key))
            return p->seen[i].line;
    return 0;
}

int cfg_find_method(const cfg *c, const char *id)
{
    for (int i = 0; i < c->nmethods; i++)
        if (!strcmp(c->methods[i].id, id))
            return i;
    return -1;
}

void cfg_free(cfg *c)
{
    if (!c)
        return;
    free(c->path);
    free(c->base_dir);
    free(c->skeleton);
    for (int i = 0; i < c->ntrain; i++) {
        free(c->train[i].path);
        free(c->train[i].stem);
        free(c->train[i].skeleton);
    }
    free(c->train);
    for (int i = 0; i < c->ntest; i++) {
        free(c->test[i].path);
        free(c->test[i].stem);
        free(c->test[i].skeleton);
    }
    free(c->test);
    for (int i = 0; i < c->nmethods; i++) {
        free(c->methods[i].id);
        free(c->methods[i].dims);
    }
    free(c->methods);
    free(c->study.sigma_grid);
    free(c->study.neighbors_grid);
    free(c->study.k_grid);
    free(c->study.ridge_grid);
    free(c->study.inducing_grid);
    free(c->study.iterations_grid);
    free(c->out_dir);
    free(c->video.file);
    free(c->video.motion);
    for (int i = 0; i < c->video.npanels; i++) {
        free(c->video.panels[i].amc_path);
        free(c->video.panels[i].asf_path);
    }
    free(c->video.panels);
    free(c->video.preset);
    free(c->video.stills);
    memset(c, 0, sizeof *c);
}

const char *cfg_preimage_name(cfg_preimage p)
{
    switch (p) {
    case CFG_PRE_DEFAULT: return "default";
    case CFG_PRE_KWOK_TSANG: return "kwok_tsang";
    case CFG_PRE_FIXED_POINT: return "fixed_point";
    case CFG_PRE_LEARNED: return "learned";
    case CFG_PRE_BARYCENTRIC: return "barycentric";
    }
    return "?";
}
