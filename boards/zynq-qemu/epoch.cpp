// hal/epoch.h on the emulated board: the boot epoch in NOR flash, the one non-volatile store
// QEMU's xilinx-zynq-a9 offers a bare-metal image. The Zynq-7000's static memory controller
// maps a parallel NOR at 0xE2000000 (UG585 "Static Memory Controller", SMC CS0); QEMU models it
// as an AMD-command-set CFI flash (hw/arm/xilinx_zynq.c: pflash_cfi02 at 0xe2000000, 64 MiB,
// 128 KiB sectors, 8-bit bank, unlock addresses 0x555 / 0x2AA), backed by the file of
// `-drive if=pflash,format=raw,file=F` (64 MiB exactly) and written back to it, so the epoch
// survives QEMU exiting, as it would a power cycle. Without -drive the flash starts erased...
// to zeros (QEMU's unbacked ROM device), i.e. holds no epoch: every boot restarts at 1, and the
// boot line says so.
//
// Layout: the flash's last two sectors, each a log of 8-byte records {epoch u32 LE, ~epoch u32
// LE}, one programmed per boot into the first erased slot after the newest record. The epoch
// is the largest valid record of both. When the newest record's sector is full, the other one
// is erased and takes the next record (the full one still holds the previous epoch until then,
// so a reset during the erase loses nothing). A record half-programmed when a reset hit is
// invalid and skipped; its epoch was never used (nothing is sent before the record reads back).
#include <cstdint>

#include "boards/zynq-qemu/zynq.h"
#include "hal/clock.h"
#include "boards/common/board.h"
#include "hal/epoch.h"

namespace hal {
namespace {

constexpr std::uint32_t kFlashBase = 0xE2000000u;
constexpr std::uint32_t kFlashBytes = 64u << 20;
constexpr std::uint32_t kSectorBytes = 128u << 10;
constexpr std::uint32_t kRecordBytes = 8;
constexpr std::uint32_t kRecords = kSectorBytes / kRecordBytes;
constexpr std::uint32_t kSector[2] = {kFlashBase + kFlashBytes - 2 * kSectorBytes, kFlashBase + kFlashBytes - kSectorBytes};
constexpr const char* kStore = "zynq SMC NOR flash at 0xE2000000 (QEMU pflash), last two sectors";
constexpr std::uint64_t kProgramTimeoutUs = 10000;
constexpr std::uint64_t kEraseTimeoutUs = 5000000;


volatile std::uint8_t& byte_at(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint8_t*>(static_cast<std::uintptr_t>(address));
}

std::uint32_t word_at(std::uint32_t address) {
  std::uint32_t v = 0;
  for (std::uint32_t i = 0; i < 4; ++i) v |= std::uint32_t{byte_at(address + i)} << (8 * i);
  return v;
}

void unlock() {
  byte_at(kFlashBase + 0x555) = 0xAA;
  byte_at(kFlashBase + 0x2AA) = 0x55;
}

// Polls until the byte reads `want` (the array again, after the operation's status cycles).
bool wait_for(std::uint32_t address, std::uint8_t want, std::uint64_t timeout_us) {
  const std::uint64_t until = clock_now_us() + timeout_us;
  while (byte_at(address) != want)
    if (clock_now_us() > until) return false;
  return true;
}

bool program(std::uint32_t address, std::uint32_t value) {
  for (std::uint32_t i = 0; i < 4; ++i) {
    const auto b = static_cast<std::uint8_t>(value >> (8 * i));
    unlock();
    byte_at(kFlashBase + 0x555) = 0xA0;
    byte_at(address + i) = b;
    if (!wait_for(address + i, b, kProgramTimeoutUs)) return false;
  }
  return true;
}

bool erase(std::uint32_t sector) {
  unlock();
  byte_at(kFlashBase + 0x555) = 0x80;
  unlock();
  byte_at(sector) = 0x30;
  return wait_for(sector, 0xFF, kEraseTimeoutUs) && wait_for(sector + kSectorBytes - 1, 0xFF, kEraseTimeoutUs);
}

struct Scan {
  std::uint32_t newest = 0;   // largest valid epoch in the sector (0: none)
  std::uint32_t free = kRecords;  // first erased slot after the last used one (kRecords: full)
};

Scan scan(std::uint32_t sector) {
  Scan s;
  std::uint32_t last_used = kRecords;  // none
  for (std::uint32_t i = 0; i < kRecords; ++i) {
    const std::uint32_t a = sector + i * kRecordBytes;
    const std::uint32_t epoch = word_at(a), check = word_at(a + 4);
    if (epoch == 0xFFFFFFFFu && check == 0xFFFFFFFFu) continue;  // erased
    last_used = i;
    if (check == ~epoch && epoch != 0 && epoch > s.newest) s.newest = epoch;
  }
  s.free = last_used == kRecords ? 0 : last_used + 1;
  return s;
}

}  // namespace

}  // namespace hal

namespace lxg::fw {

const char* board_epoch_store_name() { return hal::kStore; }

std::uint32_t board_epoch_last() {
  const hal::Scan s[2] = {hal::scan(hal::kSector[0]), hal::scan(hal::kSector[1])};
  return s[0].newest > s[1].newest ? s[0].newest : s[1].newest;
}

Status board_epoch_store(std::uint32_t next) {
  using namespace hal;
  const Scan s[2] = {scan(kSector[0]), scan(kSector[1])};
  // The newest record's sector takes the next one while it has room; then the other, erased.
  std::size_t active = s[1].newest > s[0].newest ? 1 : 0;
  std::uint32_t slot = s[active].free;
  if (slot >= kRecords) {
    active = 1 - active;
    if (!erase(kSector[active])) return Status(StatusCode::kDataLoss, "epoch: the NOR sector did not erase");
    slot = 0;
  }
  const std::uint32_t at = kSector[active] + slot * kRecordBytes;
  if (!program(at, next) || !program(at + 4, ~next) || word_at(at) != next || word_at(at + 4) != ~next)
    return Status(StatusCode::kDataLoss, "epoch: the NOR record did not read back");
  return Status::ok();
}

}  // namespace lxg::fw
