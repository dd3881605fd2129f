#pragma once
// How an Emotune program asks the C library to manage its memory.
namespace emotune {

// Keeps freed memory in the process for reuse instead of returning every large block to
// the system at once. Editing a 12 MP photo goes through several 36 MB buffers (decoded
// pixels, the JPEG source, the render); glibc maps each block over 32 MiB afresh and
// unmaps it on free, so each photo of a batch paid a page fault for every 4 KiB of every
// buffer, which on virtual machines costs as much as the edit itself (docs/BENCHMARKS.md,
// "Face editing"). Programs call this once at start-up, before starting threads; a library
// never does, as the setting is the whole process's.
// ensures: with glibc, blocks up to 1 GiB come from the heap and up to 2 GiB of freed
//   memory stays in it; the peak memory is that of the largest photo in flight, as before,
//   but it is not given back until the program ends. Other C libraries: no effect.
// Thread safety: not safe while other threads allocate.
void reuse_freed_memory();

}  // namespace emotune
