// Stack high-water marks of every processor mode. startup.S paints every mode's stack with
// STACK_PAINT at reset, before any of them is used; the first word from the bottom that is no
// longer the paint is the deepest any code reached (an underestimate only if a frame happened
// to store the paint value itself at its deepest word).
#pragma once

#include <cstdint>

namespace lxg::fw {

// Bytes used of the SVC stack (main's) and its size.
std::uint32_t svc_stack_used_bytes();
std::uint32_t svc_stack_size_bytes();
// Prints "stack: U of S SVC stack bytes used" (what tools/bench and the boot test read), with
// `prefix` before it and `suffix` after "used".
void print_svc_stack(const char* prefix, const char* suffix);
// Prints "mode stacks: irq U of S, fiq U of S, abt U of S, und U of S, sys U of S bytes used".
void print_mode_stacks();

}  // namespace lxg::fw
