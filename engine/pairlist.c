#include "pairlist.h"

#include <stdlib.h>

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
          && grow((void **)&pl->f, c, sizeof *pl->f)
          && grow((void **)&pl->nxft, c, sizeof *pl->nxft)
          && grow((void **)&pl->diss, c, sizeof *pl->diss)
          && grow((void **)&pl->overlap, c, sizeof *pl->overlap);
    if (ok && with_history) ok = grow((void **)&pl->u, c, sizeof *pl->u);
    if (!ok) return TB_ENOMEM;
    pl->cap = cap;
    return TB_OK;
}

void tb_pairlist_free(tb_pairlist *pl)
{
    free(pl->i); free(pl->j); free(pl->u); free(pl->f); free(pl->nxft);
    free(pl->diss); free(pl->overlap); free(pl->gstart); free(pl->gpair);
    pl->i = pl->j = NULL; pl->u = pl->f = pl->nxft = NULL;
    pl->diss = pl->overlap = NULL; pl->gstart = pl->gpair = NULL;
    pl->n = pl->cap = pl->gcap = 0;
}
