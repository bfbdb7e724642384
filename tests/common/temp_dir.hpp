#pragma once
// A fresh scratch directory per test: TMPDIR/kerf-<tag>-<pid>-<test name>, removed after the
// test (kept after a failure when `keepOnFailure`, to look at what was written).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace kerf::testing {

class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(std::string tag, bool keepOnFailure = false)
      : tag_(std::move(tag)), keepOnFailure_(keepOnFailure) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("kerf-" + tag_ + "-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!(keepOnFailure_ && HasFailure())) std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;

 private:
  std::string tag_;
  bool keepOnFailure_;
};

}  // namespace kerf::testing
