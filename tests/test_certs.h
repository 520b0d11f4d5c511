// Throw-away TLS material for the tests of TLS, mutual TLS and tokens: tests/make_test_certs.sh
// (its path is GRASPD_MAKE_TEST_CERTS, set by the test's CMake target) writes a CA, a server
// and a client certificate and an unrelated CA into a fresh directory.
//
//   void SetUp() override { ASSERT_TRUE(MakeTestCerts("my_test", &dir_)); }
//   void TearDown() override { RemoveTestCerts(dir_); }
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <string>

#include "gtest/gtest.h"

namespace graspd::testing {

// Makes TempDir()/NAME_PID with the files tests/make_test_certs.sh lists, and sets *dir to it.
inline ::testing::AssertionResult MakeTestCerts(const std::string& name, std::string* dir) {
  *dir = ::testing::TempDir() + name + "_" + std::to_string(getpid());
  const std::string command =
      std::string("bash '") + GRASPD_MAKE_TEST_CERTS + "' '" + *dir + "' >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) {
    return ::testing::AssertionFailure() << "could not make the test certificates: " << command;
  }
  return ::testing::AssertionSuccess();
}

inline void RemoveTestCerts(const std::string& dir) {
  if (!dir.empty()) (void)std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace graspd::testing
