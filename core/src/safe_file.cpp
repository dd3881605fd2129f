#include "emotune/core/safe_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace emotune {
namespace fs = std::filesystem;

FileError::FileError(const fs::path& file, const std::string& problem)
    : std::runtime_error("'" + file.string() + "': " + problem) {}

namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// An absolute lexical path without a trailing separator ("out/" and "out" compare equal).
fs::path lexical(const fs::path& p) {
  fs::path n = fs::absolute(p).lexically_normal();
  if (!n.has_filename() && n.has_relative_path()) n = n.parent_path();
  return n;
}

// Reads all of `fd` (a regular file) into `out`.
template <class Buffer>
void read_all(int fd, const fs::path& file, std::size_t size_hint, Buffer& out) {
  out.clear();
  out.reserve(size_hint);
  char chunk[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw FileError(file, std::string("read error: ") + std::strerror(error));
    }
    if (n == 0) break;
    out.insert(out.end(), chunk, chunk + n);
  }
  ::close(fd);
}

template <class Buffer>
Buffer read_regular_file(const fs::path& file) {
  check_input_file(file);
  // O_NONBLOCK: should a pipe take the file's place after the check, opening it does not
  // wait for a writer; the fstat below then refuses it.
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw FileError(file, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw FileError(file, "is not a regular file");
  }
  Buffer bytes;
  read_all(fd, file, static_cast<std::size_t>(st.st_size), bytes);
  return bytes;
}

// FNV-1a: a hash that every process computes alike (claim names are shared between runs).
std::uint64_t stable_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::atomic<unsigned> temp_counter{0};

void write_atomically(const fs::path& file, const char* data, std::size_t size, bool overwrite) {
  const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::exists(parent, ec)) throw FileError(file, "output folder " + quoted(parent) + " does not exist");
  if (!fs::is_directory(parent, ec)) throw FileError(file, "output folder " + quoted(parent) + " is not a folder");
  if (!overwrite && output_exists(file)) throw FileError(file, "already exists (use --overwrite to replace it)");

  const fs::path temp = hidden_sibling(file, "tmp", true);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(file, std::string("cannot create the file: ") + std::strerror(errno));
  std::size_t written = 0;
  int error = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, data + written, size - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : ENOSPC;
      break;
    }
    written += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0) {
    if (overwrite) {
      if (::rename(temp.c_str(), file.c_str()) != 0) error = errno;
    } else if (::link(temp.c_str(), file.c_str()) != 0) {
      // link() refuses to replace a file that appeared meanwhile: no-overwrite stays true.
      error = errno;
    }
  }
  ::unlink(temp.c_str());  // after rename it is gone already; after link, the name stays
  if (error == EEXIST) throw FileError(file, "already exists (use --overwrite to replace it)");
  if (error != 0) throw FileError(file, std::string("write failed: ") + std::strerror(error));
}

// Locks the whole of `fd` for this open file description (threads of one process
// exclude each other too, unlike classic fcntl locks). Returns 0 or errno.
int lock_exclusively(int fd) {
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  return ::fcntl(fd, F_OFD_SETLK, &lock) == 0 ? 0 : errno;
}

bool is_contended(int error) { return error == EAGAIN || error == EACCES; }

}  // namespace

// ---- Inputs -------------------------------------------------------------------------

std::string input_file_problem(const fs::path& file) {
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(file, ec);
  if (link.type() == fs::file_type::not_found) return "no such file";
  if (ec) return "cannot be read: " + ec.message();
  const fs::file_status target = fs::status(file, ec);
  if (target.type() == fs::file_type::not_found && fs::is_symlink(link)) {
    const fs::path to = fs::read_symlink(file, ec);
    return "is a dangling symbolic link (to " + quoted(to) + ", which does not exist)";
  }
  if (ec) return "cannot be read: " + ec.message();
  switch (target.type()) {
    case fs::file_type::regular: return "";
    case fs::file_type::directory: return "is a folder, not a file";
    case fs::file_type::fifo: return "is a named pipe (FIFO), not a file";
    case fs::file_type::block:
    case fs::file_type::character: return "is a device, not a file";
    case fs::file_type::socket: return "is a socket, not a file";
    default: return "is not a regular file";
  }
}

void check_input_file(const fs::path& file) {
  const std::string problem = input_file_problem(file);
  if (!problem.empty()) throw FileError(file, problem);
}

std::vector<unsigned char> read_input_file(const fs::path& file) {
  return read_regular_file<std::vector<unsigned char>>(file);
}

std::string read_input_text(const fs::path& file) { return read_regular_file<std::string>(file); }

// ---- Outputs ------------------------------------------------------------------------

bool same_file(const fs::path& a, const fs::path& b) {
  if (lexical(a) == lexical(b)) return true;
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

bool output_exists(const fs::path& file) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(file, ec));
}

void check_output_file(const fs::path& file, bool overwrite, const std::vector<fs::path>& inputs,
                       bool folder_may_be_created) {
  for (const fs::path& input : inputs)
    if (!input.empty() && same_file(file, input))
      throw FileError(file, input.string() == file.string()
                                ? "is an input; inputs are never replaced, even with --overwrite"
                                : "is the input " + quoted(input) +
                                      "; inputs are never replaced, even with --overwrite");
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw FileError(file, "is a folder");
  if (!overwrite && output_exists(file)) throw FileError(file, "already exists (use --overwrite to replace it)");
  const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!folder_may_be_created) {
    if (!fs::exists(parent, ec)) throw FileError(file, "folder " + quoted(parent) + " does not exist");
    if (!fs::is_directory(parent, ec)) throw FileError(file, quoted(parent) + " is not a folder");
    return;
  }
  fs::path existing = lexical(parent);
  while (!fs::exists(existing, ec) && existing != existing.parent_path()) existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw FileError(file, "its folder cannot be created: " + quoted(existing) + " is not a folder");
}

void check_output_inside(const fs::path& file, const fs::path& root) {
  const fs::path base = lexical(root);
  const fs::path relative = lexical(file).lexically_relative(base);
  if (relative.empty() || relative == "." || *relative.begin() == "..")
    throw FileError(file, "lies outside the output folder " + quoted(root));
  fs::path at = root;
  for (const fs::path& part : relative.parent_path()) {
    at /= part;
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(at, ec);
    if (st.type() == fs::file_type::not_found) return;  // created by the command: a real folder
    if (fs::is_symlink(st))
      throw FileError(file, quoted(at) + " is a symbolic link: outputs are never written through links");
    if (!fs::is_directory(st)) throw FileError(file, quoted(at) + " is not a folder");
  }
}

fs::path hidden_sibling(const fs::path& file, const std::string& tag, bool unique) {
  std::string name = file.filename().string();
  std::string suffix = "." + tag;
  if (unique) suffix += "-" + std::to_string(::getpid()) + "-" + std::to_string(temp_counter.fetch_add(1));
  const std::size_t room = NAME_MAX - 1 - suffix.size();  // 1: the leading '.'
  if (name.size() > room) {
    // Shortened, plus a hash of the whole name so two long names never share a sibling.
    char hash[24];
    std::snprintf(hash, sizeof hash, "~%016llx", static_cast<unsigned long long>(stable_hash(name)));
    std::size_t cut = room - std::strlen(hash);
    while (cut > 0 && (static_cast<unsigned char>(name[cut]) & 0xC0) == 0x80) --cut;  // not mid-character
    name = name.substr(0, cut) + hash;
  }
  return file.parent_path() / ("." + name + suffix);
}

void write_file_atomically(const fs::path& file, const std::vector<unsigned char>& bytes, bool overwrite) {
  write_atomically(file, reinterpret_cast<const char*>(bytes.data()), bytes.size(), overwrite);
}

void write_file_atomically(const fs::path& file, const std::string& bytes, bool overwrite) {
  write_atomically(file, bytes.data(), bytes.size(), overwrite);
}

// ---- OutputClaim --------------------------------------------------------------------

OutputClaim OutputClaim::try_claim(const fs::path& file) {
  OutputClaim claim;
  const fs::path claim_file = hidden_sibling(file, "claim", false);
  for (int attempt = 0; attempt < 8; ++attempt) {
    int fd = ::open(claim_file.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST)
      throw FileError(file, "cannot claim it (" + quoted(claim_file) + "): " + std::strerror(errno));
    const bool created = fd >= 0;
    if (!created) {
      fd = ::open(claim_file.c_str(), O_RDWR | O_CLOEXEC);
      if (fd < 0) {
        if (errno == ENOENT) continue;  // released meanwhile: try to create it again
        throw FileError(file, "cannot claim it (" + quoted(claim_file) + "): " + std::strerror(errno));
      }
    }
    const int error = lock_exclusively(fd);
    // Without lock support (some network file systems) a new claim file still excludes
    // others; an old one cannot be told from a live one, so it is left to its owner.
    if (is_contended(error) || (error != 0 && !created)) {
      ::close(fd);
      return claim;
    }
    // Locked. An old claim file counts only if it is still the one at its name (its owner
    // may have released it between our open and our lock).
    struct stat opened {}, named {};
    if (!created && (::fstat(fd, &opened) != 0 || ::stat(claim_file.c_str(), &named) != 0 ||
                     opened.st_dev != named.st_dev || opened.st_ino != named.st_ino)) {
      ::close(fd);
      continue;
    }
    claim.claim_file_ = claim_file;
    claim.fd_ = fd;
    return claim;
  }
  return claim;
}

OutputClaim::OutputClaim(OutputClaim&& other) noexcept
    : claim_file_(std::move(other.claim_file_)), fd_(other.fd_) {
  other.fd_ = -1;
}

OutputClaim& OutputClaim::operator=(OutputClaim&& other) noexcept {
  if (this != &other) {
    release();
    claim_file_ = std::move(other.claim_file_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

OutputClaim::~OutputClaim() { release(); }

void OutputClaim::release() {
  if (fd_ < 0) return;
  ::unlink(claim_file_.c_str());  // before the lock goes: a waiting run then sees it gone
  ::close(fd_);
  fd_ = -1;
}

}  // namespace emotune
