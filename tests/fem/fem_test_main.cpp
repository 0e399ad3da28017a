// main() of the FE test programs: a deal.II Assert that fails in a Debug build throws (and fails
// its test) instead of aborting the whole test program (docs/fem.md).
#include <deal.II/base/exceptions.h>
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  dealii::deal_II_exceptions::disable_abort_on_exception();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
