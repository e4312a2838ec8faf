/* The AVR program drl-avr-profile builds and drl-avrprof runs: one policy and a list of
 * states baked in (profile_data.h, written by the script), a calibration call of known cost,
 * then one greedy decision (qeval_decide, as the firmware makes it) per state, then sleep with
 * interrupts off, which ends the simulation. Not part of the robot's firmware. */
#include <avr/interrupt.h>
#include <avr/pgmspace.h>
#include <avr/sleep.h>

#include "fw/qeval.h"
#include "profile_data.h" /* PROFILE_POL_LEN, PROFILE_NDIMS, PROFILE_NSTATES, the arrays */

#define PROFILE_CALIB_CYCLES 10000

static qeval_policy_t pol;
static qeval_work_t work;
volatile uint8_t profile_sink;

/* Global, so that the profile finds them by name. */
void profile_calibrate(void);
void profile_open_failed(void);
void profile_decisions(void);

/* Exactly PROFILE_CALIB_CYCLES cycles plus its return: the profiler's check of itself. */
__attribute__((noinline)) void profile_calibrate(void)
{
    __builtin_avr_delay_cycles(PROFILE_CALIB_CYCLES);
}

/* Reached only if the baked policy does not open: shows in the profile, and the script stops. */
__attribute__((noinline)) void profile_open_failed(void) { profile_sink = 0xEE; }

__attribute__((noinline)) void profile_decisions(void)
{
    for (uint16_t i = 0; i < PROFILE_NSTATES; i++) {
        uint32_t bits[PROFILE_NDIMS];
        for (uint8_t d = 0; d < PROFILE_NDIMS; d++)
            bits[d] = pgm_read_dword(&profile_states[(uint32_t)i * PROFILE_NDIMS + d]);
        qeval_result_t r;
        if (qeval_decide(&pol, bits, PROFILE_NDIMS, &work, &r) == QEVAL_OK)
            profile_sink = (uint8_t)(profile_sink ^ r.action[0]);
    }
}

int main(void)
{
    profile_calibrate();
    if (qeval_open(&pol, FW_ADDR_OF(profile_pol), PROFILE_POL_LEN) != QEVAL_OK)
        profile_open_failed();
    else
        profile_decisions();
    cli();
    sleep_enable();
    sleep_cpu();
    for (;;) {
    }
}
