/* The grid pass: the features of the active grid (the product of every dimension's active
 * cores, qeval_cores), each as (phi, feature index), listed in the work area's feature list
 * before their weights are read. "Front" features (phi >= the pass's split) fill w->ent from
 * the front, the others from the back: the fast path (fast.c) splits at QEVAL_FAST_PHI0, the
 * streaming pass (qeval_eval) puts everything in front and flushes the list into the sums
 * whenever it could overflow. */
#include "internal.h"

#include "mac.h"

/* How a feature's activation is formed, the same in every pass: the dimensions split into a
 * front part A (the first ndims - nb) and a back part B (the last nb, one or two: two when
 * their active cores make at most QEVAL_BLIST pairs), each a chain of rounded uq0.16 products
 * in dimension order, and phi = pA * pB rounded (phi = pB when A is empty). The grid pass lists
 * B's products once, sorted, and runs A as an odometer: each A product then meets B's list
 * from the largest down and stops at the first feature below gmin. */
static uint8_t b_dims(const qeval_policy_t *p, const qeval_work_t *w)
{
    uint8_t nd = p->ndims;
    return nd >= 2 && w->n[nd - 2] * w->n[nd - 1] <= QEVAL_BLIST ? 2 : 1;
}

/* gmin = 0 skips only exact zeros; a partial product below gmin cannot grow back, so the
 * chains stop there too. */
__attribute__((noinline)) uint8_t qeval_grid(const qeval_policy_t *p, qeval_work_t *w,
                                             uint8_t stream)
{
    for (uint8_t i = 0; i < p->nact_total; i++)
        w->num[i] = 0;
    w->den = 0;
    w->nfeat_used = 0;
    w->nfront = 0;
    w->nback = 0;
    uint16_t gmin = p->gmin ? p->gmin : 1, split = stream ? 0 : QEVAL_FAST_PHI0;
    uint8_t nd = p->ndims, nbd = b_dims(p, w), na_dims = (uint8_t)(nd - nbd);

    /* B's list: products over the last nbd dimensions, with their feature-index part */
    uint8_t nb = 0;
    {
        uint8_t d1 = (uint8_t)(nd - 1), d0 = nbd == 2 ? (uint8_t)(nd - 2) : d1;
        uint8_t n0 = nbd == 2 ? w->n[d0] : 1;
        for (uint8_t i = 0; i < n0; i++) {
            uint16_t g0 = nbd == 2 ? w->g[d0][i] : 0;
            uint16_t f0 = nbd == 2 ? (uint16_t)(w->idx[d0][i] * p->dim[d0].stride) : 0;
            for (uint8_t j = 0; j < w->n[d1]; j++) {
                uint16_t pb = nbd == 2 ? qeval_mul_uq16(g0, w->g[d1][j]) : w->g[d1][j];
                if (pb < gmin)
                    continue;
                /* insertion by size, largest first */
                uint8_t at = nb;
                while (at && w->bl[at - 1].phi < pb) {
                    w->bl[at] = w->bl[at - 1];
                    at--;
                }
                w->bl[at].phi = pb;
                w->bl[at].f = (uint16_t)(f0 + w->idx[d1][j]);
                nb++;
            }
        }
    }
    if (!nb)
        return 0;

    /* A's odometer over dimensions 0 .. na_dims - 1 (none: one pass with pa unused) */
    uint8_t ix[POL_MAX_DIMS];
    uint16_t pp[POL_MAX_DIMS], ff[POL_MAX_DIMS];
    uint8_t d = 0, last = (uint8_t)(na_dims - 1u), overflow = 0;
    qeval_row_t row = {w->ent, w->ent + QEVAL_BATCH, 0};
    ix[0] = 0;
    for (;;) {
        uint16_t pa = 0, fa = 0;
        if (na_dims) {
            uint8_t k = ix[d];
            if (k == w->n[d]) {
                if (d == 0)
                    break;
                d--; /* ix[d] already names the next core of the level above */
                continue;
            }
            ix[d] = (uint8_t)(k + 1u);
            uint16_t g = w->g[d][k];
            uint16_t pr = d ? qeval_mul_uq16(pp[d - 1], g) : g;
            if (pr < gmin)
                continue;
            uint16_t f = (uint16_t)((d ? ff[d - 1] : 0) + w->idx[d][k] * p->dim[d].stride);
            if (d < last) {
                pp[d] = pr;
                ff[d] = f;
                d++;
                ix[d] = 0;
                continue;
            }
            pa = pr;
            fa = f;
        }
        if (row.back - row.front < nb) { /* room for the whole list first */
            if (!stream) {
                overflow = 1;
                break;
            }
            w->nfront = (uint8_t)(row.front - w->ent);
            qeval_flush(p, w);
            row.front = w->ent;
            row.back = w->ent + QEVAL_BATCH;
        }
        if (na_dims)
            qeval_row(&row, w->bl, nb, pa, fa, gmin, split);
        else
            qeval_row_c(&row, w->bl, nb, pa, fa, gmin, split, na_dims == 0);
        if (!na_dims)
            break;
    }
    w->nfront = (uint8_t)(row.front - w->ent);
    w->nback = (uint8_t)(w->ent + QEVAL_BATCH - row.back);
    w->den += row.den;
    if (stream)
        qeval_flush(p, w);
    return overflow;
}
