// SAMA5D3 standby core, run from internal SRAM (BOARDS.md "Low power", after Linux's at91
// pm_suspend.S): DDR into self-refresh, MCK onto the slow clock, PLLA off, processor clock off,
// wfi; on wake, restore in reverse order, waiting for each lock/ready bit.
//
// Position independent: power.cpp copies [lxg_standby_sram_begin, lxg_standby_sram_end) to
// SRAM at 0x00300000 and calls the copy, because with DDR in self-refresh no instruction or
// datum may come from DDR. Everything between entering and leaving self-refresh is PC-relative
// (adr) or a peripheral register; the only DDR accesses are the push before and the pop after.
// The TLB entries it needs (the SRAM and system-controller sections) were just used by the
// caller, and the caller cleaned the D-cache, so no walk or write-back reaches DDR either.
// The main oscillator stays on (BOARDS.md: optional), so the PLL relocks in well under 1 ms.
//
// Not testable here (QEMU has no SAMA5D3): register offsets per BOARDS.md and the datasheet
// chapters PMC, MPDDRC and PIT.
//
// Interrupts stay masked in the CPU: wfi still wakes on any source the caller enabled in the
// AIC (ARM ARM B1.8.13: a pending IRQ wakes wfi whatever CPSR.I).

        .syntax unified
        .arm
        .text
        .align  3
        .global lxg_standby_sram_begin
        .global lxg_standby_sram_end
        .global lxg_standby_snapshot_sleep
        .global lxg_standby_snapshot_wake

        .equ PMC_SCDR,   0x04
        .equ PMC_PLLAR,  0x28
        .equ PMC_MCKR,   0x30
        .equ PMC_SR,     0x68
        .equ SR_LOCKA,   (1 << 1)
        .equ SR_MCKRDY,  (1 << 3)
        .equ DDR_LPR,    0x1C
        .equ PIT_PIIR,   0x0C

// void lxg_standby_sram(void): called on the SRAM copy.
lxg_standby_sram_begin:
        push    {r4-r9, lr}
        adr     r9, standby_data
        ldr     r4, [r9, #0]              // PMC
        ldr     r5, [r9, #4]              // MPDDRC
        ldr     r6, [r9, #8]              // PIT
        dsb

        // DDR into self-refresh: MPDDRC_LPR.LPCB = 1 (kept in r7 for the restore).
        ldr     r7, [r5, #DDR_LPR]
        bic     r0, r7, #3
        orr     r0, r0, #1
        str     r0, [r5, #DDR_LPR]

        // MCK from the slow clock: MCKR.CSS = 0, PRES and MDIV unchanged (old MCKR in r8).
        ldr     r8, [r4, #PMC_MCKR]
        bic     r0, r8, #3
        str     r0, [r4, #PMC_MCKR]
1:      ldr     r0, [r4, #PMC_SR]
        tst     r0, #SR_MCKRDY
        beq     1b

        // PLLA off: MULA = 0, with PLLACOUNT = 0x3F and the always-one bit 29 (BOARDS.md).
        ldr     r0, [r4, #PMC_PLLAR]
        str     r0, [r9, #16]             // saved PLLAR
        mov     r0, #(0x3F << 8)
        orr     r0, r0, #(1 << 29)
        str     r0, [r4, #PMC_PLLAR]

        // The PIT now counts at the slow rate: power.cpp measures the sleep from here...
        ldr     r0, [r6, #PIT_PIIR]
        str     r0, [r9, #20]

        // Processor clock off (PMC_SCDR.PCK) and wait for an interrupt.
        mov     r0, #1
        str     r0, [r4, #PMC_SCDR]
        dsb
        wfi

        // ... to here.
        ldr     r0, [r6, #PIT_PIIR]
        str     r0, [r9, #24]

        // PLLA back; wait for LOCKA if it had a multiplier.
        ldr     r1, [r9, #16]
        str     r1, [r4, #PMC_PLLAR]
        ldr     r0, [r9, #12]             // MULA mask
        tst     r1, r0
        beq     3f
2:      ldr     r0, [r4, #PMC_SR]
        tst     r0, #SR_LOCKA
        beq     2b
3:
        // MCKR back to PLLA; wait MCKRDY.
        str     r8, [r4, #PMC_MCKR]
4:      ldr     r0, [r4, #PMC_SR]
        tst     r0, #SR_MCKRDY
        beq     4b

        // DDR out of self-refresh (the first access would also end it; restore LPR anyway).
        str     r7, [r5, #DDR_LPR]
        dsb
        pop     {r4-r9, pc}

        .align  2
standby_data:
        .word   0xFFFFFC00                // +0  PMC
        .word   0xFFFFEA00                // +4  MPDDRC
        .word   0xFFFFFE30                // +8  PIT
        .word   (0x7F << 18)              // +12 CKGR_PLLAR.MULA
        .word   0                         // +16 saved CKGR_PLLAR
lxg_standby_snapshot_sleep:
        .word   0                         // +20 PIT_PIIR after the switch to the slow clock
lxg_standby_snapshot_wake:
        .word   0                         // +24 PIT_PIIR on wake
lxg_standby_sram_end:
