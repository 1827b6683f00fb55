/* zynq-qemu firmware image for QEMU 7.2 `-M xilinx-zynq-a9 -m 1G -kernel firmware.elf`.
 * RAM starts at 0 on this machine (BOARDS.md); the image is linked at 0x20000000 anyway, like
 * the SAMA5D3, with the same 256 MB budget, so that addresses, the memory map and the sizes
 * `make firmware` prints mean the same on both boards (hence -m 1G). */
ENTRY(_start)

MEMORY
{
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 256M
}

INCLUDE armv7a-sections.ld
