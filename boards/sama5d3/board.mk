# sama5d3: the real node, a Microchip SAMA5D3 (Cortex-A5, VFPv4-D16, no NEON), booted by
# AT91Bootstrap from the SD card, which loads firmware.bin to 0x20000000 (README, BOARDS.md).
BOARD_SRCS     := $(sort $(wildcard boards/sama5d3/*.cpp boards/sama5d3/*.S))
BOARD_CPUFLAGS := -mcpu=cortex-a5 -mfpu=vfpv4-d16 -mfloat-abi=hard -marm
BOARD_DEFS     := -DLXG_BOARD_SAMA5D3=1
BOARD_LDSCRIPT := linker/sama5d3.ld
# Capacities (include/lxguard/base/limits.h): the firmware's defaults hold the paper's
# configuration (180 deg at 300 rpm single return, 160 x 160, 5 calibration sweeps per phase) in
# 977 KB, under 1 MiB (make bench prints the table); a site that needs more raises them here, e.g. dual return over
# 180 deg (the frame area holds twice this many x, y, z points, limits.h):
#   BOARD_DEFS += -DLXG_MAX_FRAME_POINTS=30720
# (also LXG_MAX_IMAGE_WIDTH / LXG_MAX_IMAGE_HEIGHT up to 256, LXG_MAX_CALIBRATION_FRAMES, the range
# gate over a FoV wider than 198.6 deg LXG_RANGE_GATE_BINS=1800, a CR beyond +-32.267 m
# LXG_WIDE_POINTS=1).
