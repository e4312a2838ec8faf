/* The robot board: MiaBot Pro main processor, ATmega64 at 14.7456 MHz. The same file builds the
 * simavr image for an ATmega128 (BOARD_SIMAVR): the two chips have the same USART0/USART1,
 * timers and SPM page size, and simavr has no ATmega64 core.
 *
 *   USART0  115200 8N1 (UBRR 7, exact at 14.7456 MHz) to the Bluetooth module: the host link.
 *           Receive by interrupt into a 64-byte ring; transmit by polling.
 *   USART1  115200 8N1 to the wheel processor (ATmega8): each wheel change is sent as the
 *           MiaBot text command "[=l,r]" followed by '\n'. (Assumption: the wheel processor's own
 *           protocol is not public; this keeps the command readable on a logic analyser and in
 *           drl-avrsim.)
 *   Timer0  CTC at 230400 Hz / 230 = 1001.7 Hz: the millisecond tick (0.17 % fast).
 *   Timer1  free-running at the CPU clock with an overflow count: cycles of one decision.
 *   WDT     2 s hardware watchdog against lock-ups (boot checks both slots' CRC in ~0.3 s).
 *   SPM     page erase and write from the boot section (.bootloader at 0xFC00 word 0x7E00, in
 *           every BOOTSZ setting's boot section; BOOTRST unprogrammed, boot lock bits open).
 *
 * Flash map (ATmega64, 64 KB): application 0x0000-0x47FF (18 KB), slot 0 0x4800-0x9FFF, slot 1
 * 0xA000-0xF7FF (22 KB each, page 0 the slot header), free 0xF800-0xFBFF, boot 0xFC00-0xFFFF. */
#include <avr/boot.h>
#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <avr/wdt.h>
#include <util/atomic.h>

#include "fw/hal.h"
#include "fw/proto_msg.h"

#ifdef BOARD_SIMAVR
#include "avr_mcu_section.h"
AVR_MCU(F_CPU, "atmega128");
#endif

#define SLOT0_ADDR 0x4800u
#define SLOT_BYTES 0x5800u
#define UBRR_115200 7u

static volatile uint8_t rx_buf[64];
static volatile uint8_t rx_head, rx_tail;
static volatile uint32_t ms;
static volatile uint16_t t1_ovf;

ISR(USART0_RX_vect)
{
    uint8_t c = UDR0;
    uint8_t next = (uint8_t)((rx_head + 1u) & 63u);
    if (next != rx_tail) { /* full: drop the byte, the frame CRC will catch it */
        rx_buf[rx_head] = c;
        rx_head = next;
    }
}

ISR(TIMER0_COMP_vect) { ms++; }
ISR(TIMER1_OVF_vect) { t1_ovf++; }

void hal_init(void)
{
    wdt_enable(WDTO_2S);
    UBRR0H = 0;
    UBRR0L = UBRR_115200;
    UCSR0B = (1 << RXEN0) | (1 << TXEN0) | (1 << RXCIE0);
    UCSR0C = (1 << UCSZ01) | (1 << UCSZ00);
    UBRR1H = 0;
    UBRR1L = UBRR_115200;
    UCSR1B = (1 << TXEN1);
    UCSR1C = (1 << UCSZ11) | (1 << UCSZ10);
    TCCR0 = (1 << WGM01) | (1 << CS02); /* CTC, clk/64 (timer0 prescaler code 100) */
    OCR0 = 229;
    TCCR1A = 0;
    TCCR1B = (1 << CS10);
    TIMSK |= (1 << OCIE0) | (1 << TOIE1);
    sei();
}

int hal_uart_getc(void)
{
    if (rx_head == rx_tail)
        return -1;
    uint8_t c = rx_buf[rx_tail];
    rx_tail = (uint8_t)((rx_tail + 1u) & 63u);
    return c;
}

void hal_uart_write(const uint8_t *b, uint16_t n)
{
    while (n--) {
        while (!(UCSR0A & (1 << UDRE0)))
            ;
        UDR0 = *b++;
    }
}

uint32_t hal_millis(void)
{
    uint32_t v;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { v = ms; }
    return v;
}

static void wheel_putc(char c)
{
    while (!(UCSR1A & (1 << UDRE1)))
        ;
    UDR1 = (uint8_t)c;
}

static void wheel_putint(int16_t v)
{
    char d[6];
    uint8_t n = 0;
    uint16_t u = v < 0 ? (uint16_t)(-v) : (uint16_t)v;
    if (v < 0)
        wheel_putc('-');
    do {
        d[n++] = (char)('0' + u % 10u);
        u /= 10u;
    } while (u);
    while (n)
        wheel_putc(d[--n]);
}

void hal_wheels_set(int16_t left, int16_t right)
{
    wheel_putc('[');
    wheel_putc('=');
    wheel_putint(left);
    wheel_putc(',');
    wheel_putint(right);
    wheel_putc(']');
    wheel_putc('\n');
}

void hal_cycles_start(void)
{
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        TCNT1 = 0;
        t1_ovf = 0;
        TIFR = (1 << TOV1);
    }
}

uint32_t hal_cycles_stop(void)
{
    uint16_t lo, hi;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        lo = TCNT1;
        hi = t1_ovf;
        if ((TIFR & (1 << TOV1)) && lo < 0x8000u)
            hi++;
    }
    return ((uint32_t)hi << 16) | lo;
}

fw_addr_t hal_slot_addr(uint8_t slot)
{
    return (fw_addr_t)(SLOT0_ADDR + (slot ? SLOT_BYTES : 0u));
}

uint32_t hal_slot_bytes(void) { return SLOT_BYTES; }

/* Runs from the boot section: the only place SPM may execute. It touches nothing outside it
 * (no calls), and keeps interrupts off while the application section is unreadable. */
BOOTLOADER_SECTION __attribute__((noinline)) static void spm_page(uint16_t addr, const uint8_t *data)
{
    uint8_t sreg = SREG;
    cli();
    eeprom_busy_wait();
    boot_page_erase(addr);
    boot_spm_busy_wait();
    for (uint16_t i = 0; i < SPM_PAGESIZE; i += 2) {
        uint16_t w = (uint16_t)(data[i] | (uint16_t)data[i + 1] << 8);
        boot_page_fill(addr + i, w);
    }
    boot_page_write(addr);
    boot_spm_busy_wait();
    /* RWW re-enable. The chip ignores Z and r1:r0 here; simavr 1.6 treats any SPM that is not
     * an erase or a write as a page-buffer store to Z, so point Z at the first word of the page
     * and give it that word's own value: harmless on both. */
    uint16_t w0 = (uint16_t)(data[0] | (uint16_t)data[1] << 8);
    __asm__ __volatile__("movw r0, %A1\n\t"
                         "sts %0, %2\n\t"
                         "spm\n\t"
                         "clr r1"
                         :
                         : "i"(_SFR_MEM_ADDR(__SPM_REG)), "r"(w0),
                           "r"((uint8_t)(_BV(__COMMON_ASRE) | _BV(SPMEN))), "z"(addr)
                         : "r0");
    boot_spm_busy_wait();
    SREG = sreg;
}

hal_status_t hal_flash_write_page(uint8_t slot, uint16_t page, const uint8_t *data)
{
    if (slot > 1 || (uint32_t)(page + 1u) * HAL_FLASH_PAGE_BYTES > SLOT_BYTES)
        return HAL_ERR_FLASH;
    uint16_t addr = (uint16_t)(hal_slot_addr(slot) + page * HAL_FLASH_PAGE_BYTES);
    wdt_reset();
    spm_page(addr, data);
    for (uint16_t i = 0; i < HAL_FLASH_PAGE_BYTES; i++) /* read back: the write took */
        if (pgm_read_byte(addr + i) != data[i])
            return HAL_ERR_FLASH;
    return HAL_OK;
}

/* With nothing received, idle sleep until the next interrupt: the millisecond tick at the latest,
 * or a received byte (the timers and the USARTs run on). The check and the sleep are one step:
 * SEI takes effect after the next instruction, so a byte that arrives after the check wakes the
 * SLEEP at once. The sleep mode bits keep their reset value, idle. (simavr skips the sleeping
 * cycles instead of simulating them.) */
void hal_idle(void)
{
    wdt_reset();
    cli();
    if (rx_head == rx_tail) {
        sleep_enable();
        sei();
        sleep_cpu();
        sleep_disable();
    }
    sei();
}

uint8_t hal_board_id(void)
{
#ifdef BOARD_SIMAVR
    return PROTO_BOARD_SIMAVR;
#else
    return PROTO_BOARD_ATMEGA64;
#endif
}
