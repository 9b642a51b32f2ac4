/* cfg_ref: the configuration reference in Markdown, generated from the
 * schema (cfg_table.c): `mocaprender --config-reference`, and the block
 * between the config-reference markers in README.md. See cfg.h. */
#include "app/cfg.h"
#include "app/cfg_table.h"

#include <stdio.h>
#include <string.h>

#define WRAP 76 /* prose is wrapped at this many characters */

/* A number as the reference writes it: %g without exponent padding
 * ("1e6", "1e-6"). */
static void fmt_num(char *buf, size_t size, double v)
{
    char tmp[32];
    snprintf(tmp, sizeof tmp, "%g", v);
    size_t o = 0;
    for (const char *s = tmp; *s && o + 1 < size; s++) {
        buf[o++] = *s;
        if (*s == 'e') {
            if (s[1] == '+')
                s++;
            else if (s[1] == '-' && o + 1 < size)
                buf[o++] = *++s;
            while (s[1] == '0' && s[2])
                s++;
        }
    }
    buf[o] = 0;
}

/* Prose: paragraphs ("\n\n" between them) wrapped at WRAP characters
 * (a UTF-8 sequence counts once), a blank line between paragraphs. */
static void write_prose(FILE *f, const char *text)
{
    const char *s = text;
    while (*s) {
        size_t col = 0;
        while (*s && !(s[0] == '\n' && s[1] == '\n')) {
            /* a word, or a `code span` with its spaces: never broken */
            const char *w = s;
            size_t len = 0, chars = 0;
            int in_code = 0;
            while (w[len] && w[len] != '\n' && (w[len] != ' ' || in_code)) {
                in_code ^= w[len] == '`';
                chars += ((unsigned char)w[len] & 0xC0) != 0x80;
                len++;
            }
            if (col && col + 1 + chars > WRAP) {
                fputc('\n', f);
                col = 0;
            } else if (col) {
                fputc(' ', f);
                col++;
            }
            fwrite(w, 1, len, f);
            col += chars;
            s = w + len;
            while (*s == ' ' || (s[0] == '\n' && s[1] != '\n'))
                s++;
        }
        fputc('\n', f);
        if (*s)
            fputc('\n', f);
        while (*s == '\n')
            s++;
    }
}

/* A table cell: '|' escaped; an empty one is "| |". */
static void write_cell(FILE *f, const char *text)
{
    fputc(' ', f);
    for (const char *s = text; *s; s++) {
        if (*s == '|')
            fputc('\\', f);
        fputc(*s, f);
    }
    fputs(*text ? " |" : "|", f);
}

static const char *type_name(const cfg_key *k)
{
    static const char *const names[] = {
        [CFG_V_BOOL] = "boolean", [CFG_V_INT] = "whole number", [CFG_V_NUM] = "number",
        [CFG_V_WORD] = "word", [CFG_V_WORD_STR] = "word", [CFG_V_STRING] = "string",
        [CFG_V_PATH] = "path", [CFG_V_INT_LIST] = "list of whole numbers",
        [CFG_V_NUM_LIST] = "list of numbers", [CFG_V_CUSTOM] = "value",
    };
    return k->type_doc ? k->type_doc : names[k->type];
}

/* The range / values column. */
static void range_text(const cfg_key *k, char *buf, size_t size)
{
    char lo[32], hi[32];
    int whole = k->type == CFG_V_INT || k->type == CFG_V_INT_LIST;
    if (whole) {
        snprintf(lo, sizeof lo, "%d", (int)k->lo);
        snprintf(hi, sizeof hi, "%d", (int)k->hi);
    } else {
        fmt_num(lo, sizeof lo, k->lo);
        fmt_num(hi, sizeof hi, k->hi);
    }
    buf[0] = 0;
    if (k->range_doc) {
        snprintf(buf, size, "%s", k->range_doc);
    } else if (k->type == CFG_V_INT || (k->type == CFG_V_NUM && !(k->flags & CFG_F_LO_OPEN))) {
        snprintf(buf, size, "%s … %s%s", lo, hi, (k->flags & CFG_F_EVEN) ? ", even" : "");
    } else if (k->type == CFG_V_NUM) {
        snprintf(buf, size, "(%s, %s]", lo, hi);
    } else if (k->type == CFG_V_INT_LIST) {
        snprintf(buf, size, "%s … %s, no repeats", lo, hi);
    } else if (k->type == CFG_V_NUM_LIST) {
        snprintf(buf, size, "(0, %s], no repeats", hi);
    } else if (k->words) {
        size_t o = 0;
        for (int i = 0; k->words[i] && o < size; i++)
            o += (size_t)snprintf(buf + o, size - o, "%s`%s`", i ? ", " : "", k->words[i]);
    }
}

static void write_row(FILE *f, const cfg_key *k)
{
    char name[64], type[96], def[160], range[256];
    snprintf(name, sizeof name, "`%s`", k->name);
    snprintf(type, sizeof type, "%s%s", type_name(k), (k->flags & CFG_F_AUTO) ? " or `auto`" : "");
    if (k->def_doc)
        snprintf(def, sizeof def, "%s", k->def_doc);
    else if (k->def)
        snprintf(def, sizeof def, "`%s`", k->def);
    else
        snprintf(def, sizeof def, "none");
    range_text(k, range, sizeof range);
    fputc('|', f);
    write_cell(f, name);
    write_cell(f, type);
    write_cell(f, def);
    write_cell(f, range);
    write_cell(f, k->help);
    fputc('\n', f);
}

static void write_section(FILE *f, const cfg_section *s)
{
    fprintf(f, "### [%s]: %s\n\n", s->name, s->title);
    if (s->intro) {
        write_prose(f, s->intro);
        fputc('\n', f);
    }
    fputs("| key | type | default | range / values | meaning |\n|---|---|---|---|---|\n", f);
    for (int i = 0; i < cfg_nkeys; i++)
        if (cfg_keys[i].scope & s->scope)
            write_row(f, &cfg_keys[i]);
    if (s->notes) {
        fputc('\n', f);
        write_prose(f, s->notes);
    }
}

int cfg_write_reference(FILE *f)
{
    for (int i = 0; i < cfg_nsections; i++) {
        if (i)
            fputc('\n', f);
        write_section(f, &cfg_sections[i]);
    }
    if (fflush(f) != 0 || ferror(f))
        return MR_EIO;
    return 0;
}
