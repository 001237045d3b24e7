// The one search for the server's data folders (scenes, charts): candidates in order, the
// first that is a directory wins, and the source tree is the last resort.
#include "data_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace tessera::server {
namespace {

namespace fs = std::filesystem;

class DataDir : public ::testing::Test {
  protected:
    void SetUp() override {
        root_ = fs::temp_directory_path() / ("tessera-data-dir-" + std::to_string(::getpid()));
        fs::remove_all(root_);
        fs::create_directories(root_ / "a");
        fs::create_directories(root_ / "b");
        std::ofstream(root_ / "file") << "not a directory";
    }
    void TearDown() override { fs::remove_all(root_); }
    fs::path root_;
};

TEST_F(DataDir, FirstExistingDirectoryWinsAndFilesAreSkipped) {
    EXPECT_EQ(first_existing_dir({root_ / "missing", root_ / "file", root_ / "b", root_ / "a"}),
              fs::canonical(root_ / "b").string());
    EXPECT_EQ(first_existing_dir({root_ / "a" / ".." / "b"}), fs::canonical(root_ / "b").string());
    EXPECT_EQ(first_existing_dir({root_ / "missing", root_ / "file"}), "");
    EXPECT_EQ(first_existing_dir({}), "");
}

// From the test binary's folder nothing of these names exists, so the source tree is taken;
// a folder beside the binary comes before it.
TEST_F(DataDir, BesideTheBinaryComesBeforeTheSourceTree) {
    const std::string name = "tessera-data-dir-test-" + std::to_string(::getpid());
    EXPECT_EQ(default_data_dir(name, name, (root_ / "a").string()),
              fs::canonical(root_ / "a").string());
    EXPECT_EQ(default_data_dir(name, name, ""), "");
    const fs::path beside = fs::read_symlink("/proc/self/exe").parent_path() / name;
    fs::create_directory(beside);
    const std::string found = default_data_dir(name, name, (root_ / "a").string());
    fs::remove(beside);
    EXPECT_EQ(found, fs::canonical(beside.parent_path()).string() + "/" + name);
}

}  // namespace
}  // namespace tessera::server
