# zynq-qemu: the emulated board, QEMU 7.2 `qemu-system-arm -M xilinx-zynq-a9` (a Cortex-A9).
# Built with the SAMA5D3's Cortex-A5 flags so the same code runs on both, plus
# -ffp-contract=off: QEMU's A9 has no VFPv4 fused multiply-add and traps `vfma` (BOARDS.md).
# Linked at 0x20000000 like the real board (run QEMU with -m 1G).
BOARD_SRCS     := $(sort $(wildcard boards/zynq-qemu/*.cpp boards/zynq-qemu/*.S))
BOARD_CPUFLAGS := -mcpu=cortex-a5 -mfpu=vfpv4-d16 -mfloat-abi=hard -marm -ffp-contract=off
BOARD_DEFS     := -DLXG_BOARD_ZYNQ_QEMU=1
BOARD_LDSCRIPT := linker/zynq-qemu.ld
