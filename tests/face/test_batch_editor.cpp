// The batch engine: mirrored folders, a report of every photo, reruns skip what is done,
// outputs never re-read, bad folders refused, shards partition, cancel, nothing half
// written and no input changed.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <thread>

#include <sys/stat.h>


#include "emotune/face/batch_editor.h"
#include "face_edit_support.h"

namespace fs = std::filesystem;
using namespace emotune;
using emotune::test::fixture;

namespace {

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// in/a.png and in/sub/b.jpg (the sample face), in/broken.jpg (truncated), in/noface.png,
// plus files a batch must ignore: in/.hidden.png and in/notes.txt.
fs::path make_input_folder(const std::string& name) {
  const fs::path root = fs::temp_directory_path() / ("emotune_batch_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "in" / "sub");
  const cv::Mat face = emotune::test::astronaut_image();
  emotune::test::write_pixels(root / "in" / "a.png", face);
  emotune::test::write_pixels(root / "in" / "sub" / "b.jpg", face);
  fs::copy_file(fixture("face_edit/truncated.jpg"), root / "in" / "broken.jpg");
  fs::copy_file(fixture("face_edit/pattern.png"), root / "in" / "noface.png");
  fs::copy_file(fixture("face_edit/pattern.png"), root / "in" / ".hidden.png");
  std::ofstream(root / "in" / "notes.txt") << "not a photo";
  return root;
}

std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = bytes_of(e.path());
  return files;
}

std::map<std::string, const BatchItem*> by_input(const BatchReport& report, const fs::path& in) {
  std::map<std::string, const BatchItem*> items;
  for (const BatchItem& item : report.items) items[fs::relative(item.input, in).string()] = &item;
  return items;
}

class BatchEditor : public ::testing::Test {
 protected:
  void SetUp() override {
    if (emotune::test::landmark_model().empty())
      GTEST_SKIP() << "SKIPPED: needs the dlib 68-point landmark model (Debian package libdlib-data)";
    static const auto shared = std::make_shared<const FaceModel>(emotune::test::synthetic_smile_model());
    model = shared;
    detector = std::make_unique<LandmarkDetector>();
  }
  std::shared_ptr<const FaceModel> model;
  std::unique_ptr<LandmarkDetector> detector;
};

}  // namespace

TEST_F(BatchEditor, MirrorsFoldersAndReportsEveryPhoto) {
  const fs::path root = make_input_folder("mirror");
  const auto inputs_before = snapshot(root / "in");
  BatchSettings settings;
  settings.recursive = true;
  settings.jobs = 2;
  std::size_t last_done = 0;
  const BatchReport report = run_batch(root / "in", root / "out", settings, model, *detector,
                                       [&](std::size_t done, std::size_t) { last_done = done; });
  ASSERT_EQ(report.items.size(), 4u);
  EXPECT_EQ(last_done, 4u);
  const auto items = by_input(report, root / "in");
  EXPECT_EQ(items.at("a.png")->status, BatchStatus::kDone);
  EXPECT_EQ(items.at("sub/b.jpg")->status, BatchStatus::kDone);
  EXPECT_EQ(items.at("broken.jpg")->status, BatchStatus::kFailed);
  EXPECT_NE(items.at("broken.jpg")->reason.find("broken.jpg"), std::string::npos);
  EXPECT_NE(items.at("broken.jpg")->reason.find("truncated"), std::string::npos);
  EXPECT_EQ(items.at("noface.png")->status, BatchStatus::kFailed);
  EXPECT_NE(items.at("noface.png")->reason.find("no face"), std::string::npos);
  EXPECT_TRUE(fs::exists(root / "out" / "a.png"));
  EXPECT_TRUE(fs::exists(root / "out" / "sub" / "b.jpg"));
  EXPECT_FALSE(fs::exists(root / "out" / "broken.jpg"));
  for (const auto& [name, bytes] : snapshot(root / "out")) EXPECT_NE(name[0], '.') << "temporary left: " << name;
  EXPECT_EQ(snapshot(root / "in"), inputs_before) << "an input changed";
  // Edited, not copied.
  EXPECT_GT(cv::norm(emotune::test::read_bgr(root / "out" / "a.png"), emotune::test::read_bgr(root / "in" / "a.png"),
                     cv::NORM_INF), 0);
  fs::remove_all(root);
}

TEST_F(BatchEditor, ReportsEachPhotoAsItFinishes) {
  const fs::path root = make_input_folder("finished");
  BatchSettings settings;
  settings.recursive = true;
  settings.jobs = 2;
  std::vector<BatchItem> finished;  // no lock: run_batch never calls `finished` concurrently
  const BatchReport report = run_batch(root / "in", root / "out", settings, model, *detector, {}, nullptr,
                                       [&](const BatchItem& item) { finished.push_back(item); });
  ASSERT_EQ(finished.size(), report.items.size());
  for (const BatchItem& item : report.items) {
    const auto same = std::find_if(finished.begin(), finished.end(),
                                   [&](const BatchItem& f) { return f.input == item.input; });
    ASSERT_NE(same, finished.end()) << item.input << " was not reported while the batch ran";
    EXPECT_EQ(same->status, item.status) << item.input;
    EXPECT_EQ(same->reason, item.reason) << item.input;
    EXPECT_EQ(std::count_if(finished.begin(), finished.end(), [&](const BatchItem& f) { return f.input == item.input; }), 1)
        << item.input << " reported twice";
  }
  EXPECT_EQ(std::count_if(finished.begin(), finished.end(),
                          [](const BatchItem& f) { return f.status == BatchStatus::kFailed; }),
            2);
  fs::remove_all(root);
}

TEST_F(BatchEditor, RerunSkipsWhatIsDone) {
  const fs::path root = make_input_folder("rerun");
  BatchSettings settings;
  run_batch(root / "in", root / "out", settings, model, *detector);
  const std::string first = bytes_of(root / "out" / "a.png");
  const BatchReport again = run_batch(root / "in", root / "out", settings, model, *detector);
  const auto items = by_input(again, root / "in");
  EXPECT_EQ(items.at("a.png")->status, BatchStatus::kSkipped);
  EXPECT_EQ(items.at("broken.jpg")->status, BatchStatus::kFailed);
  EXPECT_EQ(bytes_of(root / "out" / "a.png"), first);
  settings.overwrite = true;
  settings.delta = -1.0;
  const BatchReport replaced = run_batch(root / "in", root / "out", settings, model, *detector);
  EXPECT_EQ(by_input(replaced, root / "in").at("a.png")->status, BatchStatus::kDone);
  EXPECT_NE(bytes_of(root / "out" / "a.png"), first);
  fs::remove_all(root);
}

TEST_F(BatchEditor, OutputsInsideTheInputFolderAreNeverRead) {
  const fs::path root = make_input_folder("nested");
  BatchSettings settings;
  settings.recursive = true;
  run_batch(root / "in", root / "in" / "edited", settings, model, *detector);
  EXPECT_TRUE(fs::exists(root / "in" / "edited" / "a.png"));
  for (const fs::path& p : list_batch_inputs(root / "in", root / "in" / "edited", true))
    EXPECT_EQ(p.string().find("edited"), std::string::npos) << p;
  const BatchReport again = run_batch(root / "in", root / "in" / "edited", settings, model, *detector);
  EXPECT_EQ(again.items.size(), 4u);
  EXPECT_FALSE(fs::exists(root / "in" / "edited" / "edited"));
  fs::remove_all(root);
}

TEST_F(BatchEditor, RefusesBadFoldersAndShards) {
  const fs::path root = make_input_folder("refuse");
  BatchSettings settings;
  EXPECT_THROW(check_batch(root / "in", root / "in", settings), emotune::InvalidArgument);
  EXPECT_THROW(check_batch(root / "in", root / "in" / "." , settings), emotune::InvalidArgument);
  EXPECT_THROW(check_batch(root / "missing", root / "out", settings), emotune::InvalidArgument);
  // An output folder below a regular file cannot be created (root ignores permission bits).
  EXPECT_THROW(check_batch(root / "in", root / "in" / "notes.txt" / "out", settings), emotune::InvalidArgument);
  // Relative folders that do not exist yet are fine.
  EXPECT_NO_THROW(check_batch(fs::relative(root / "in"), fs::relative(root / "new" / "out"), settings));
  settings.shard_index = 2;
  settings.shard_count = 2;
  EXPECT_THROW(check_batch(root / "in", root / "out", settings), emotune::InvalidArgument);
  fs::remove_all(root);
}

TEST_F(BatchEditor, ShardsPartitionThePhotos) {
  const fs::path root = make_input_folder("shards");
  BatchSettings settings;
  settings.recursive = true;
  std::set<std::string> seen;
  std::size_t total = 0;
  for (int i = 0; i < 3; ++i) {
    settings.shard_index = i;
    settings.shard_count = 3;
    const BatchReport report = run_batch(root / "in", root / ("out" + std::to_string(i)), settings, model, *detector);
    for (const BatchItem& item : report.items) seen.insert(item.input.string());
    total += report.items.size();
  }
  EXPECT_EQ(total, 4u);
  EXPECT_EQ(seen.size(), 4u);
  fs::remove_all(root);
}

TEST_F(BatchEditor, CancelStopsNewPhotosAndAWriteErrorFailsOnlyItsPhoto) {
  const fs::path root = make_input_folder("cancel");
  BatchSettings settings;
  settings.recursive = true;
  std::atomic<bool> cancel{true};
  const BatchReport cancelled = run_batch(root / "in", root / "out", settings, model, *detector, {}, &cancel);
  EXPECT_TRUE(cancelled.cancelled);
  EXPECT_EQ(cancelled.count(BatchStatus::kSkipped), 4u);
  // out/sub is a regular file: sub/b.jpg cannot be written, the rest goes on.
  fs::create_directories(root / "out");
  std::ofstream(root / "out" / "sub") << "in the way";
  const BatchReport report = run_batch(root / "in", root / "out", settings, model, *detector);
  const auto items = by_input(report, root / "in");
  EXPECT_EQ(items.at("sub/b.jpg")->status, BatchStatus::kFailed);
  EXPECT_NE(items.at("sub/b.jpg")->reason.find("sub"), std::string::npos);
  EXPECT_EQ(items.at("a.png")->status, BatchStatus::kDone);
  fs::remove_all(root);
}

// --- users' files: links, pipes, long names, two runs into one folder ----------------

TEST_F(BatchEditor, ALinkedInputIsEditedIntoTheOutputFolderAndItsTargetKept) {
  const fs::path root = fs::temp_directory_path() / ("emotune_batch_link_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "src");
  fs::create_directories(root / "in");
  emotune::test::write_pixels(root / "src" / "a.png", emotune::test::astronaut_image());
  fs::create_symlink(root / "src" / "a.png", root / "in" / "a.png");
  const std::string original = bytes_of(root / "src" / "a.png");
  BatchSettings settings;
  settings.overwrite = true;  // even so: the link's target is an input, never an output
  const BatchReport report = run_batch(root / "in", root / "out", settings, model, *detector);
  ASSERT_EQ(report.items.size(), 1u);
  EXPECT_EQ(report.items[0].status, BatchStatus::kDone) << report.items[0].reason;
  EXPECT_EQ(report.items[0].output, root / "out" / "a.png");
  EXPECT_TRUE(fs::is_regular_file(root / "out" / "a.png"));
  EXPECT_EQ(bytes_of(root / "src" / "a.png"), original);
  EXPECT_EQ(snapshot(root / "src").size(), 1u);
  fs::remove_all(root);
}

TEST_F(BatchEditor, NoOutputIsWrittenThroughALinkInsideTheOutputFolder) {
  const fs::path root = make_input_folder("outlink");
  fs::create_directories(root / "elsewhere");
  fs::create_directories(root / "out");
  fs::create_directory_symlink(root / "elsewhere", root / "out" / "sub");
  BatchSettings settings;
  settings.recursive = true;
  settings.overwrite = true;
  const BatchReport report = run_batch(root / "in", root / "out", settings, model, *detector);
  const auto items = by_input(report, root / "in");
  EXPECT_EQ(items.at("sub/b.jpg")->status, BatchStatus::kFailed);
  EXPECT_NE(items.at("sub/b.jpg")->reason.find("symbolic link"), std::string::npos) << items.at("sub/b.jpg")->reason;
  EXPECT_TRUE(fs::is_empty(root / "elsewhere"));
  EXPECT_EQ(items.at("a.png")->status, BatchStatus::kDone);
  fs::remove_all(root);
}

TEST_F(BatchEditor, DanglingLinksAndPipesAreReportedAsFailed) {
  const fs::path root = make_input_folder("special");
  fs::create_symlink(root / "gone.png", root / "in" / "dangling.png");
  ASSERT_EQ(::mkfifo((root / "in" / "fifo.jpg").c_str(), 0600), 0);
  const BatchReport report = run_batch(root / "in", root / "out", BatchSettings{}, model, *detector);
  const auto items = by_input(report, root / "in");
  ASSERT_TRUE(items.count("dangling.png"));
  EXPECT_EQ(items.at("dangling.png")->status, BatchStatus::kFailed);
  EXPECT_NE(items.at("dangling.png")->reason.find("dangling"), std::string::npos) << items.at("dangling.png")->reason;
  ASSERT_TRUE(items.count("fifo.jpg"));
  EXPECT_EQ(items.at("fifo.jpg")->status, BatchStatus::kFailed);
  EXPECT_NE(items.at("fifo.jpg")->reason.find("named pipe"), std::string::npos) << items.at("fifo.jpg")->reason;
  EXPECT_EQ(items.at("a.png")->status, BatchStatus::kDone);
  EXPECT_FALSE(fs::exists(root / "out" / "fifo.jpg"));
  fs::remove_all(root);
}

TEST_F(BatchEditor, OutputNamesUpToNameMaxAreWritten) {
  const fs::path root = fs::temp_directory_path() / ("emotune_batch_long_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "in");
  const std::string name = std::string(240 - 4, 'n') + ".png";  // 240 bytes: the temporary used to pass 255
  const std::string longest = std::string(255 - 4, 'm') + ".png";
  emotune::test::write_pixels(root / "in" / name, emotune::test::astronaut_image());
  fs::copy_file(root / "in" / name, root / "in" / longest);
  const BatchReport report = run_batch(root / "in", root / "out", BatchSettings{}, model, *detector);
  ASSERT_EQ(report.items.size(), 2u);
  for (const BatchItem& item : report.items) EXPECT_EQ(item.status, BatchStatus::kDone) << item.reason;
  EXPECT_TRUE(fs::is_regular_file(root / "out" / name));
  EXPECT_TRUE(fs::is_regular_file(root / "out" / longest));
  fs::remove_all(root);
}

TEST_F(BatchEditor, TwoRunsIntoOneFolderEditEachPhotoOnce) {
  const fs::path root = fs::temp_directory_path() / ("emotune_batch_two_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "in");
  const cv::Mat face = emotune::test::astronaut_image();
  const int photos = 6;
  for (int i = 0; i < photos; ++i) emotune::test::write_pixels(root / "in" / ("p" + std::to_string(i) + ".png"), face);
  BatchReport first, second;
  std::thread other([&] { first = run_batch(root / "in", root / "out", BatchSettings{}, model, *detector); });
  second = run_batch(root / "in", root / "out", BatchSettings{}, model, *detector);
  other.join();
  ASSERT_EQ(first.items.size(), static_cast<std::size_t>(photos));
  ASSERT_EQ(second.items.size(), static_cast<std::size_t>(photos));
  EXPECT_EQ(first.count(BatchStatus::kFailed) + second.count(BatchStatus::kFailed), 0u);
  // Each photo done by exactly one of the runs; the other run reports it skipped.
  EXPECT_EQ(first.count(BatchStatus::kDone) + second.count(BatchStatus::kDone), static_cast<std::size_t>(photos));
  for (int i = 0; i < photos; ++i)
    EXPECT_NE(first.items[i].status, second.items[i].status) << first.items[i].input;
  EXPECT_EQ(snapshot(root / "out").size(), static_cast<std::size_t>(photos));  // and no claim left behind
  fs::remove_all(root);
}
