// The one resource lookup (emotune/core/resources.h): its precedence, and that a program
// in the build tree finds the source tree's resources through <build>/share/emotune.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "emotune/core/resources.h"
#include "test_support.h"

namespace fs = std::filesystem;
using emotune::resources_dir;
using emotune::shipped_resource;
using emotune::test::ScopedEnv;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_resources_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "face");
  return dir;
}
}  // namespace

TEST(Resources, TheBuildTreeFindsTheSourceTreesResources) {
  ::unsetenv("EMOTUNE_RESOURCES");
  const fs::path dir = resources_dir();
  ASSERT_FALSE(dir.empty()) << "no share/emotune above the test program";
  EXPECT_EQ(dir, fs::weakly_canonical(fs::path(EMOTUNE_BINARY_DIR) / "share" / "emotune"));
  EXPECT_TRUE(fs::equivalent(dir, fs::path(EMOTUNE_SOURCE_DIR) / "resources"));
  EXPECT_TRUE(fs::is_regular_file(shipped_resource("face/happiness.yml", nullptr)));
  EXPECT_TRUE(shipped_resource("face/no_such_model.yml", nullptr).empty());
}

TEST(Resources, TheVariablesComeFirstInTheirOrder) {
  const fs::path dir = fresh_dir("order");
  std::ofstream(dir / "face" / "happiness.yml") << "x";
  {
    const ScopedEnv folder("EMOTUNE_RESOURCES", dir.string());
    EXPECT_EQ(resources_dir(), dir);
    EXPECT_EQ(shipped_resource("face/happiness.yml", "EMOTUNE_FACE_MODEL"), dir / "face" / "happiness.yml");
    {
      // The resource's own variable wins over the folder, and is used as given.
      const ScopedEnv file("EMOTUNE_FACE_MODEL", "/elsewhere/model.yml");
      EXPECT_EQ(shipped_resource("face/happiness.yml", "EMOTUNE_FACE_MODEL"), fs::path("/elsewhere/model.yml"));
    }
    {
      const ScopedEnv empty("EMOTUNE_FACE_MODEL", "");  // empty means unset
      EXPECT_EQ(shipped_resource("face/happiness.yml", "EMOTUNE_FACE_MODEL"), dir / "face" / "happiness.yml");
    }
    // A file missing from the named folder is not looked for anywhere else.
    EXPECT_TRUE(shipped_resource("samples/astronaut.png", nullptr).empty());
  }
  {
    // A variable that names no folder is ignored, not trusted.
    const ScopedEnv missing("EMOTUNE_RESOURCES", (dir / "missing").string());
    EXPECT_NE(resources_dir(), dir / "missing");
    EXPECT_FALSE(resources_dir().empty());
  }
  fs::remove_all(dir);
}
