# zynq-qemu: the emulated board, QEMU 7.2 `qemu-system-arm -M xilinx-zynq-a9` (a Cortex-A9).
# Built with the SAMA5D3's Cortex-A5 flags so the same code runs on both, plus
# -ffp-contract=off: QEMU's A9 has no VFPv4 fused multiply-add and traps `vfma` (BOARDS.md).
# Linked at 0x20000000 like the real board (run QEMU with -m 1G).
BOARD_SRCS     := $(sort $(wildcard boards/zynq-qemu/*.cpp boards/zynq-qemu/*.S))
BOARD_CPUFLAGS := -mcpu=cortex-a5 -mfpu=vfpv4-d16 -mfloat-abi=hard -marm -ffp-contract=off
BOARD_DEFS     := -DLXG_BOARD_ZYNQ_QEMU=1
BOARD_LDSCRIPT := linker/zynq-qemu.ld
# Capacities (include/lxguard/base/limits.h): the firmware's defaults hold the paper's
# configuration (180 deg at 300 rpm single return, 160 x 160, 5 calibration sweeps per phase) in
# about 1.7 MB; a site that needs more raises them here, e.g. dual return over 180 deg:
#   BOARD_DEFS += -DLXG_MAX_FRAME_POINTS=61440
# (also LXG_MAX_IMAGE_WIDTH / LXG_MAX_IMAGE_HEIGHT up to 256, LXG_MAX_CALIBRATION_FRAMES, the range
# gate over a FoV wider than 198.6 deg LXG_RANGE_GATE_BINS=1800, a CR beyond +-32.267 m
# LXG_WIDE_POINTS=1).
