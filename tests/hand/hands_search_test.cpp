// Where the hand descriptions are looked for: $DTGRASP_HANDS_DIR alone, else next to the
// executable (an installed binary), else the source tree; a clear error listing them all.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "hand/hand_model.h"

namespace dtgrasp::hand {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// Sets (or unsets, for nullptr) DTGRASP_HANDS_DIR for the scope.
class HandsDirEnv {
 public:
  explicit HandsDirEnv(const char* value) {
    if (const char* old = std::getenv("DTGRASP_HANDS_DIR")) old_ = old;
    if (value != nullptr) {
      setenv("DTGRASP_HANDS_DIR", value, 1);
    } else {
      unsetenv("DTGRASP_HANDS_DIR");
    }
  }
  ~HandsDirEnv() {
    if (old_.empty()) {
      unsetenv("DTGRASP_HANDS_DIR");
    } else {
      setenv("DTGRASP_HANDS_DIR", old_.c_str(), 1);
    }
  }

 private:
  std::string old_;
};

TEST(HandsSearchTest, InstalledDataNextToTheExecutableComesBeforeTheSourceTree) {
  const auto folders = HandsSearchPath("", "/opt/dtgrasp/bin/dtgrasp");
  ASSERT_EQ(folders.size(), 2u);
  EXPECT_EQ(folders[0].path, fs::path("/opt/dtgrasp/share/dtgrasp/hands"));
  EXPECT_EQ(folders[0].origin, "next to the executable");
  EXPECT_EQ(folders[1].path, fs::path(DTGRASP_SOURCE_DIR) / "hands");
  EXPECT_EQ(folders[1].origin, "the source tree");
}

TEST(HandsSearchTest, TheEnvironmentVariableIsTheOnlyFolderWhenSet) {
  const auto folders = HandsSearchPath("/somewhere/hands", "/opt/dtgrasp/bin/dtgrasp");
  ASSERT_EQ(folders.size(), 1u);
  EXPECT_EQ(folders[0].path, fs::path("/somewhere/hands"));
  EXPECT_EQ(folders[0].origin, "$DTGRASP_HANDS_DIR");
  EXPECT_EQ(HandsSearchPath("", "").size(), 1u);  // executable unknown: the source tree
}

TEST(HandsSearchTest, TheBuildTreeFindsTheSourceTreesBarrett) {
  HandsDirEnv env(nullptr);
  EXPECT_EQ(HandConfigPath("barrett"), fs::path(DTGRASP_SOURCE_DIR) / "hands/barrett/barrett.yaml");
  EXPECT_NO_THROW(HandModel::Load(HandConfigPath("barrett")));
}

TEST(HandsSearchTest, DtgraspHandsDirWins) {
  TempDir dir;
  fs::create_directories(dir / "barrett");
  for (const char* f : {"barrett.yaml", "barrett.urdf"}) {
    fs::copy_file(fs::path(DTGRASP_SOURCE_DIR) / "hands/barrett" / f, dir.path() / "barrett" / f);
  }
  HandsDirEnv env(dir.path().c_str());
  EXPECT_EQ(HandConfigPath("barrett"), dir.path() / "barrett/barrett.yaml");
}

TEST(HandsSearchTest, AMissingHandListsEveryPlaceLookedAt) {
  TempDir dir;
  {
    HandsDirEnv env(dir.path().c_str());
    DTGRASP_EXPECT_THROWS_MESSAGE(HandConfigPath("barrett"), HandError,
                                  "hand \"barrett\" not found: looked for " + (dir / "barrett/barrett.yaml").string() +
                                      " ($DTGRASP_HANDS_DIR); set DTGRASP_HANDS_DIR");
  }
  HandsDirEnv env(nullptr);
  DTGRASP_EXPECT_THROWS_MESSAGE(HandConfigPath("shadow"), HandError,
                                (fs::path(DTGRASP_SOURCE_DIR) / "hands" / "shadow" / "shadow.yaml").string() +
                                    " (the source tree)");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandConfigPath("shadow"), HandError, "(next to the executable)");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandConfigPath("sub/barrett"), HandError, "is not a folder name");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandConfigPath(".."), HandError, "is not a folder name");
  DTGRASP_EXPECT_THROWS_MESSAGE(HandConfigPath(""), HandError, "is not a folder name");
}

}  // namespace
}  // namespace dtgrasp::hand
