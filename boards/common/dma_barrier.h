// One barrier for every driver that shares memory with a DMA master (the GEM's descriptors,
// the DMAC's receive ring): it orders the CPU's accesses to that memory against the master's and
// against the register writes that start it or tell it to look again. Normal non-cacheable
// memory is weakly ordered (ARM ARM A3.8): without it a used or DONE bit could be seen before the
// data it guards, or a descriptor could reach memory after the write that makes the master
// fetch it. On the host (the drivers' tests against fake registers) a full fence stands in.
#pragma once

namespace lxg::fw {

inline void dma_barrier() {
#if defined(__arm__)
  asm volatile("dsb" ::: "memory");
#else
  __atomic_thread_fence(__ATOMIC_SEQ_CST);
#endif
}

}  // namespace lxg::fw
