#include "pairlist.h"

#include <stdlib.h>
#include <string.h>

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
          && grow((void **)&pl->contact, c, sizeof *pl->contact)
          && grow((void **)&pl->out, c, sizeof *pl->out);
    if (ok && with_history) ok = grow((void **)&pl->u, c, sizeof *pl->u);
    if (!ok) return TB_ENOMEM;
    /* the gather reads every slot (and selects): no uninitialised bytes */
    memset(pl->out + pl->cap, 0, (c - (size_t)pl->cap) * sizeof *pl->out);
    pl->cap = cap;
    return TB_OK;
}

void tb_pairlist_free(tb_pairlist *pl)
{
    free(pl->i); free(pl->j); free(pl->u); free(pl->contact); free(pl->out);
    free(pl->gstart); free(pl->gpair);
    pl->i = pl->j = NULL; pl->u = NULL;
    pl->contact = NULL; pl->out = NULL; pl->gstart = pl->gpair = NULL;
    pl->n = pl->cap = pl->gcap = 0;
}
