// MMU and L1 caches for the ARMv7-A boards: one flat (identity) map, in 1 MiB sections where a
// region covers whole sections and in 4 KiB pages (a second-level table) where one does not,
// kept in this one place.
//
// Why the firmware turns the MMU on at all: with it off, every data access is Strongly-ordered
// and uncached (ARM ARM B3.2.1), so unaligned accesses, which GCC emits for ARMv7-A, fault,
// and each load goes to DDR. The map also leaves everything the board does not name unmapped,
// page 0 included, so a null pointer is a data abort instead of a silent read of boot ROM.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"

namespace lxg::arm {

enum class MemType : std::uint8_t {
  kNormalCached,    // RAM: write-back, write-allocate
  kNormalUncached,  // RAM shared with a DMA master, or code that must not touch the caches
  kDevice,          // peripheral registers: ordered, never cached, never executed (XN)
  kNoAccess,        // a guard: any access aborts (mapped as a fault entry)
};

// [base, base + size) with base and size multiples of 4 KiB (kPageBytes).
struct MemRegion {
  std::uint32_t base;
  std::uint32_t size;
  MemType type;
};

inline constexpr std::uint32_t kSectionBytes = 1u << 20;
inline constexpr std::uint32_t kPageBytes = 1u << 12;
// Sections a map may split into pages (one 1 KiB second-level table each): the DMA window's
// first and last section (it is page-aligned, so it need not cost a whole uncached MiB).
inline constexpr std::size_t kMaxPageTables = 2;

// Builds the translation table (regions in order; a later region overrides an earlier one, so
// a DMA window can be carved out of RAM), invalidates TLBs, branch predictor and L1 caches,
// and enables the MMU, the I- and D-caches and branch prediction. Call once, with the caches
// off, before anything depends on them. A section that the regions cover only in part, or with
// more than one type, is mapped through a second-level table of 4 KiB pages. Returns the number
// of sections mapped (0 if a region is not page aligned, or more than kMaxPageTables sections
// need pages: nothing is enabled then).
std::uint32_t mmu_enable(Span<const MemRegion> regions);

// The RAM region the image is linked into (linker script MEMORY RAM), cached, and the DMA
// window inside it (the .dma output section, page aligned), uncached: every board maps both.
MemRegion linked_ram_region();
MemRegion dma_window_region();
// The page below the SVC stack (linker/armv7a-sections.ld), no access: a stack that outgrows its
// size aborts there (a reported fault) instead of overwriting .bss. Every board maps it last.
MemRegion svc_stack_guard_region();

// Translates `va` with the current map for a privileged read (ATS1CPR, ARM ARM B4.2.4).
// Returns true and sets *pa when mapped, false when the access would abort.
bool mmu_translate(std::uint32_t va, std::uint32_t* pa);

// Cleans (writes back) every dirty L1 D-cache line to memory, e.g. before the SAMA5D3 puts its
// DDR into self-refresh, where a later eviction could not be written.
void dcache_clean_all();

}  // namespace lxg::arm

// Places a static buffer in the uncached DMA window (linker/armv7a-sections.ld maps
// [__dma_start, __dma_end) as kNormalUncached): for Ethernet descriptors and frame buffers,
// which the GEM reads and writes behind the CPU's caches (BOARDS.md).
#define LXG_DMA_BUFFER __attribute__((section(".dma"), aligned(32)))
