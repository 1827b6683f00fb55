/* icount-plugin: a QEMU TCG plugin that counts executed guest instructions, for tools/arm-icount.
 *
 *   qemu-arm -cpu cortex-a7 -plugin build/host/icount-plugin.so,outfile=F[,blocks=B] PROGRAM ARGS
 *
 * writes the count (decimal, one line) to F when the guest exits; with blocks=B also one line
 * "ADDRESS INSTRUCTIONS" (hex, decimal) per translated block that ran, for tools/arm-profile. Same figure as arm-icount's
 * block log (every executed translation block adds its instruction count; a block is counted
 * when it starts, as the -d exec log records it), about a hundred times faster, because the
 * count is an add the translator inlines into each block instead of a log line per block.
 * tools/bench checks the two methods agree on a real run before it uses this one.
 *
 * Debian ships QEMU with plugin support but without qemu-plugin.h, so the few declarations of
 * the plugin API (QEMU's docs/devel/tcg-plugins.rst, API version 1, QEMU 7.x) are written out
 * here. Single-threaded guests only (the counter is a plain add). */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
typedef struct {
  const char *target_name;
  struct {
    int min;
    int cur;
  } version;
  bool system_emulation;
  union {
    struct {
      int smp_vcpus;
      int max_vcpus;
    } system;
  };
} qemu_info_t;
struct qemu_plugin_tb;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op, void *ptr,
                                              uint64_t imm);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
uint64_t qemu_plugin_tb_vaddr(const struct qemu_plugin_tb *tb);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void *userdata);

#define EXPORT __attribute__((visibility("default")))

EXPORT int qemu_plugin_version = 1;

static uint64_t executed;
static char outfile[4096];
static char blockfile[4096];

/* Per translated block, for blocks=: its address and the instructions it executed. Blocks are
 * never freed (a block translated again gets a second record; the profile sums them). */
struct block {
  uint64_t address;
  uint64_t instructions;
  struct block *next;
};
static struct block *blocks;

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  const uint64_t n = qemu_plugin_tb_n_insns(tb);
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &executed, n);
  if (!blockfile[0]) return;
  struct block *b = calloc(1, sizeof *b);
  if (!b) return;
  b->address = qemu_plugin_tb_vaddr(tb);
  b->next = blocks;
  blocks = b;
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &b->instructions, n);
}

static void on_exit_cb(qemu_plugin_id_t id, void *userdata) {
  (void)id;
  (void)userdata;
  FILE *f = outfile[0] ? fopen(outfile, "w") : stderr;
  if (!f) return;
  fprintf(f, "%llu\n", (unsigned long long)executed);
  if (f != stderr) fclose(f);
  FILE *bf = blockfile[0] ? fopen(blockfile, "w") : NULL;
  if (!bf) return;
  for (const struct block *b = blocks; b; b = b->next)
    if (b->instructions) fprintf(bf, "%llx %llu\n", (unsigned long long)b->address, (unsigned long long)b->instructions);
  fclose(bf);
}

EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv) {
  if (info->system_emulation) return -1; /* user mode (qemu-arm) only */
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "outfile=", 8) == 0) snprintf(outfile, sizeof outfile, "%s", argv[i] + 8);
    else if (strncmp(argv[i], "blocks=", 7) == 0) snprintf(blockfile, sizeof blockfile, "%s", argv[i] + 7);
    else return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_exit_cb, NULL);
  return 0;
}
