#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.hpp"
#include "common/paths.hpp"

namespace fs = std::filesystem;

TEST(ResolveSubjectFile, FindsByNameAndListsKnownOnesOtherwise) {
  fs::path root = fs::temp_directory_path() / "longjump_test_paths";
  fs::create_directories(root / "subjects");
  std::ofstream(root / "subjects" / "alice.toml") << "# empty\n";
  EXPECT_EQ(longjump::resolveSubjectFile("alice", root), root / "subjects" / "alice.toml");
  try {
    longjump::resolveSubjectFile("bob", root);
    FAIL() << "unknown subject accepted";
  } catch (const longjump::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one of: alice"), std::string::npos) << e.what();
  }
  EXPECT_THROW(longjump::resolveSubjectFile("missing/x.toml", root), longjump::InputError);
  fs::remove_all(root);
}
