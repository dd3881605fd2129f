#pragma once
// What Emotune does with users' files, in one place: how every reader opens an input and
// how every command decides whether, where and how it may write an output.
//
// Inputs: only regular files (after following symbolic links) are opened. Named pipes,
// devices and sockets are refused before anything would block on them; a folder where a
// file is expected is "a folder"; a dangling link is named as one.
//
// Outputs: an existing file is replaced only when the user asked to overwrite; a file that
// is one of the command's inputs (same path or the same file through a link or a hard
// link: std::filesystem::equivalent) is never replaced; a write never leaves the folder the
// user named through a symbolic link inside it. Every command checks its outputs with
// these functions before its work starts, and writes through write_file_atomically, so a
// file is never seen half written.
//
// Thread safety: every function may be called from several threads at once; an
// OutputClaim object is used by one thread at a time.
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace emotune {

// Thrown for a file that may not be read or written; what() is "'<file>': <problem>".
class FileError : public std::runtime_error {
 public:
  FileError(const std::filesystem::path& file, const std::string& problem);
};

// ---- Inputs -------------------------------------------------------------------------

// Why `file` cannot be read as a file, or "" when it is a regular file (links followed):
// "no such file", "is a dangling symbolic link (to '<target>')", "is a folder, not a file",
// "is a named pipe (FIFO), not a file", "is a device, not a file", "is a socket, not a
// file", "cannot be read: <reason>". Never opens `file`.
std::string input_file_problem(const std::filesystem::path& file);

// Throws FileError when input_file_problem(file) is not empty.
void check_input_file(const std::filesystem::path& file);

// The whole content of the regular file `file`. Checks it as check_input_file does, then
// opens it without blocking and checks the opened file again (a pipe put in its place
// meanwhile is refused, not waited on). Throws FileError naming the file and the problem.
// read_input_text is the same, as text (bytes unchanged).
std::vector<unsigned char> read_input_file(const std::filesystem::path& file);
std::string read_input_text(const std::filesystem::path& file);

// ---- Outputs ------------------------------------------------------------------------

// True when `a` and `b` name the same file: the same absolute lexical path, or both
// exist and are the same file (std::filesystem::equivalent: links, hard links, "./").
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

// True when `file` exists as a directory entry (a dangling symbolic link counts).
bool output_exists(const std::filesystem::path& file);

// Checks, before any work, that a command may write `file`:
//   - it is none of `inputs` (same_file; empty paths are ignored), whatever `overwrite` says;
//   - it is not a folder;
//   - it does not exist, unless `overwrite`;
//   - its folder exists and is a folder (unless `folder_may_be_created`, for outputs whose
//     folders the command creates: then the nearest existing ancestor must be a folder).
// Throws FileError naming `file`.
void check_output_file(const std::filesystem::path& file, bool overwrite,
                       const std::vector<std::filesystem::path>& inputs = {},
                       bool folder_may_be_created = false);

// Checks that `file` lies inside the folder `root` the user named, lexically (no ".."
// leaves it), and that no existing entry between `root` and `file` (exclusive) is a
// symbolic link or a non-folder, so a write to `file` cannot land outside `root`.
// `root` itself may be a link. Throws FileError naming `file`.
void check_output_inside(const std::filesystem::path& file, const std::filesystem::path& root);

// A hidden name beside `file` for a temporary of kind `tag` ("tmp", "claim"):
// ".<name>.<tag>-<pid>-<n>" with <name> shortened (at a UTF-8 character boundary, plus a
// hash of the whole name, so two long names never share a sibling) so the whole name
// stays within NAME_MAX (255 bytes). `unique` adds "-<pid>-<n>"; without it the name is
// the same for the same `file` in every process (what OutputClaim needs).
std::filesystem::path hidden_sibling(const std::filesystem::path& file, const std::string& tag, bool unique);

// Writes `bytes` to a temporary file beside `file`, then moves it into place: with
// `overwrite` by rename (replacing a file, or a link itself, never a link's target),
// without it by link, which refuses a file that appeared meanwhile. Nothing is left
// behind on failure. Throws FileError naming `file` for: a missing or non-folder parent,
// an existing `file` without `overwrite`, any write error (disk full, ...).
void write_file_atomically(const std::filesystem::path& file, const std::vector<unsigned char>& bytes,
                           bool overwrite);
void write_file_atomically(const std::filesystem::path& file, const std::string& bytes, bool overwrite);

// An exclusive claim on producing `file`, so that several runs writing into one folder
// (two terminals, --shard jobs on a shared disk) each produce a file once: the claim is a
// hidden file beside `file` created with O_EXCL and locked (an open file description
// lock) while the claim lives. A claim left by a run that died is taken over (its lock is
// gone). Released (the claim file removed) by the destructor.
class OutputClaim {
 public:
  // Tries to claim `file`. Returns an object with claimed() false when another live
  // process holds the claim. Throws FileError when the claim file cannot be created
  // (missing folder, no permission).
  static OutputClaim try_claim(const std::filesystem::path& file);

  OutputClaim(OutputClaim&& other) noexcept;
  OutputClaim& operator=(OutputClaim&& other) noexcept;
  OutputClaim(const OutputClaim&) = delete;
  OutputClaim& operator=(const OutputClaim&) = delete;
  ~OutputClaim();

  bool claimed() const { return fd_ >= 0; }
  void release();  // removes the claim file now (also done by the destructor)

 private:
  OutputClaim() = default;
  std::filesystem::path claim_file_;
  int fd_ = -1;
};

}  // namespace emotune
