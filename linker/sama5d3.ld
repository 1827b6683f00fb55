/* SAMA5D3 (Cortex-A5) firmware image.
 * AT91Bootstrap loads the raw binary (objcopy -O binary of this ELF) to the start of DDR and
 * jumps to its first word (BOARDS.md: DDRCS at 0x20000000; the Cookie node has 256 MB). */
ENTRY(_start)

MEMORY
{
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 256M
}

/* Internal SRAM (BOARDS.md: 0x00300000, 128 KiB): not part of the image; the standby code
 * copies its DDR-free routine there at run time (boards/sama5d3/standby.S). */
__sram_start = 0x00300000;
__sram_size = 128K;

INCLUDE armv7a-sections.ld
