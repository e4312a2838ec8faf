/* AVR inner loops of the Q-evaluator (the interface: mac.h; in C for the host: mac_host.c):
 * the multiply-accumulate kernels, the fast path's bound pass, the grid pass's row loop and the
 * compact policies' grid pass, where nearly all of a greedy decision's cycles go. One
 * multiply-accumulate kernel adds, for G = 1, 3 or 4 adjacent actions of one agent (two go
 * through the one-action kernel twice), the contributions of a list of n >= 1 features:
 *
 *   void qeval_mac_bigG(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, uint16_t base,
 *                       uint8_t m);
 *
 *   acc[j] += sum_k floor(ent[k].phi * u / 256),   u = w ^ 0x8000 = w + 32768 (unsigned)
 *
 * where w is the int16 weight of action j at flash address base + ent[k].f * m + 2 j (m: bytes
 * per feature, 2 nactions; base: the agent's weights plus 2 x its first action). With u in
 * place of w every product is unsigned (no sign handling), and because 128 phi is an integer,
 * floor(phi u / 256) = floor(phi w / 256) + 128 phi exactly: the caller subtracts 128 sum(phi)
 * (mac_list in fast.c) and gets, bit for bit, floor(phi w / 256) summed.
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
    movw r28, r18           /* Y = base (arguments: acc r24, ent r22, n r20, base r18, m r16) */
    mov r17, r16            /* m */
    mov r18, r20            /* n */
    movw r30, r24           /* Z = acc while loading */
    clr r19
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
    EACH_ACC \g, LD4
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
     * acc[i] += sum_k phi (s + 1), s = the byte at hi_i + 2 f (hi_i = the high bytes of a
     * uint16 table: s + 1 > entry / 256), so acc[i] >= sum_k phi entry / 256; two agents in
     * one pass, or one (hi1 = 0: acc[1] is read and written back unchanged). 36 cycles per
     * feature for one, 58 for both. */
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
    movw r30, r24           /* Z = acc while loading */
    mov r25, r16
    or r25, r17             /* 0: one table */
    clr r19
    LD4 r2, r3, r4, r5
    LD4 r6, r7, r8, r9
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
 *                            uint8_t nact): the grid pass of a compact policy of four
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
    .equ W_NUM, 1474
    .equ W_DEN, 1730
    .equ D_STRIDE, 2          /* qeval_dim_t: stride, and the size of one */
    .equ D_SIZE, 6
    .equ PHI0, 1024           /* QEVAL_FAST_PHI0 */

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
    movw r14, r20           /* gmin */
    /* num[0 .. nact) = 0 (r1 is 0 on entry) */
    PTR r30, r31, r24, r24, W_NUM
1:
    st Z+, r1
    st Z+, r1
    st Z+, r1
    st Z+, r1
    dec r18
    brne 1b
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
    /* A x B into the feature list: front from w->ent, back from w->ent + QEVAL_BATCH */
    clr r2
    clr r3
    movw r4, r2
    ldi r16, lo8(PHI0)
    mov r12, r16
    ldi r16, hi8(PHI0)
    mov r13, r16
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
