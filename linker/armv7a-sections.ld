/* Output sections shared by both ARMv7-A boards; included by linker/<board>.ld after it has
 * defined the RAM memory region.
 *
 * One RAM region holds everything: the loader (AT91Bootstrap, QEMU -kernel) copies the whole
 * image into it, so .data needs no copy. No heap: there is no `end`/`_end` symbol and no heap
 * region; the firmware's _sbrk refuses (boards/common/syscalls.cpp). */

/* Stack per processor mode. main runs on the SVC stack; the pipeline's buffers are static, so
 * it needs little (the firmware prints its high-water mark: 12,308 B after the self-checks and a
 * pipeline run, `make bench`). 24K: that, the learned calibration's leave-one-out (a 4 KB
 * component list on the stack, not in the boot's run) and 7 KB of margin; an overflow hits the
 * guard page and is reported. Faults print from ABT/UND. */
__svc_stack_size = 24K;
__svc_guard_size = 4K;   /* below the SVC stack, unmapped (boards/common/mmu.h) */
/* The other modes' stacks run only the fault report (startup.S: every exception but reset goes
 * to lxg_fault, which prints and exits; nothing enables interrupts or enters SYS mode). Painted
 * at reset like the SVC stack: the boot test's injected data abort measured 212 B on the ABT
 * stack (boards/common/fault.cpp prints every mode's mark), 0 B elsewhere. 1 KiB for the fault
 * modes (about 5 x that), 512 B for FIQ and SYS; together 4 KiB, so that .stacks ends on a page
 * (the DMA window after it starts on one). */
__irq_stack_size = 1K;
__fiq_stack_size = 512;
__abt_stack_size = 1K;
__und_stack_size = 1K;
__sys_stack_size = 512;

/* Two loadable segments: what the loader copies (code, constants, .data) and what only needs
 * zeroing (MMU tables, .bss, stacks, DMA window). Between them lies the site bundle's slot
 * (lxguard/site/bundle.h: image base + 4 MiB, 1 MiB), in no section and no segment, so that
 * nothing zeroes it and QEMU's `-device loader` may fill it without overlapping the ELF. */
PHDRS
{
  image PT_LOAD;
  zeroed PT_LOAD;
}

SECTIONS
{
  .text : ALIGN(32)
  {
    __image_start = .;
    KEEP(*(.vectors))                    /* first word = reset: where the loader jumps */
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
  } > RAM :image

  .rodata : ALIGN(8)
  {
    *(.rodata .rodata.* .gnu.linkonce.r.*)
  } > RAM

  /* Unwind tables: empty with -fno-exceptions -fno-unwind-tables; kept (not discarded) so that
   * a library object that has them still links and tools/check-firmware-symbols can name it. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > RAM
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > RAM

  /* Static constructors, run by startup.S from __preinit_array_start to __init_array_end. */
  .init_array : ALIGN(4)
  {
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __init_array_start = .;
    KEEP(*(SORT_BY_INIT_PRIORITY(.init_array.*) SORT_BY_INIT_PRIORITY(.ctors.*)))
    KEEP(*(.init_array .ctors))
    __init_array_end = .;
  } > RAM

  /* The image's read-only part ends here: what a site bundle is bound to (the header after the
   * vector table, startup.S, records its length for the host tool). */
  __image_ro_end = .;

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM
  __data_load = LOADADDR(.data);

  __bundle_slot_start = ORIGIN(RAM) + 0x400000;
  __bundle_slot_end = __bundle_slot_start + 0x100000;
  ASSERT(__data_end <= __bundle_slot_start, "the loaded image reaches the site bundle slot at image base + 4 MiB")

  /* The MMU's translation tables (boards/common/mmu.cpp): 16 KiB, 16 KiB aligned, and the
   * 1 KiB second-level tables; first, at the 1 MiB-aligned start of the segment, so the alignment
   * costs no padding. */
  .mmu_table __bundle_slot_end (NOLOAD) : ALIGN(16384) { *(.mmu_table) *(.mmu_table.pages) } > RAM :zeroed

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  /* One stack per processor mode (startup.S); the SVC stack runs main, above a guard page that
   * the MMU leaves unmapped, so that an overflow aborts instead of overwriting .bss. */
  .stacks (NOLOAD) : ALIGN(4096)
  {
    __svc_guard_start = .;
    . += __svc_guard_size;
    __svc_guard_end = .;
    __svc_stack_bottom = .;
    . += __svc_stack_size;
    __svc_stack_top = .;
    . += __irq_stack_size;
    __irq_stack_top = .;
    . += __fiq_stack_size;
    __fiq_stack_top = .;
    . += __abt_stack_size;
    __abt_stack_top = .;
    . += __und_stack_size;
    __und_stack_top = .;
    . += __sys_stack_size;
    __sys_stack_top = .;
  } > RAM

  /* DMA window: whole 4 KiB pages that the MMU maps uncached (boards/common/mmu.h,
   * LXG_DMA_BUFFER), through second-level tables for its first and last MiB, so that it costs
   * what the buffers need and not a whole uncached MiB. */
  .dma (NOLOAD) : ALIGN(4096)
  {
    __dma_start = .;
    *(.dma .dma.*)
    . = ALIGN(4096);
    __dma_end = .;
  } > RAM

  __image_end = .;
  __ram_start = ORIGIN(RAM);
  __ram_end = ORIGIN(RAM) + LENGTH(RAM);

  /* Destructors never run (the firmware does not return through exit()). */
  /DISCARD/ : { *(.fini_array*) *(.dtors*) *(.note.GNU-stack) }
}
