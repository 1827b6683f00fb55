// The few C library hooks newlib-nano may reference, written so that nothing can allocate.
//
// The firmware itself calls no stdio; these exist so that a library function pulled in by the
// core (memcpy, strlen, ...) never drags in newlib's default stubs, and so that if anything
// ever asks for heap, it gets a refusal instead of memory: _sbrk fails, and there is no `end`
// symbol or heap region in the linker scripts. tools/check-firmware-symbols then fails the
// build's tests if malloc is linked at all.
#include <cerrno>
#include <cstddef>
#include <sys/stat.h>

#include "boards/common/board.h"
#include "boards/common/fault.h"
#include "hal/console.h"

extern "C" {

void* _sbrk(std::ptrdiff_t) {
  errno = ENOMEM;
  return reinterpret_cast<void*>(-1);
}

int _write(int fd, const char* buf, int len) {
  if (fd != 1 && fd != 2) {
    errno = EBADF;
    return -1;
  }
  hal::console_write(buf, static_cast<std::size_t>(len));
  return len;
}

int _read(int, char*, int) {
  errno = ENOSYS;
  return -1;
}
int _close(int) {
  errno = EBADF;
  return -1;
}
int _lseek(int, int, int) {
  errno = ESPIPE;
  return -1;
}
int _fstat(int, struct stat* st) {
  st->st_mode = S_IFCHR;
  return 0;
}
int _isatty(int fd) { return fd <= 2 ? 1 : 0; }
int _getpid() { return 1; }
int _kill(int, int) {
  errno = EINVAL;
  return -1;
}
[[noreturn]] void _exit(int status) { lxg_board_exit(status); }

// The firmware never returns through exit(), so static destructors never run: register none
// (newlib's atexit would keep a table for them).
int atexit(void (*)()) { return 0; }

// A pure virtual call or abort() is a bug: report it like an undefined instruction rather than
// letting libstdc++ reach std::terminate and its exception machinery.
[[noreturn]] void __cxa_pure_virtual() {
  hal::console_print("\nfault: pure virtual call\n");
  lxg_board_exit(lxg::fw::fault_exit_status(lxg::fw::FaultKind::kUndefined));
}
[[noreturn]] void abort() {
  hal::console_print("\nfault: abort()\n");
  lxg_board_exit(lxg::fw::fault_exit_status(lxg::fw::FaultKind::kUndefined));
}

}  // extern "C"
