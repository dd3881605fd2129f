// What Emotune does with users' files: inputs that are not regular files are refused
// without blocking, outputs follow one rule (new files, or --overwrite; never an input;
// never through a link out of the named folder), temporary names fit NAME_MAX, and an
// exclusive claim lets several runs share one output folder.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <set>

#include "emotune/core/safe_file.h"

namespace fs = std::filesystem;
using namespace emotune;

namespace {

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

// The message of the FileError `f` throws ("" if it throws none).
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

bool is_utf8(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || i + n > text.size()) return false;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return false;
    i += n;
  }
  return true;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class SafeFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("emotune_safe_file_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

}  // namespace

TEST_F(SafeFile, NamesWhyAnInputIsNotAFile) {
  write_text(dir / "photo.jpg", "x");
  EXPECT_EQ(input_file_problem(dir / "photo.jpg"), "");
  EXPECT_EQ(input_file_problem(dir / "missing.jpg"), "no such file");
  fs::create_directories(dir / "folder.jpg");
  EXPECT_TRUE(contains(input_file_problem(dir / "folder.jpg"), "is a folder"));
  ASSERT_EQ(::mkfifo((dir / "fifo.jpg").c_str(), 0600), 0);
  EXPECT_TRUE(contains(input_file_problem(dir / "fifo.jpg"), "named pipe"));
  fs::create_symlink(dir / "gone.jpg", dir / "dangling.jpg");
  EXPECT_TRUE(contains(input_file_problem(dir / "dangling.jpg"), "dangling symbolic link"));
  fs::create_symlink(dir / "photo.jpg", dir / "link.jpg");
  EXPECT_EQ(input_file_problem(dir / "link.jpg"), "");  // a link to a photo is read through
  EXPECT_TRUE(contains(input_file_problem("/dev/null"), "device"));
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string socket_path = (dir / "s.jpg").string();
  ASSERT_LT(socket_path.size(), sizeof address.sun_path);
  std::copy(socket_path.begin(), socket_path.end(), address.sun_path);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  EXPECT_TRUE(contains(input_file_problem(dir / "s.jpg"), "socket"));
  ::close(s);
  const std::string message = refusal([&] { check_input_file(dir / "fifo.jpg"); });
  EXPECT_TRUE(contains(message, "'" + (dir / "fifo.jpg").string() + "'")) << message;
}

TEST_F(SafeFile, ReadingAPipeIsRefusedAtOnce) {
  ASSERT_EQ(::mkfifo((dir / "fifo.jpg").c_str(), 0600), 0);
  // Opening a pipe for reading blocks until a writer comes: the reader must not open it.
  auto reading = std::async(std::launch::async, [&] { return refusal([&] { read_input_file(dir / "fifo.jpg"); }); });
  ASSERT_EQ(reading.wait_for(std::chrono::seconds(10)), std::future_status::ready) << "read_input_file hangs on a FIFO";
  EXPECT_TRUE(contains(reading.get(), "named pipe"));
  write_text(dir / "a.txt", "hello");
  EXPECT_EQ(read_input_text(dir / "a.txt"), "hello");
  EXPECT_TRUE(contains(refusal([&] { read_input_text(dir); }), "is a folder"));
}

TEST_F(SafeFile, AnExistingFileIsReplacedOnlyWithOverwrite) {
  write_text(dir / "out.json", "old");
  EXPECT_TRUE(contains(refusal([&] { check_output_file(dir / "out.json", false); }), "already exists"));
  EXPECT_EQ(refusal([&] { check_output_file(dir / "out.json", true); }), "");
  EXPECT_EQ(refusal([&] { check_output_file(dir / "new.json", false); }), "");
  EXPECT_TRUE(contains(refusal([&] { write_file_atomically(dir / "out.json", std::string("new"), false); }),
                       "already exists"));
  EXPECT_EQ(bytes_of(dir / "out.json"), "old");
  write_file_atomically(dir / "out.json", std::string("new"), true);
  EXPECT_EQ(bytes_of(dir / "out.json"), "new");
  // A dangling link is an existing entry: not silently replaced either.
  fs::create_symlink(dir / "nowhere", dir / "dangling.json");
  EXPECT_TRUE(contains(refusal([&] { check_output_file(dir / "dangling.json", false); }), "already exists"));
}

TEST_F(SafeFile, AnInputIsNeverReplacedEvenWithOverwrite) {
  write_text(dir / "photo.jpg", "photo");
  fs::create_directories(dir / "sub");
  fs::create_symlink(dir / "photo.jpg", dir / "link.jpg");
  fs::create_hard_link(dir / "photo.jpg", dir / "hard.jpg");
  for (const fs::path& output : {dir / "photo.jpg", dir / "sub" / ".." / "photo.jpg", dir / "link.jpg", dir / "hard.jpg"}) {
    const std::string message = refusal([&] { check_output_file(output, true, {dir / "photo.jpg"}); });
    EXPECT_TRUE(contains(message, "never replaced")) << output << ": " << message;
  }
  // The input named through a link is the same file as its target.
  EXPECT_TRUE(contains(refusal([&] { check_output_file(dir / "photo.jpg", true, {dir / "link.jpg"}); }),
                       "never replaced"));
  EXPECT_EQ(refusal([&] { check_output_file(dir / "other.jpg", true, {dir / "photo.jpg", ""}); }), "");
  EXPECT_EQ(bytes_of(dir / "photo.jpg"), "photo");
}

TEST_F(SafeFile, AnOutputNeedsAFolderAndIsNotOne) {
  EXPECT_TRUE(contains(refusal([&] { check_output_file(dir / "missing" / "r.json", true); }), "does not exist"));
  EXPECT_EQ(refusal([&] { check_output_file(dir / "missing" / "r.json", true, {}, true); }), "");
  write_text(dir / "file", "x");
  EXPECT_TRUE(contains(refusal([&] { check_output_file(dir / "file" / "r.json", true); }), "not a folder"));
  EXPECT_TRUE(contains(refusal([&] { check_output_file(dir / "file" / "a" / "r.json", true, {}, true); }),
                       "cannot be created"));
  EXPECT_TRUE(contains(refusal([&] { check_output_file(dir, true); }), "is a folder"));
}

TEST_F(SafeFile, AWriteNeverLeavesTheNamedFolderThroughALink) {
  fs::create_directories(dir / "out");
  fs::create_directories(dir / "elsewhere");
  EXPECT_EQ(refusal([&] { check_output_inside(dir / "out" / "a" / "b.jpg", dir / "out"); }), "");
  EXPECT_EQ(refusal([&] { check_output_inside(dir / "out" / "b.jpg", dir / "out/"); }), "");
  EXPECT_TRUE(contains(refusal([&] { check_output_inside(dir / "out" / ".." / "src" / "a.jpg", dir / "out"); }),
                       "outside"));
  EXPECT_TRUE(contains(refusal([&] { check_output_inside(dir / "out", dir / "out"); }), "outside"));
  fs::create_directory_symlink(dir / "elsewhere", dir / "out" / "sub");
  EXPECT_TRUE(contains(refusal([&] { check_output_inside(dir / "out" / "sub" / "b.jpg", dir / "out"); }),
                       "symbolic link"));
  // The folder the user named may itself be a link.
  fs::create_directory_symlink(dir / "elsewhere", dir / "named");
  EXPECT_EQ(refusal([&] { check_output_inside(dir / "named" / "b.jpg", dir / "named"); }), "");
}

TEST_F(SafeFile, ReplacingALinkReplacesTheLinkNotItsTarget) {
  write_text(dir / "target.json", "keep");
  fs::create_symlink(dir / "target.json", dir / "link.json");
  write_file_atomically(dir / "link.json", std::string("new"), true);
  EXPECT_EQ(bytes_of(dir / "target.json"), "keep");
  EXPECT_FALSE(fs::is_symlink(dir / "link.json"));
  EXPECT_EQ(bytes_of(dir / "link.json"), "new");
}

TEST_F(SafeFile, TemporaryNamesStayWithinNameMaxForLongNames) {
  std::set<std::string> claims;
  for (std::size_t length = 230; length <= NAME_MAX; ++length) {
    // ASCII names, and names of 2-byte characters (é) cut at a character boundary.
    const std::string ascii = std::string(length - 4, 'a') + ".jpg";
    std::string accented;
    while (accented.size() + 2 <= length - 4) accented += "\xc3\xa9";
    accented += std::string(length - 4 - accented.size(), 'b') + ".jpg";
    for (const std::string& name : {ascii, accented}) {
      ASSERT_EQ(name.size(), length);
      const fs::path temp = hidden_sibling(dir / name, "tmp", true);
      EXPECT_LE(temp.filename().string().size(), static_cast<std::size_t>(NAME_MAX)) << length;
      EXPECT_EQ(temp.parent_path(), dir);
      const std::string claim = hidden_sibling(dir / name, "claim", false).filename().string();
      EXPECT_LE(claim.size(), static_cast<std::size_t>(NAME_MAX));
      EXPECT_TRUE(is_utf8(claim)) << length;  // no character cut in half
      claims.insert(claim);
    }
    write_file_atomically(dir / ascii, std::string("x"), false);
    EXPECT_EQ(bytes_of(dir / ascii), "x") << length;
  }
  EXPECT_EQ(claims.size(), 2u * (NAME_MAX - 230 + 1));  // distinct long names, distinct claims
}

TEST_F(SafeFile, AClaimIsExclusiveAndReleased) {
  const fs::path photo = dir / "a.jpg";
  OutputClaim first = OutputClaim::try_claim(photo);
  ASSERT_TRUE(first.claimed());
  EXPECT_FALSE(OutputClaim::try_claim(photo).claimed());  // another thread or run of this process
  first.release();
  OutputClaim again = OutputClaim::try_claim(photo);
  EXPECT_TRUE(again.claimed());
  again.release();
  EXPECT_TRUE(fs::is_empty(dir));  // released claims leave nothing behind
}

TEST_F(SafeFile, AClaimOfAnotherProcessExcludesUntilItDies) {
  const fs::path photo = dir / "a.jpg";
  int to_parent[2], to_child[2];
  ASSERT_EQ(::pipe(to_parent), 0);
  ASSERT_EQ(::pipe(to_child), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputClaim claim = OutputClaim::try_claim(photo);
    const char held = claim.claimed() ? 'y' : 'n';
    (void)!::write(to_parent[1], &held, 1);
    char go = 0;
    (void)!::read(to_child[0], &go, 1);
    ::_exit(0);  // dies holding the claim: the claim file stays, its lock goes
  }
  char held = 0;
  ASSERT_EQ(::read(to_parent[0], &held, 1), 1);
  ASSERT_EQ(held, 'y');
  EXPECT_FALSE(OutputClaim::try_claim(photo).claimed());
  (void)!::write(to_child[1], "x", 1);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(fs::exists(hidden_sibling(photo, "claim", false)));  // left by the run that died
  EXPECT_TRUE(OutputClaim::try_claim(photo).claimed());             // taken over
  for (int fd : {to_parent[0], to_parent[1], to_child[0], to_child[1]}) ::close(fd);
}
