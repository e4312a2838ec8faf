/* AVR inner loops of the Q-evaluator (the interface: mac.h; in C for the host: mac_host.c):
 * the multiply-accumulate kernels, the fast path's bound pass, the grid pass's row loop and the
 * compact policies' grid pass, where nearly all of a greedy decision's cycles go. One
 * multiply-accumulate kernel adds, for G = 1, 3 or 4 adjacent actions of one agent (two go
 * through the one-action kernel twice), the contributions of a list of n >= 1 features:
 *
 *   void qeval_mac_bigG(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, uint16_t base,
 *                       uint8_t m, uint32_t bias);
 *
 *   acc[j] += sum_k floor(ent[k].phi * u / 256) - bias,   u = w ^ 0x8000 = w + 32768 (unsigned)
 *
 * (acc[j] = instead of += when bit 7 of m is set)
 *
 * where w is the int16 weight of action j at flash address base + ent[k].f * m + 2 j (m: bytes
 * per feature, 2 nactions; base: the agent's weights plus 2 x its first action). With u in
 * place of w every product is unsigned (no sign handling), and because 128 phi is an integer,
 * floor(phi u / 256) = floor(phi w / 256) + 128 phi exactly: the caller gives bias = 128
 * sum(phi) (mac_list in fast.c) and gets, bit for bit, floor(phi w / 256) summed.
 * The accumulators wrap modulo 2^32; the true sums fit int32 (qeval.h), so the result is exact.
 *
 * phi = ph 256 + pl, u = uh 256 + ul:  floor(phi u / 256) = ph uh 256 + ph ul + pl uh + hi(pl ul)
 * (the low byte of pl ul is the only part below 2^8).
 *
 * Cycles per multiply-accumulate (lpm 2 x 3, subi 1, mul 2 each):
 *   G = 4: 30 (accumulates straight into the 16 accumulator registers)
 *   G = 1, 3: 27 (a 24-bit temporary, then one 32-bit add)
 * plus 19 per feature and group (phi and index loads, the address f m + base, the loop) and
 * about 70 per call. (Kernels for phi < 256 with two multiplies, 18-19 cycles, were measured
 * too; the fast path reads few small features, and the flash they took is needed.)
 *
 * qeval_bound, qeval_row and qeval_compact_list (further down) have their own notes.
 *
 * Registers (avr-gcc ABI: r2-r17 and r28-r29 are saved here, r1 is cleared on return):
 *   X = entry list, Y = base, Z = weight in flash; r22:r23 = pl:ph, r20:r21 = ul:uh (first
 *   the feature index), r19 = 0, r18 = n, r17 = m, accumulators r2.. (4 bytes each, G = 4
 *   also r24:r25 after the acc pointer is pushed), temporaries r16 (byte 0), r14:r15 (bytes
 *   1-2) for G = 1, 3.
 */

    .section .text.qeval_mac, "ax", @progbits

    /* the call-saved registers a kernel uses (avr-gcc ABI): r2-r9, r28-r29, and r10-r17 unless
     * high = 0 */
    .macro SAVE high=1
    push r2
    push r3
    push r4
    push r5
    push r6
    push r7
    push r8
    push r9
    .if \high
    push r10
    push r11
    push r12
    push r13
    push r14
    push r15
    push r16
    push r17
    .endif
    push r28
    push r29
    .endm

    .macro PROLOGUE
    SAVE
    push r24
    push r25
    movw r26, r22           /* X = entries */
    movw r28, r18           /* Y = base (arguments: acc r24, ent r22, n r20, base r18, m r16,
                             * bias r12:r15) */
    mov r17, r16            /* m */
    mov r18, r20            /* n */
    movw r30, r24           /* Z = acc while loading */
    clr r19
    movw r20, r12           /* bias, until the accumulators have it */
    movw r22, r14
    .endm

    .macro EPILOGUE
    pop r31                 /* Z = acc */
    pop r30
    .endm

    .macro RESTORE high=1
    pop r29
    pop r28
    .if \high
    pop r17
    pop r16
    pop r15
    pop r14
    pop r13
    pop r12
    pop r11
    pop r10
    .endif
    pop r9
    pop r8
    pop r7
    pop r6
    pop r5
    pop r4
    pop r3
    pop r2
    clr r1
    ret
    .endm

    /* one feature's phi and weight address base + f m (16 bits: the policy is in 64 KB) */
    .macro NEXT_FEATURE
    ld r22, X+
    ld r23, X+
    ld r20, X+
    ld r21, X+
    mul r20, r17
    movw r30, r0
    mul r21, r17
    add r31, r0
    add r30, r28
    adc r31, r29
    .endm

    .macro LOAD_U
    lpm r20, Z+
    lpm r21, Z+
    subi r21, 0x80
    .endm

    /* big feature, straight into a0..a3 */
    .macro MAC_BIG_DIRECT a0, a1, a2, a3
    LOAD_U
    mul r23, r21            /* ph uh: bytes 1-2 */
    add \a1, r0
    adc \a2, r1
    adc \a3, r19
    mul r22, r20            /* hi(pl ul): byte 0 */
    add \a0, r1
    adc \a1, r19
    adc \a2, r19
    adc \a3, r19
    mul r22, r21            /* pl uh: bytes 0-1 */
    add \a0, r0
    adc \a1, r1
    adc \a2, r19
    adc \a3, r19
    mul r23, r20            /* ph ul: bytes 0-1 */
    add \a0, r0
    adc \a1, r1
    adc \a2, r19
    adc \a3, r19
    .endm

    /* big feature through the 24-bit temporary r16:r14:r15 (byte 0, 1, 2); the product
     * over 256 is < 2^24, so the temporary cannot overflow */
    .macro MAC_BIG_TEMP a0, a1, a2, a3
    LOAD_U
    mul r23, r21
    movw r14, r0
    mul r22, r20
    mov r16, r1
    mul r22, r21
    add r16, r0
    adc r14, r1
    adc r15, r19
    mul r23, r20
    add r16, r0
    adc r14, r1
    adc r15, r19
    add \a0, r16
    adc \a1, r14
    adc \a2, r15
    adc \a3, r19
    .endm

    .macro LD4 a0, a1, a2, a3
    ld \a0, Z+
    ld \a1, Z+
    ld \a2, Z+
    ld \a3, Z+
    .endm

    .macro CLR4 a0, a1, a2, a3
    clr \a0
    clr \a1
    movw \a2, \a0
    .endm

    .macro SUB_BIAS a0, a1, a2, a3
    sub \a0, r20
    sbc \a1, r21
    sbc \a2, r22
    sbc \a3, r23
    .endm

    .macro ST4 a0, a1, a2, a3
    st Z+, \a0
    st Z+, \a1
    st Z+, \a2
    st Z+, \a3
    .endm

    /* OP on each of the first G accumulators: r2-r5, r6-r9, r10-r13, r14-r15:r24-r25 */
    .macro EACH_ACC g, op
    \op r2, r3, r4, r5
    .if \g >= 2
    \op r6, r7, r8, r9
    .endif
    .if \g >= 3
    \op r10, r11, r12, r13
    .endif
    .if \g == 4
    \op r14, r15, r24, r25
    .endif
    .endm

    /* kernel NAME for G accumulators with the multiply-accumulate macro MAC */
    .macro KERNEL name, g, mac
    .global \name
    .type \name, @function
\name:
    PROLOGUE
    sbrc r17, 7
    rjmp 3f
    EACH_ACC \g, LD4
    rjmp 4f
3:
    EACH_ACC \g, CLR4      /* m's bit 7: acc = the sum, not acc += */
    andi r17, 0x7F
4:
    EACH_ACC \g, SUB_BIAS
1:
    NEXT_FEATURE
    EACH_ACC \g, \mac
    dec r18
    breq 2f
    rjmp 1b
2:
    EPILOGUE
    EACH_ACC \g, ST4
    RESTORE
    .size \name, . - \name
    .endm

    KERNEL qeval_mac_big4, 4, MAC_BIG_DIRECT
    KERNEL qeval_mac_big3, 3, MAC_BIG_TEMP
    KERNEL qeval_mac_big1, 1, MAC_BIG_TEMP

    /* void qeval_mac_agent(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, uint16_t w,
     *                      uint8_t na, uint32_t bias): every action of one agent through the
     * kernels (mac.h has the groups). The kernels keep r2-r17, so the loop's state stays in
     * r2-r10 across their calls and m (r16) and bias (r12:r15) are their arguments throughout.
     * r2 = actions left, r4:r5 = acc, r6:r7 = the group's weights, r8:r9 = ent, r10 = n, r17
     * the group's size. */
    .global qeval_mac_agent
    .type qeval_mac_agent, @function
qeval_mac_agent:
    SAVE
    mov r17, r16
    andi r17, 0x7F
    mov r2, r17             /* na */
    lsl r17                 /* m = 2 na */
    sbrc r16, 7
    ori r17, 0x80           /* acc = (set) for the kernels */
    mov r16, r17
    movw r4, r24
    movw r6, r18
    movw r8, r22
    mov r10, r20
1:
    movw r24, r4
    movw r22, r8
    mov r20, r10
    movw r18, r6
    mov r17, r2             /* actions left (r17: free here, the kernels keep it) */
    cpi r17, 7
    brsh 4f
    cpi r17, 4
    breq 4f
    cpi r17, 3
    brsh 3f
    call qeval_mac_big1
    ldi r17, 1
    rjmp 5f
3:
    call qeval_mac_big3
    ldi r17, 3
    rjmp 5f
4:
    call qeval_mac_big4
    ldi r17, 4
5:
    sub r2, r17             /* actions left */
    mov r0, r17
    lsl r0
    add r6, r0              /* weights += 2 g */
    adc r7, r1              /* r1 = 0 after a kernel */
    lsl r0
    add r4, r0              /* acc += 4 g */
    adc r5, r1
    tst r2
    brne 1b
    RESTORE
    .size qeval_mac_agent, . - qeval_mac_agent

    /* a0..a3 += phi (s + 1), s = the byte at Z (read into register S), phi in r23:r22 */
    .macro BOUND_TERM a0, a1, a2, a3, s
    lpm \s, Z
    mul r22, \s            /* pl s */
    add \a0, r0
    adc \a1, r1
    adc \a2, r19
    adc \a3, r19
    mul r23, \s            /* ph s */
    add \a1, r0
    adc \a2, r1
    adc \a3, r19
    add \a0, r22           /* + phi */
    adc \a1, r23
    adc \a2, r19
    adc \a3, r19
    .endm

    /* The bound pass of the fast path (fast.c, qeval_eval_fast), over the spread tables:
     * void qeval_bound(uint32_t acc[2], const qeval_ent_t *ent, uint8_t n, uint16_t hi0,
     *                  uint16_t hi1):
     * acc[i] = sum_k phi (s + 1), s = the byte at hi_i + 2 f (hi_i = the high bytes of a
     * uint16 table: s + 1 > entry / 256), so acc[i] >= sum_k phi entry / 256; two agents in
     * one pass, or one (hi1 = 0: acc[1] = 0). 36 cycles per feature for one, 58 for both. */
    .global qeval_bound
    .type qeval_bound, @function
qeval_bound:
    SAVE 0
    push r10
    push r11
    push r24
    push r25
    movw r26, r22           /* X = entries */
    movw r28, r18           /* Y = hi0 */
    movw r10, r16           /* hi1 */
    mov r18, r20            /* n */
    mov r25, r16
    or r25, r17             /* 0: one table */
    clr r19
    clr r2                  /* the sums start at 0 */
    clr r3
    movw r4, r2
    movw r6, r2
    movw r8, r2
1:
    ld r22, X+              /* phi */
    ld r23, X+
    ld r20, X+              /* 2 f */
    ld r21, X+
    lsl r20
    rol r21
    movw r30, r20
    add r30, r28
    adc r31, r29
    BOUND_TERM r2, r3, r4, r5, r24
    tst r25
    breq 2f
    movw r30, r20
    add r30, r10
    adc r31, r11
    BOUND_TERM r6, r7, r8, r9, r24
2:
    dec r18
    brne 1b
    EPILOGUE
    ST4 r2, r3, r4, r5
    ST4 r6, r7, r8, r9
    pop r11
    pop r10
    RESTORE 0
    .size qeval_bound, . - qeval_bound


/* void qeval_row(qeval_row_t *r, const qeval_ent_t *bl, uint8_t nb, uint16_t pa, uint16_t fa,
 *                uint16_t gmin, uint16_t split):
 * the grid pass's inner loop (grid.c, qeval_grid): over the B list bl (largest phi first) for
 * one A product pa with feature-index part fa, phi = (pa * bl[j].phi + 2^15) >> 16 (mul_uq16)
 * until the first phi < gmin; each feature, as (phi, fa + bl[j].f), goes to r->front++ if
 * phi >= split, else to --r->back, and its phi into r->den. nb >= 1. About 47 cycles per
 * feature. qeval_row_t is {qeval_ent_t *front, *back; uint32_t den}.
 * Registers: X = bl, Z = front, Y = back, r2:r5 = den, r25 = count, r18:r19 = pa,
 * r16:r17 = fa, r14:r15 = gmin, r12:r13 = split (read only), r20:r23 = entry, r6:r7 = phi,
 * r8 = product byte 1, r9 = 0. */
    .section .text.qeval_row, "ax", @progbits
    .global qeval_row
    .type qeval_row, @function
qeval_row:
    SAVE 0                  /* r10-r17 are only read */
    push r24                /* r, for the write-back */
    push r25
    movw r26, r22           /* X = bl */
    mov r22, r20            /* count */
    movw r30, r24           /* Z = r: front, back, den */
    ld r20, Z+
    ld r21, Z+
    ld r28, Z+
    ld r29, Z+
    ld r2, Z+
    ld r3, Z+
    ld r4, Z+
    ld r5, Z+
    movw r30, r20           /* Z = front */
    mov r25, r22
    clr r9
1:
    ld r20, X+              /* bl[j].phi */
    ld r21, X+
    ld r22, X+              /* bl[j].f */
    ld r23, X+
    mul r19, r21
    movw r6, r0
    mul r18, r20
    mov r8, r1
    mul r18, r21
    add r8, r0
    adc r6, r1
    adc r7, r9
    mul r19, r20
    add r8, r0
    adc r6, r1
    adc r7, r9
    lsl r8                  /* round by bit 15 */
    adc r6, r9
    adc r7, r9
    cp r6, r14
    cpc r7, r15
    brlo 9f                 /* below gmin: so is the rest of the list */
    add r2, r6
    adc r3, r7
    adc r4, r9
    adc r5, r9
    add r22, r16
    adc r23, r17
    cp r6, r12
    cpc r7, r13
    brlo 2f
    st Z+, r6
    st Z+, r7
    st Z+, r22
    st Z+, r23
    rjmp 3f
2:
    st -Y, r23
    st -Y, r22
    st -Y, r7
    st -Y, r6
3:
    dec r25
    brne 1b
9:
    pop r27                 /* X = r */
    pop r26
    st X+, r30
    st X+, r31
    st X+, r28
    st X+, r29
    st X+, r2
    st X+, r3
    st X+, r4
    st X+, r5
    RESTORE 0
    .size qeval_row, . - qeval_row

/* uint8_t qeval_compact_list(qeval_work_t *w, const qeval_dim_t *dim, uint16_t gmin,
 *                            uint16_t split): the grid pass of a compact policy of four
 * dimensions (mac.h has the contract). The offsets below are qeval_work_t's and qeval_dim_t's
 * on the AVR (fast.c checks them). The core lists are built in a loop over the dimensions, with
 * the four strides and core counts shifted down a register per dimension; then the pair
 * loop (cross, below) three times: dimensions 0 x 1 into A, 2 x 3 into B (split 0, so nothing
 * goes back and Y keeps w), and A x B into the feature list. */
    .equ W_NFRONT, 1020
    .equ W_BL, 1022
    .equ W_N, 1278
    .equ W_IDX, 1282
    .equ W_G, 1346
    .equ W_DEN, 1730
    .equ D_STRIDE, 2          /* qeval_dim_t: stride, and the size of one */
    .equ D_SIZE, 6

    /* Z = w (in r24:r25 / Y) + off */
    .macro PTR lo, hi, base_lo, base_hi, off
    movw \lo, \base_lo
    subi \lo, lo8(-(\off))
    sbci \hi, hi8(-(\off))
    .endm

    .section .text.qeval_compact_list, "ax", @progbits
    .global qeval_compact_list
    .type qeval_compact_list, @function
qeval_compact_list:
    SAVE
    push r24                /* w, for the end */
    push r25
    push r18                /* split, for the last pair loop */
    push r19
    movw r14, r20           /* gmin */
    /* the strides into r2:r3 .. r8:r9, the core counts into r10 .. r13 (each 1..8) */
    movw r30, r22
    ldd r2, Z + D_STRIDE
    ldd r3, Z + D_STRIDE + 1
    ldd r4, Z + D_SIZE + D_STRIDE
    ldd r5, Z + D_SIZE + D_STRIDE + 1
    ldd r6, Z + 2 * D_SIZE + D_STRIDE
    ldd r7, Z + 2 * D_SIZE + D_STRIDE + 1
    ldd r8, Z + 3 * D_SIZE + D_STRIDE
    ldd r9, Z + 3 * D_SIZE + D_STRIDE + 1
    PTR r30, r31, r24, r24, W_N
    ld r10, Z+
    ld r11, Z+
    ld r12, Z+
    ld r13, Z+              /* Z = w + W_IDX now */
    mov r16, r10            /* every count below 8 (qeval_cores leaves none at 0) */
    or r16, r11
    or r16, r12
    or r16, r13
    andi r16, 0xF8
    brne 88f
    mul r10, r11
    mov r16, r0
    mul r12, r13
    mov r17, r0
    clr r1
    cpi r16, 17
    brsh 88f
    cpi r17, 17
    brlo 6f
88:
    rjmp 90f                /* out of a branch's reach */
6:
    /* core lists: dimension d at w->bl + 8 d, (g, idx * stride) */
    movw r28, r30           /* Y = idx[0] */
    PTR r30, r31, r24, r24, W_G
    PTR r26, r27, r24, r24, W_BL
    ldi r19, 4
3:
    mov r23, r10
4:
    ld r20, Z+              /* g */
    ld r21, Z+
    ld r22, Y+              /* idx */
    mul r22, r2
    movw r16, r0
    mul r22, r3
    add r17, r0
    st X+, r20
    st X+, r21
    st X+, r16
    st X+, r17
    dec r23
    brne 4b
    clr r1
    /* the next dimension's rows: idx + 16, g + 32, bl + 8 entries */
    sub r28, r10
    sbc r29, r1
    adiw r28, 16
    mov r0, r10
    lsl r0
    sub r30, r0
    sbc r31, r1
    adiw r30, 32
    lsl r0
    sub r26, r0
    sbc r27, r1
    adiw r26, 32
    movw r2, r4             /* shift the strides and counts down */
    movw r4, r6
    movw r6, r8
    mov r10, r11
    mov r11, r12
    mov r12, r13
    dec r19
    brne 3b
    clr r1
    clr r9
    clr r12                 /* split 0: the pair lists */
    clr r13
    /* A = dims 0 x 1 at w->bl + 32 */
    movw r28, r24           /* Y = w */
    PTR r30, r31, r28, r28, W_N
    ld r18, Z+
    ld r19, Z+
    PTR r26, r27, r28, r28, W_BL
    PTR r20, r21, r28, r28, W_BL + 32
    movw r10, r20
    PTR r30, r31, r28, r28, W_BL + 128
    rcall cross
    mov r16, r28
    subi r16, lo8(-(W_BL + 128))
    sub r30, r16
    lsr r30
    lsr r30
    push r30                /* na */
    /* B = dims 2 x 3 at w->bl + 48 */
    PTR r30, r31, r28, r28, W_N + 2
    ld r18, Z+
    ld r19, Z+
    PTR r26, r27, r28, r28, W_BL + 64
    PTR r20, r21, r28, r28, W_BL + 96
    movw r10, r20
    PTR r30, r31, r28, r28, W_BL + 192
    rcall cross
    mov r16, r28
    subi r16, lo8(-(W_BL + 192))
    sub r30, r16
    lsr r30
    lsr r30
    mov r19, r30            /* nb */
    pop r18                 /* na */
    mul r18, r19
    tst r1
    brne 90f                /* 256 features */
    /* A x B into the feature list: front (phi >= split) from w->ent, back from w->ent +
     * QEVAL_BATCH */
    clr r2
    clr r3
    movw r4, r2
    pop r13                 /* split */
    pop r12
    PTR r26, r27, r28, r28, W_BL + 128
    PTR r20, r21, r28, r28, W_BL + 192
    movw r10, r20
    movw r30, r28           /* front = w->ent */
    subi r28, lo8(-(W_NFRONT))
    sbci r29, hi8(-(W_NFRONT))  /* back = w->ent + QEVAL_BATCH */
    tst r18
    breq 5f
    tst r19
    breq 5f
    rcall cross
5:
    clr r1
    pop r27                 /* X = w */
    pop r26
    /* nfront = (front - w) / 4, nback = (w + 1020 - back) / 4 = 255 - (back - w) / 4 */
    sub r30, r26
    sbc r31, r27
    lsr r31
    ror r30
    lsr r31
    ror r30
    movw r20, r28
    sub r20, r26
    sbc r21, r27
    lsr r21
    ror r20
    lsr r21
    ror r20
    com r20
    movw r28, r26
    subi r28, lo8(-(W_NFRONT))
    sbci r29, hi8(-(W_NFRONT))
    st Y+, r30              /* nfront */
    st Y+, r20              /* nback */
    PTR r28, r29, r26, r26, W_DEN
    st Y+, r2               /* den */
    st Y+, r3
    st Y+, r4
    st Y+, r5
    st Y+, r1               /* nfeat_used = 0 */
    st Y+, r1
    clr r24
    rjmp 91f
90:
    clr r1
    pop r0                  /* split */
    pop r0
    pop r25
    pop r24
    ldi r24, 1
91:
    RESTORE

/* The pair loop of qeval_compact_list: every x (X, r18 >= 1 of them) with every y (r10:r11,
 * r19 >= 1), phi = (x.phi y.phi + 2^15) >> 16, skipped below gmin (r14:r15), else (phi,
 * x.f + y.f) to Z+ if phi >= split (r12:r13), else to -Y, and phi into r2:r5. r9 = 0.
 * Clobbers r0, r1 (not cleared), r6-r8, r16-r18, r20-r25, X. About 50 cycles a pair. */
cross:
1:
    ld r24, X+              /* x.phi */
    ld r25, X+
    ld r16, X+              /* x.f */
    ld r17, X+
    push r26
    push r27
    push r18
    movw r26, r10           /* X = y */
    mov r18, r19
2:
    ld r20, X+              /* y.phi */
    ld r21, X+
    ld r22, X+              /* y.f */
    ld r23, X+
    mul r25, r21
    movw r6, r0
    mul r24, r20
    mov r8, r1
    mul r24, r21
    add r8, r0
    adc r6, r1
    adc r7, r9
    mul r25, r20
    add r8, r0
    adc r6, r1
    adc r7, r9
    lsl r8                  /* round by bit 15 */
    adc r6, r9
    adc r7, r9
    cp r6, r14
    cpc r7, r15
    brlo 4f                 /* below gmin: skipped */
    add r2, r6
    adc r3, r7
    adc r4, r9
    adc r5, r9
    add r22, r16
    adc r23, r17
    cp r6, r12
    cpc r7, r13
    brlo 3f
    st Z+, r6
    st Z+, r7
    st Z+, r22
    st Z+, r23
    rjmp 4f
3:
    st -Y, r23
    st -Y, r22
    st -Y, r7
    st -Y, r6
4:
    dec r18
    brne 2b
    pop r18
    pop r27
    pop r26
    dec r18
    brne 1b
    ret
    .size qeval_compact_list, . - qeval_compact_list


/* uint8_t qeval_active_cores(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w,
 *                            fw_addr_t tab): the active cores of every dimension (mac.h has
 * the contract; mac_host.c the same in C). The offsets are qeval_policy_t's, qeval_dim_t's and
 * qeval_work_t's on the AVR (mac.h checks them). Three pointers and a count live on the stack
 * for the whole call, read and written through Z = SP: SP+1:2 the next w->n[d], SP+3:4 the
 * next x_fix[d], SP+5:6 the next qeval_dim_t, SP+7 the dimensions left.
 * Registers in the core loop: r2:r5 = x (a compact policy's held to the grid), r6 = cores kept,
 * r7 = kback, bit 7 set for a Gaussian policy (kback <= POL_MAX_KBACK), r8 = k, r9 = ncores,
 * r10:r11 = tab, r12:r13 = 4 ncores (the distance between the centre, isig, dlim and goff
 * tables), r14:r15 = gmin, r16:r17 = the centre of core k, X = w->idx[d] + kept, Y = w->g[d]
 * + 2 kept; r18-r25, r30:r31, r0:r1 scratch. T: the centre is above x. */
    .equ P_NDIMS, 10
    .equ P_GMIN, 16
    .equ P_DIM, 26
    .equ P_KIND, 114          /* kback follows */
    .equ D_CENTRE, 4
    /* and qeval_compact_list's W_N, W_IDX, W_G (qeval_work_t's n, idx, g) and PTR */

    .section .text.qeval_active_cores, "ax", @progbits
    .global qeval_active_cores
    .type qeval_active_cores, @function
qeval_active_cores:
    SAVE
    movw r10, r18           /* tab */
    movw r30, r24           /* Z = p */
    ldd r0, Z + P_NDIMS
    push r0                 /* SP+7: dimensions left (>= 1) */
    ldd r14, Z + P_GMIN
    ldd r15, Z + P_GMIN + 1
    adiw r30, P_DIM
    push r30                /* SP+5:6: the next dimension */
    push r31
    subi r30, lo8(-(P_KIND - P_DIM))
    sbci r31, hi8(-(P_KIND - P_DIM))
    ld r0, Z+               /* kind */
    ld r7, Z                /* kback */
    tst r0
    brne 1f
    ldi r24, 0x80
    mov r7, r24             /* Gaussian: every core from 0 */
1:
    push r22                /* SP+3:4: the next x_fix */
    push r23
    PTR r26, r27, r20, r20, W_N
    push r26                /* SP+1:2: the next w->n */
    push r27
    PTR r28, r29, r20, r20, W_G     /* Y = g[0] */
    PTR r26, r27, r20, r20, W_IDX   /* X = idx[0] */
2:
    /* one dimension: x, its table addresses and the first core to look at */
    in r30, 0x3d            /* SP */
    in r31, 0x3e
    ldd r18, Z + 4          /* x_fix */
    ldd r19, Z + 3
    ldd r20, Z + 6          /* dim */
    ldd r21, Z + 5
    movw r22, r18
    subi r22, lo8(-4)
    sbci r23, hi8(-4)
    std Z + 4, r22
    std Z + 3, r23
    movw r24, r20
    adiw r24, 6
    std Z + 6, r24
    std Z + 5, r25
    movw r30, r18
    ld r2, Z+
    ld r3, Z+
    ld r4, Z+
    ld r5, Z
    movw r30, r20
    ld r9, Z                /* ncores */
    ldd r16, Z + D_CENTRE
    ldd r17, Z + D_CENTRE + 1
    mov r12, r9
    clr r13
    lsl r12
    rol r13
    lsl r12
    rol r13                 /* 4 ncores */
    clr r6
    clr r8
    sbrc r7, 7
    rjmp 5f                 /* Gaussian: from core 0 */
    movw r30, r16
    sbiw r30, 2
    lpm r24, Z+             /* ih */
    lpm r25, Z+
    add r30, r12
    adc r31, r13
    sbiw r30, 4             /* the last centre */
    lpm r18, Z+
    lpm r19, Z+
    lpm r20, Z+
    lpm r21, Z
    cp r18, r2
    cpc r19, r3
    cpc r20, r4
    cpc r21, r5
    brge 3f                 /* x <= c_last */
    movw r2, r18
    movw r4, r20
3:
    movw r30, r16
    lpm r18, Z+             /* c_0 */
    lpm r19, Z+
    lpm r20, Z+
    lpm r21, Z
    cp r2, r18
    cpc r3, r19
    cpc r4, r20
    cpc r5, r21
    brge 4f                 /* x >= c_0 */
    movw r2, r18
    movw r4, r20
4:
    /* x - c_0 (>= 0) in r18:r21, as -(c_0 - x) */
    sub r18, r2
    sbc r19, r3
    sbc r20, r4
    sbc r21, r5
    com r21
    com r20
    com r19
    neg r18
    sbci r19, 0xFF
    sbci r20, 0xFF
    sbci r21, 0xFF
    /* e = byte 3 of (x - c_0) ih modulo 2^32, in r24 (bytes 1-2 in r22:r23; ih in r30:r31) */
    movw r30, r24
    mul r18, r30
    mov r22, r1
    clr r23
    clr r24
    clr r25
    mul r18, r31
    add r22, r0
    adc r23, r1
    adc r24, r25
    mul r19, r30
    add r22, r0
    adc r23, r1
    adc r24, r25
    mul r19, r31
    add r23, r0
    adc r24, r1
    mul r20, r30
    add r23, r0
    adc r24, r1
    mul r20, r31
    add r24, r0
    mul r21, r30
    add r24, r0
    sub r24, r7
    brcs 5f                 /* e < kback: from core 0 */
    mov r8, r24             /* k = e - kback */
    lsl r24
    lsl r24                 /* 4 k < 64 */
    add r16, r24
    adc r17, r25            /* the centre of core k (r25 = 0) */
5:
    cp r8, r9
    brlo 6f
    rjmp 19f
6:
    /* core k: ad = |x - c| in r22:r25, T = (c > x) */
    movw r30, r16
    lpm r18, Z+
    lpm r19, Z+
    lpm r20, Z+
    lpm r21, Z
    movw r22, r2
    movw r24, r4
    sub r22, r18
    sbc r23, r19
    sbc r24, r20
    sbc r25, r21
    clt
    brpl 7f
    set
    com r25
    com r24
    com r23
    neg r22
    sbci r23, 0xFF
    sbci r24, 0xFF
    sbci r25, 0xFF
7:
    movw r30, r16
    add r30, r12
    adc r31, r13
    add r30, r12
    adc r31, r13
    lpm r18, Z+             /* dlim */
    lpm r19, Z+
    lpm r20, Z+
    lpm r21, Z+
    cp r18, r22
    cpc r19, r23
    cpc r20, r24
    cpc r21, r25
    brcc 9f                 /* ad <= dlim: inside */
    brtc 8f                 /* below x: the next core */
    sbrs r7, 7
    rjmp 19f                /* compact, above x: every further core is outside too */
8:
    rjmp 17f
9:
    sub r30, r12
    sbc r31, r13
    sbiw r30, 4             /* isig */
    lpm r18, Z+
    lpm r19, Z+
    lpm r20, Z+
    lpm r21, Z
    mov r0, r24
    or r0, r25
    or r0, r20
    or r0, r21
    brne 10f
    /* z = (ad isig) >> 16 in r20:r21 (16 x 16 bits; r25 = 0) */
    mul r23, r19
    movw r20, r0
    mul r22, r18
    mov r24, r1
    mul r22, r19
    add r24, r0
    adc r20, r1
    adc r21, r25
    mul r23, r18
    add r24, r0
    adc r20, r1
    adc r21, r25
    rjmp 11f
10:
    /* over 16 bits: (ad isig modulo 2^32) >> 16 by libgcc (it clobbers X) */
    push r26
    push r27
    clr r1
    call __mulsi3
    pop r27
    pop r26
    movw r20, r24           /* z: the product's high half */
11:
    /* g = gauss_uq16(z) in r22:r23 (gauss.h): 0 from z = 5 (0x5000 in uq4.12) */
    clr r22
    clr r23
    cpi r21, 0x50
    brsh 12f
    mov r25, r20
    andi r25, 0x3F          /* fr */
    movw r30, r20
    lsr r31
    ror r30
    lsr r31
    ror r30
    lsr r31
    ror r30
    lsr r31
    ror r30
    lsr r31
    ror r30
    andi r30, 0xFE          /* 2 (z >> 6) */
    add r30, r10
    adc r31, r11
    lpm r22, Z+             /* a */
    lpm r23, Z+
    lpm r18, Z+             /* b */
    lpm r19, Z
    movw r20, r22
    sub r20, r18
    sbc r21, r19            /* a - b <= 1023 */
    mul r20, r25
    movw r18, r0
    mul r21, r25
    add r19, r0             /* (a - b) fr < 2^16 */
    subi r18, lo8(-32)
    sbci r19, hi8(-32)
    clr r24
    lsl r18
    rol r19
    rol r24
    lsl r18
    rol r19
    rol r24                 /* r24:r19 = ((a - b) fr + 32) >> 6 */
    sub r22, r19
    sbc r23, r24
12:
    sbrc r7, 7
    rjmp 13f                /* Gaussian: no shift */
    movw r30, r16
    add r30, r12
    adc r31, r13
    add r30, r12
    adc r31, r13
    add r30, r12
    adc r31, r13
    lpm r18, Z+             /* goff */
    lpm r19, Z
    sub r22, r18
    sbc r23, r19
13:
    mov r0, r22
    or r0, r23
    breq 17f                /* 0 */
    cp r22, r14
    cpc r23, r15
    brlo 17f                /* below gmin */
    st X+, r8
    st Y+, r22
    st Y+, r23
    inc r6
17:
    subi r16, lo8(-4)
    sbci r17, hi8(-4)
    inc r8
    cp r8, r9
    brsh 19f
    rjmp 6b
19:
    /* the dimension's count; a dimension with none ends the call */
    in r30, 0x3d
    in r31, 0x3e
    ldd r18, Z + 2          /* w->n[d] */
    ldd r19, Z + 1
    movw r20, r18
    subi r20, lo8(-1)
    sbci r21, hi8(-1)
    std Z + 2, r20
    std Z + 1, r21
    ldd r24, Z + 7
    dec r24
    std Z + 7, r24
    movw r30, r18
    st Z, r6
    clr r1
    ldi r25, 1              /* the result if this dimension has none */
    tst r6
    breq 20f
    /* X = idx[d + 1], Y = g[d + 1] */
    sub r26, r6
    sbc r27, r1
    adiw r26, 16
    sub r28, r6
    sbc r29, r1
    sub r28, r6
    sbc r29, r1
    adiw r28, 32
    clr r25
    tst r24
    breq 20f
    rjmp 2b
20:
    mov r24, r25
    pop r0
    pop r0
    pop r0
    pop r0
    pop r0
    pop r0
    pop r0
    RESTORE
    .size qeval_active_cores, . - qeval_active_cores

/* uint8_t qeval_fix_all(const qeval_policy_t *p, const uint32_t *bits, int32_t *x_fix):
 * qeval_fix_from_f32 (core.c) for every dimension, the same bits (mac.h). Per value: the
 * exponent e from the top bits, the 24-bit mantissa m, s = e - 150 + xshift; s >= 0: m << s,
 * saturated at 2^30 (s >= 7 always); -25 <= s < 0: r = -s - 1 shifts (whole bytes first), then
 * (m + 1) >> 1; s < -25, zero and subnormals: 0; the sign last. X = bits, Y = x_fix, Z = the
 * next dimension's xshift, r18 = dimensions left, m in r20:r23, s in r24:r25, T = sign. */
    .section .text.qeval_fix_all, "ax", @progbits
    .global qeval_fix_all
    .type qeval_fix_all, @function
qeval_fix_all:
    push r28
    push r29
    movw r30, r24
    ldd r18, Z + P_NDIMS
    adiw r30, P_DIM + 1     /* dim[0].xshift */
    movw r26, r22
    movw r28, r20
1:
    ld r20, X+
    ld r21, X+
    ld r22, X+
    ld r23, X+
    ld r19, Z               /* xshift */
    adiw r30, 6
    bst r23, 7              /* sign */
    mov r24, r22
    lsl r24                 /* C = the exponent's low bit */
    mov r24, r23
    rol r24                 /* e */
    cpi r24, 0xFF
    brne 14f
    rjmp 8f                 /* NaN or infinity */
14:
    tst r24
    brne 12f
    rjmp 6f                 /* zero or subnormal: 0 */
12:
    ori r22, 0x80
    clr r23                 /* m < 2^24 */
    clr r25
    subi r24, 150
    sbc r25, r25            /* e - 150 (e <= 254: r25 = 0 or -1) */
    mov r0, r19
    lsl r0
    sbc r0, r0              /* xshift's sign */
    add r24, r19
    adc r25, r0             /* s */
    brmi 3f
    tst r25
    brne 5f                 /* s >= 256 */
    cpi r24, 7
    brsh 5f
2:
    tst r24
    breq 7f
    lsl r20
    rol r21
    rol r22
    rol r23
    dec r24
    rjmp 2b
3:
    /* s < 0: 0 below -25, else r = -s - 1 = ~s in r24 (0..24) */
    cpi r25, 0xFF
    brne 6f
    cpi r24, 231            /* -25 */
    brlo 6f
    com r24
4:
    cpi r24, 8
    brlo 41f
    mov r20, r21
    mov r21, r22
    clr r22
    subi r24, 8
    rjmp 4b
41:
    tst r24
    breq 42f
    lsr r22
    ror r21
    ror r20
    dec r24
    rjmp 41b
42:
    subi r20, 0xFF          /* m + 1 */
    sbci r21, 0xFF
    sbci r22, 0xFF
    sbci r23, 0xFF
    lsr r23
    ror r22
    ror r21
    ror r20
    rjmp 9f
7:
    /* m << s: saturated from 2^30 */
    cpi r23, 0x40
    brlo 9f
5:
    ldi r20, 0
    ldi r21, 0
    ldi r22, 0
    ldi r23, 0x40           /* 2^30 */
9:
    brtc 10f
    com r23
    com r22
    com r21
    neg r20
    sbci r21, 0xFF
    sbci r22, 0xFF
    sbci r23, 0xFF
    rjmp 10f
6:
    clr r20
    clr r21
    movw r22, r20
10:
    st Y+, r20
    st Y+, r21
    st Y+, r22
    st Y+, r23
    dec r18
    breq 13f
    rjmp 1b
13:
    clr r24
    rjmp 11f
8:
    clr r20
    st Y+, r20
    st Y+, r20
    st Y+, r20
    st Y+, r20
    ldi r24, 1
11:
    pop r29
    pop r28
    ret
    .size qeval_fix_all, . - qeval_fix_all
