/* Public access to the Gaussian table of firmware/qeval/gauss.h (tests, tools). */
#include "gauss.h"

uq0_16_t qeval_table_entry(uint16_t i)
{
    return i < QEVAL_TABLE_LEN ? QEVAL_TABLE_RD(i) : 0;
}

uq0_16_t qeval_gauss_uq16(uint32_t z_uq12)
{
    return gauss_uq16(z_uq12);
}
