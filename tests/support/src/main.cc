// The main() of every test binary registered with swarmtrack_add_test (in place of gtest_main).
// A binary that skipped a test and failed none prints one line that CTest's SKIP_REGULAR_EXPRESSION
// (cmake/SwarmtrackHelpers.cmake) matches, so CTest shows it as skipped. GoogleTest's own
// "[  SKIPPED ]" lines are not used for that: CTest's skip match wins over the exit code, so a binary
// with one skipped and one failed test would have been reported as skipped, its failure hidden.

#include <gtest/gtest.h>

#include <cstdio>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  const ::testing::UnitTest& u = *::testing::UnitTest::GetInstance();
  if (rc == 0 && u.skipped_test_count() > 0) {
    std::printf("swarmtrack-test: %d of %d tests skipped (see [  SKIPPED ] above), none failed\n",
                u.skipped_test_count(), u.test_to_run_count());
    std::fflush(stdout);
  }
  return rc;
}
