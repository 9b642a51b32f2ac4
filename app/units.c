/* units: the numbering of a config's units of work. See units.h. */
#include "app/units.h"

#include <stdio.h>

#include "app/study_table.h"

int units_folds(const cfg *c)
{
    return c->leave_one_out ? c->ntrain : 1;
}

int units_has_baselines(const cfg *c)
{
    return c->study.enabled ? c->study.baselines : c->leave_one_out || c->ntest > 0;
}

static int encodings(const cfg *c)
{
    return c->study.enabled ? c->study.nencodings : 1;
}

static int items(const cfg *c)
{
    return units_has_baselines(c) + c->nmethods;
}

int units_count(const cfg *c)
{
    return c->nmethods ? encodings(c) * units_folds(c) * items(c) : 0;
}

unit units_get(const cfg *c, int i)
{
    int ne = encodings(c), nf = units_folds(c);
    return (unit){ .enc = i / nf % ne, .fold = i % nf,
                   .item = i / (nf * ne) - units_has_baselines(c) };
}

int units_index(const cfg *c, unit u)
{
    return ((u.item + units_has_baselines(c)) * encodings(c) + u.enc) * units_folds(c) + u.fold;
}

void units_describe(const cfg *c, int i, char *buf, size_t cap)
{
    unit u = units_get(c, i);
    const char *what = u.item == UNIT_BASELINES ? "baselines" : c->methods[u.item].id;
    const char *enc = c->study.enabled ? study_table_encoding(c, u.enc) : "";
    const char *sep = *enc ? ", " : "";
    if (c->leave_one_out)
        snprintf(buf, cap, "%s%sfold %d (holding out %s), %s", enc, sep, u.fold + 1,
                 c->train[u.fold].stem, what);
    else
        snprintf(buf, cap, "%s%s%s", enc, sep, what);
}

void units_print(const cfg *c, FILE *f)
{
    char d[256];
    for (int i = 0, n = units_count(c); i < n; i++) {
        units_describe(c, i, d, sizeof d);
        fprintf(f, "%d\t%s\n", i, d);
    }
}
