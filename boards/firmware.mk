# Firmware images: make firmware BOARD=sama5d3|zynq-qemu
#
# Each boards/<board>/board.mk sets:
#   BOARD_SRCS     its startup, drivers and HAL implementation (.cpp and .S)
#   BOARD_CPUFLAGS the -mcpu/-mfpu/... flags
#   BOARD_DEFS     extra -D flags
#   BOARD_LDSCRIPT the linker script under linker/
# The portable core (src/) and boards/common/ are linked into every image; --gc-sections
# drops what the firmware main does not reach.

FW_CXX     := arm-none-eabi-g++
FW_OBJCOPY := arm-none-eabi-objcopy
FW_SIZE    := arm-none-eabi-size
FW_NM      := arm-none-eabi-nm

ifeq ($(BOARD),host)
firmware:
	@echo "make firmware: choose a board: make firmware BOARD=<one of: $(KNOWN_BOARDS)>" >&2; exit 2
else ifneq ($(filter $(BOARD),$(KNOWN_BOARDS)),)
FW := $(BUILD)/$(BOARD)
include boards/$(BOARD)/board.mk

FW_COMMON_SRCS := $(sort $(wildcard boards/common/*.cpp boards/common/*.S))
# FW_EXTRA_DEFS: extra -D flags for a test build (tests/firmware/test-qemu-boot-test), empty
# for the real images.
FW_EXTRA_DEFS ?=
FW_FLAGS := $(BOARD_CPUFLAGS) $(BOARD_DEFS) $(FW_EXTRA_DEFS) -ffunction-sections -fdata-sections \
            -fno-exceptions -fno-rtti -fno-unwind-tables -fno-asynchronous-unwind-tables \
            -fno-threadsafe-statics -fno-use-cxa-atexit -DLXG_FIRMWARE=1
FW_OBJS := $(patsubst %,$(FW)/obj/%.o,$(CORE_SRCS) $(FW_COMMON_SRCS) $(BOARD_SRCS))

$(FW)/obj/%.cpp.o: %.cpp
	@mkdir -p $(@D)
	$(FW_CXX) $(CXXSTD) -Os -g $(WARN) $(FW_FLAGS) $(INCS) -MMD -MP -c $< -o $@
$(FW)/obj/%.S.o: %.S
	@mkdir -p $(@D)
	$(FW_CXX) $(BOARD_CPUFLAGS) $(BOARD_DEFS) $(INCS) -g -MMD -MP -c $< -o $@

# -Llinker: the board scripts INCLUDE the shared linker/armv7a-sections.ld.
$(FW)/firmware.elf: $(FW_OBJS) $(BOARD_LDSCRIPT) $(wildcard linker/*.ld)
	$(FW_CXX) $(FW_FLAGS) -nostartfiles --specs=nano.specs -Llinker -T $(BOARD_LDSCRIPT) \
	  -Wl,--gc-sections -Wl,-Map=$(FW)/firmware.map $(FW_OBJS) -o $@
$(FW)/firmware.bin: $(FW)/firmware.elf
	$(FW_OBJCOPY) -O binary $< $@

firmware: $(FW)/firmware.bin
	@echo "firmware $(BOARD): $(FW)/firmware.elf, $(FW)/firmware.bin"
	@$(FW_SIZE) -A $(FW)/firmware.elf | awk '$$1 ~ /^\.(text|rodata|init_array|data|bss|stacks|dma|mmu_table)$$/ {printf "  %-12s %9d bytes\n", $$1, $$2}'
	@$(FW_SIZE) -B $(FW)/firmware.elf | tail -n 1 | awk '{printf "  text %d, data %d, bss %d (bytes; bss includes the stacks and the MMU table)\n", $$1, $$2, $$3}'
else
$(error unknown BOARD '$(BOARD)': choose one of: host (default), $(KNOWN_BOARDS))
endif
