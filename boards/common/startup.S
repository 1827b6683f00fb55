// ARMv7-A startup shared by both boards (Cortex-A5 on the SAMA5D3, Cortex-A9 under QEMU).
//
// Entered at _start in SVC mode with the MMU and caches off (AT91Bootstrap jumps to the first
// word of the image; QEMU -kernel jumps to the ELF entry; BOARDS.md). In order: mask
// interrupts, point VBAR at our vector table, set up one stack per mode, enable the FPU, copy
// .data if it is not already in place, zero .bss, call the board's early init (MMU, caches,
// console, clock), run the static constructors, call main, and hand main's status to the
// board's exit. The firmware polls its peripherals: IRQ and FIQ stay masked, so any exception
// is a fault, reported by lxg_fault (boards/common/fault.cpp) with its kind and address.

        .syntax unified
        .arm

        .equ MODE_FIQ, 0x11
        .equ MODE_IRQ, 0x12
        .equ MODE_SVC, 0x13
        .equ MODE_ABT, 0x17
        .equ MODE_UND, 0x1B
        .equ MODE_SYS, 0x1F
        .equ STACK_PAINT, 0x5AA5F00D      // lets boards/common/stacks.h find the high-water marks

// The vector table: first in the image (linker/armv7a-sections.ld), 32-byte aligned for VBAR
// (ARM ARM B4.1.156). Offsets 0x00..0x1C: reset, undefined, SVC, prefetch abort, data abort,
// reserved, IRQ, FIQ.
        .section .vectors, "ax"
        .align 5
        .global _start
_start:
        b       lxg_reset
        b       lxg_undef_entry
        b       lxg_svc_entry
        b       lxg_pabort_entry
        b       lxg_dabort_entry
        b       lxg_reserved_entry
        b       lxg_irq_entry
        b       lxg_fiq_entry
// The image's identity (lxguard/site/bundle.h): magic "LXGI", then the length of its
// read-only part from _start (linker/armv7a-sections.ld), which a site bundle is bound to.
        .ascii  "LXGI"
        .word   __image_ro_end - _start

        .text
        .type   lxg_reset, %function
lxg_reset:
        cpsid   aif
        ldr     r0, =_start
        mcr     p15, 0, r0, c12, c0, 0    // VBAR = the table above
        // SCTLR (ARM ARM B4.1.130): force the documented entry state: MMU (M, bit 0),
        // alignment checks (A, 1), D-cache (C, 2), I-cache (I, 12) off, low vectors via VBAR
        // (V, 13), no TEX remap (TRE, 28), no access flag (AFE, 29). lxg_board_early_init turns
        // the MMU and caches on with the board's memory map.
        mrc     p15, 0, r0, c1, c0, 0
        ldr     r1, =((1 << 0) | (1 << 1) | (1 << 2) | (1 << 12) | (1 << 13) | (1 << 28) | (1 << 29))
        bic     r0, r0, r1
        mcr     p15, 0, r0, c1, c0, 0
        isb

        // One stack per mode (tops from the linker script). Faults run on their own stacks so
        // that a blown SVC stack is still reported.
        .macro  mode_stack mode, top
        cps     #\mode
        ldr     sp, =\top
        .endm
        mode_stack MODE_FIQ, __fiq_stack_top
        mode_stack MODE_IRQ, __irq_stack_top
        mode_stack MODE_ABT, __abt_stack_top
        mode_stack MODE_UND, __und_stack_top
        mode_stack MODE_SYS, __sys_stack_top
        mode_stack MODE_SVC, __svc_stack_top  // last: main runs in SVC mode

        // FPU (BOARDS.md): CPACR |= 0xF << 20 grants CP10/CP11 full access, then FPEXC.EN.
        mrc     p15, 0, r0, c1, c0, 2
        orr     r0, r0, #(0xF << 20)
        mcr     p15, 0, r0, c1, c0, 2
        isb
        mov     r0, #(1 << 30)
        vmsr    fpexc, r0

        // Paint every mode's stack (nothing is on any yet; they lie back to back from the SVC
        // stack's bottom to the SYS stack's top) for the high-water report (stacks.h).
        ldr     r0, =__svc_stack_bottom
        ldr     r1, =__sys_stack_top
        ldr     r2, =STACK_PAINT
1:      cmp     r0, r1
        strlo   r2, [r0], #4
        blo     1b

        // .data: both boards load the whole image into RAM, so its load and run addresses
        // normally match and nothing is copied; the loop keeps a ROM-resident layout correct.
        ldr     r0, =__data_load
        ldr     r1, =__data_start
        ldr     r2, =__data_end
        cmp     r0, r1
        beq     3f
2:      cmp     r1, r2
        ldrlo   r3, [r0], #4
        strlo   r3, [r1], #4
        blo     2b
3:
        // .bss (AT91Bootstrap and QEMU load only the file contents; .bss is whatever the RAM held).
        ldr     r0, =__bss_start
        ldr     r1, =__bss_end
        mov     r2, #0
4:      cmp     r0, r1
        strlo   r2, [r0], #4
        blo     4b

        bl      lxg_board_early_init

        // Static constructors: .preinit_array then .init_array (there is no crt0 or _init).
        ldr     r4, =__preinit_array_start
        ldr     r5, =__init_array_end
5:      cmp     r4, r5
        bhs     6f
        ldr     r0, [r4], #4
        blx     r0
        b       5b
6:
        bl      main
        bl      lxg_board_exit            // r0 = main's status; does not return
7:      wfi
        b       7b
        .size   lxg_reset, . - lxg_reset

// Exception entries: r0 = kind (boards/common/fault.h), r1 = address of the faulting
// instruction (ARM ARM B1.8.3 gives each mode's LR offset), r2 = SPSR, then lxg_fault, which
// reports and never returns. Each runs on its mode's own stack.
        .macro  fault_entry name, kind, lr_offset
        .type   \name, %function
\name:
        mov     r0, #\kind
        sub     r1, lr, #\lr_offset
        mrs     r2, spsr
        b       lxg_fault
        .size   \name, . - \name
        .endm

        fault_entry lxg_undef_entry,    1, 4
        fault_entry lxg_svc_entry,      2, 4
        fault_entry lxg_pabort_entry,   3, 4
        fault_entry lxg_dabort_entry,   4, 8
        fault_entry lxg_reserved_entry, 5, 0
        fault_entry lxg_irq_entry,      6, 4
        fault_entry lxg_fiq_entry,      7, 4

        .ltorg
