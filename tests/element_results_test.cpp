// ElementResults refilled at every step of a dynamic stage: the same columns as a fresh one, in
// the storage they had.
#include <gtest/gtest.h>

#include "module.h"

namespace pipelay {
namespace {

TEST(ElementResults, RefillKeepsTheStorageOfTheSameColumnsAndDropsTheRest) {
  ElementResults r;
  r.values[r.addColumn("wall tension", "N", 3)] = {1, 2, 3};
  r.values[r.addColumn("strain", "-", 3)][1] = 4;
  r.values[r.addColumn("seabed reaction", "N/m", 3)][2] = 5;
  const double* tension = r.values[0].data();
  const double* strain = r.values[1].data();

  // The same first two columns again, a different third, no fourth.
  r.refill();
  EXPECT_EQ(r.addColumn("wall tension", "N", 3), 0);
  EXPECT_EQ(r.addColumn("strain", "-", 3), 1);
  EXPECT_EQ(r.addColumn("effective tension", "N", 3), 2);
  r.finish();
  ASSERT_EQ(r.names, (std::vector<std::string>{"wall tension", "strain", "effective tension"}));
  EXPECT_EQ(r.units, (std::vector<std::string>{"N", "-", "N"}));
  EXPECT_EQ(r.values[0].data(), tension);  // kept, and zeroed for the modules to fill
  EXPECT_EQ(r.values[1].data(), strain);
  for (const std::vector<double>& column : r.values) EXPECT_EQ(column, std::vector<double>(3, 0.0));

  // Fewer columns: the rest dropped; a renamed first column starts the list afresh.
  r.refill();
  r.addColumn("wall tension", "N", 3);
  r.finish();
  EXPECT_EQ(r.names.size(), 1u);
  r.refill();
  r.addColumn("torsion", "N m", 2);
  r.finish();
  EXPECT_EQ(r.names, std::vector<std::string>{"torsion"});
  EXPECT_EQ(r.values[0].size(), 2u);
}

}  // namespace
}  // namespace pipelay
