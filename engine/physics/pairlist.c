#include "pairlist.h"

#include <stdlib.h>
#include <string.h>

#include "pair_contact.h"

static int grow(void **p, size_t count, size_t size)
{
    void *q = realloc(*p, count * size);
    if (!q) return 0;
    *p = q;
    return 1;
}

int tb_pairlist_reserve(tb_pairlist *pl, int64_t cap, int with_history)
{
    if (cap <= pl->cap) return TB_OK;
    size_t c = (size_t)cap;
    int ok = grow((void **)&pl->i, c, sizeof *pl->i)
          && grow((void **)&pl->j, c, sizeof *pl->j)
          && grow((void **)&pl->contact, c, sizeof *pl->contact);
    if (ok && with_history) ok = grow((void **)&pl->u, c, sizeof *pl->u);
    if (ok) ok = grow((void **)&pl->beyond, c, sizeof *pl->beyond);
    /* the result slots are rewritten at every force pass, so they need no
     * copying: a fresh block on a cache-line boundary (a 64-byte slot that
     * straddled two lines would cost two), zeroed so that no slot is ever
     * undefined (a slot is read only where contact[k] says it was written) */
    void *out = NULL;
    if (ok && posix_memalign(&out, 64, c * sizeof *pl->out) != 0) ok = 0;
    if (!ok) return TB_ENOMEM;
    memset(out, 0, c * sizeof *pl->out);
    free(pl->out);
    pl->out = out;
    pl->cap = cap;
    return TB_OK;
}

void tb_pairlist_free(tb_pairlist *pl)
{
    free(pl->i); free(pl->j); free(pl->u); free(pl->contact); free(pl->out);
    free(pl->beyond); free(pl->istart);
    pl->i = pl->j = NULL; pl->u = NULL;
    pl->contact = NULL; pl->out = NULL; pl->beyond = NULL; pl->istart = NULL;
    pl->istart_n = -1;
    pl->n = pl->cap = 0;
}
