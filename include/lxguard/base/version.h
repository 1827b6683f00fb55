// Version of the lxguard core, firmware and tools (one number for all three: they share the core).
#pragma once

namespace lxg {
inline constexpr const char* kVersion = "0.1.0";
}  // namespace lxg
