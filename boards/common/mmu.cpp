#include "boards/common/mmu.h"

namespace lxg::arm {
namespace {

// Short-descriptor section entries (ARM ARM B3.5.1): bits[1:0] = 0b10, B bit 2, C bit 3,
// XN bit 4, domain bits [8:5] (0), AP[1:0] bits [11:10] = 0b11 (read/write at PL1 and PL0),
// TEX bits [14:12]. With TEX remap off (SCTLR.TRE = 0), TEX/C/B encode the memory type
// (ARM ARM B3.8.2): Normal write-back write-allocate = TEX 001 C 1 B 1, Normal non-cacheable =
// TEX 001 C 0 B 0, shareable Device = TEX 000 C 0 B 1.
constexpr std::uint32_t kSection = 0b10u;
constexpr std::uint32_t kBufferable = 1u << 2;
constexpr std::uint32_t kCacheable = 1u << 3;
constexpr std::uint32_t kExecuteNever = 1u << 4;
constexpr std::uint32_t kApFullAccess = 3u << 10;
constexpr std::uint32_t kTex001 = 1u << 12;

constexpr std::uint32_t section_attrs(MemType type) {
  switch (type) {
    case MemType::kNormalCached: return kSection | kApFullAccess | kTex001 | kCacheable | kBufferable;
    case MemType::kNormalUncached: return kSection | kApFullAccess | kTex001;
    case MemType::kDevice: return kSection | kApFullAccess | kBufferable | kExecuteNever;
    case MemType::kNoAccess: return 0;
  }
  return 0;  // fault entry
}

// First-level entry of a second-level ("coarse") table (ARM ARM B3.5.1): bits[1:0] = 0b01,
// domain 0, the table's address in bits [31:10]. Small-page entries of that table: bit 1 set,
// XN bit 0, B bit 2, C bit 3, AP[1:0] bits [5:4], TEX bits [8:6]: the section's attributes at
// other positions, so a page entry is made from the section entry it refines.
constexpr std::uint32_t kPageTable = 0b01u;
constexpr std::uint32_t kEntryKindMask = 0b11u;
constexpr std::uint32_t kPageTableAddrMask = ~0x3FFu;
constexpr std::uint32_t kSmallPage = 0b10u;

constexpr std::uint32_t page_attrs_of_section(std::uint32_t section_entry) {
  if ((section_entry & kEntryKindMask) != kSection) return 0;  // fault section: fault pages
  return kSmallPage | (section_entry & (kBufferable | kCacheable)) | ((section_entry & kExecuteNever) ? 1u : 0u) |
         (((section_entry >> 10) & 3u) << 4) | (((section_entry >> 12) & 7u) << 6);
}
static_assert(page_attrs_of_section(kSection | kApFullAccess | kTex001 | kCacheable | kBufferable) ==
                  (kSmallPage | kBufferable | kCacheable | (3u << 4) | (1u << 6)),
              "Normal write-back page: TEX 001 C 1 B 1, AP 11");
static_assert(page_attrs_of_section(kSection | kApFullAccess | kBufferable | kExecuteNever) ==
                  (kSmallPage | 1u | kBufferable | (3u << 4)),
              "Device page: XN, B, AP 11");

// 4096 entries x 1 MiB cover the 4 GiB space; TTBR0 needs 16 KiB alignment (ARM ARM B4.1.154).
// Its own NOLOAD section at the start of the zeroed segment (1 MiB aligned), so the alignment
// costs no padding; not zeroed by startup, so mmu_enable writes every entry (0 = fault: unmapped
// space aborts). The second-level tables (256 x 4 KiB pages each) need 1 KiB alignment.
// Two input sections that the linker script places in this order (first level at the 16 KiB
// boundary, the 1 KiB-aligned pages right after it: no padding).
__attribute__((section(".mmu_table"))) alignas(16384) std::uint32_t g_table[4096];
__attribute__((section(".mmu_table.pages"))) alignas(1024) std::uint32_t g_pages[kMaxPageTables][256];

// The second-level table of section `s`, made on first use from the section's current entry
// (its pages keep what the section mapped); null when every table is taken.
std::uint32_t* page_table_of(std::uint32_t s, std::size_t* used) {
  if ((g_table[s] & kEntryKindMask) == kPageTable)
    return reinterpret_cast<std::uint32_t*>(static_cast<std::uintptr_t>(g_table[s] & kPageTableAddrMask));
  if (*used == kMaxPageTables) return nullptr;
  std::uint32_t* table = g_pages[(*used)++];
  const std::uint32_t attrs = page_attrs_of_section(g_table[s]);
  for (std::uint32_t p = 0; p < 256u; ++p) table[p] = attrs == 0 ? 0u : ((s << 20) | (p << 12) | attrs);
  g_table[s] = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(table)) | kPageTable;
  return table;
}

enum class SetWayOp { kInvalidate, kClean };

// Walks every set and way of the L1 data cache (CCSIDR geometry, ARM ARM B4.1.19). The boards
// have no cache level the CPU maintains beyond L1 (the Zynq's PL310 L2 stays off).
void dcache_by_set_way(SetWayOp op) {
  std::uint32_t level0 = 0;
  asm volatile("mcr p15, 2, %0, c0, c0, 0\n isb" ::"r"(level0));  // CSSELR: L1 data cache
  std::uint32_t ccsidr;
  asm volatile("mrc p15, 1, %0, c0, c0, 0" : "=r"(ccsidr));
  const std::uint32_t line_shift = (ccsidr & 7u) + 4u;
  const std::uint32_t ways = ((ccsidr >> 3) & 0x3FFu) + 1u;
  const std::uint32_t sets = ((ccsidr >> 13) & 0x7FFFu) + 1u;
  const std::uint32_t way_shift = ways > 1 ? static_cast<std::uint32_t>(__builtin_clz(ways - 1)) : 0u;
  for (std::uint32_t way = 0; way < ways; ++way) {
    for (std::uint32_t set = 0; set < sets; ++set) {
      const std::uint32_t sw = (ways > 1 ? way << way_shift : 0u) | (set << line_shift);
      if (op == SetWayOp::kInvalidate)
        asm volatile("mcr p15, 0, %0, c7, c6, 2" ::"r"(sw));   // DCISW
      else
        asm volatile("mcr p15, 0, %0, c7, c10, 2" ::"r"(sw));  // DCCSW
    }
  }
  asm volatile("dsb" ::: "memory");
}

}  // namespace

extern "C" char __ram_start[], __ram_end[], __dma_start[], __dma_end[], __svc_guard_start[], __svc_guard_end[];

namespace {
std::uint32_t address_of(const char* p) { return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p)); }
}  // namespace

MemRegion linked_ram_region() {
  return MemRegion{address_of(__ram_start), address_of(__ram_end) - address_of(__ram_start), MemType::kNormalCached};
}

MemRegion dma_window_region() {
  return MemRegion{address_of(__dma_start), address_of(__dma_end) - address_of(__dma_start), MemType::kNormalUncached};
}

MemRegion svc_stack_guard_region() {
  return MemRegion{address_of(__svc_guard_start), address_of(__svc_guard_end) - address_of(__svc_guard_start),
                   MemType::kNoAccess};
}

std::uint32_t mmu_enable(Span<const MemRegion> regions) {
  for (const MemRegion& r : regions)
    if ((r.base | r.size) & (kPageBytes - 1u)) return 0;
  for (std::uint32_t& entry : g_table) entry = 0;
  std::size_t tables_used = 0;
  for (const MemRegion& r : regions) {
    // In 4 KiB page numbers, so that a region that ends at 4 GiB does not overflow.
    const std::uint32_t first_page = r.base >> 12;
    const std::uint32_t end_page = first_page + (r.size >> 12);
    for (std::uint32_t page = first_page; page < end_page;) {
      const std::uint32_t s = page >> 8;
      const std::uint32_t section_end = (s + 1u) << 8;
      const std::uint32_t stop = end_page < section_end ? end_page : section_end;
      if (page == (s << 8) && stop == section_end && (g_table[s] & kEntryKindMask) != kPageTable) {
        g_table[s] = (s << 20) | section_attrs(r.type);
      } else {
        std::uint32_t* table = page_table_of(s, &tables_used);
        if (table == nullptr) return 0;
        const std::uint32_t attrs = page_attrs_of_section(section_attrs(r.type));
        for (std::uint32_t p = page; p < stop; ++p) table[p & 255u] = attrs == 0 ? 0u : ((p << 12) | attrs);
      }
      page = stop;
    }
  }
  std::uint32_t mapped = 0;
  for (std::uint32_t entry : g_table) mapped += entry != 0 ? 1u : 0u;
  const std::uint32_t zero = 0;
  // Nothing cached may survive from before: invalidate TLBs (TLBIALL), I-cache (ICIALLU),
  // branch predictor (BPIALL) and the D-cache (the Cortex-A9 does not do it at reset).
  asm volatile("mcr p15, 0, %0, c8, c7, 0" ::"r"(zero));
  asm volatile("mcr p15, 0, %0, c7, c5, 0" ::"r"(zero));
  asm volatile("mcr p15, 0, %0, c7, c5, 6" ::"r"(zero));
  dcache_by_set_way(SetWayOp::kInvalidate);
  // The table was written with the D-cache off, so the walker (uncached walks: TTBR0 low
  // bits 0) sees it. TTBCR = 0: TTBR0 translates everything; DACR: domain 0 is "client", so
  // the AP bits are checked.
  const std::uint32_t ttbr0 = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(g_table));
  const std::uint32_t dacr = 1;
  asm volatile("mcr p15, 0, %0, c2, c0, 2" ::"r"(zero));   // TTBCR
  asm volatile("mcr p15, 0, %0, c2, c0, 0" ::"r"(ttbr0));  // TTBR0
  asm volatile("mcr p15, 0, %0, c3, c0, 0" ::"r"(dacr));   // DACR
  asm volatile("dsb\n isb" ::: "memory");
  // SCTLR (ARM ARM B4.1.130): M bit 0, C bit 2, Z (branch prediction) bit 11, I bit 12.
  std::uint32_t sctlr;
  asm volatile("mrc p15, 0, %0, c1, c0, 0" : "=r"(sctlr));
  sctlr |= (1u << 0) | (1u << 2) | (1u << 11) | (1u << 12);
  asm volatile("mcr p15, 0, %0, c1, c0, 0\n isb" ::"r"(sctlr) : "memory");
  return mapped;
}

bool mmu_translate(std::uint32_t va, std::uint32_t* pa) {
  std::uint32_t par;
  asm volatile("mcr p15, 0, %1, c7, c8, 0\n isb\n mrc p15, 0, %0, c7, c4, 0" : "=r"(par) : "r"(va));
  if (par & 1u) return false;  // PAR.F: the translation aborted
  *pa = (par & 0xFFFFF000u) | (va & 0xFFFu);
  return true;
}

void dcache_clean_all() { dcache_by_set_way(SetWayOp::kClean); }

}  // namespace lxg::arm
