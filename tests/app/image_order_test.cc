#include "app/image_order.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace eyeloop::app {
namespace {

using Paths = std::vector<std::string>;

TEST(ImageOrderTest, AShellGlobsOrderIsPutInTheIndexOrder) {
  // What `image-*.png` expands to.
  const Paths shell = {"d/image-0.png", "d/image-1.png", "d/image-10.png", "d/image-11.png",
                       "d/image-2.png", "d/image-3.png", "d/image-9.png"};
  EXPECT_EQ(OrderedByIndexInName(shell),
            (Paths{"d/image-0.png", "d/image-1.png", "d/image-2.png", "d/image-3.png",
                   "d/image-9.png", "d/image-10.png", "d/image-11.png"}));
  // Zero-padded names, and digits elsewhere in the path, change nothing.
  const Paths padded = {"run2/img_007.pgm", "run2/img_008.pgm", "run2/img_010.pgm"};
  EXPECT_EQ(OrderedByIndexInName(padded), padded);
  // The index may be followed by other text.
  EXPECT_EQ(OrderedByIndexInName({"view12_left.png", "view3_left.png"}),
            (Paths{"view3_left.png", "view12_left.png"}));
}

TEST(ImageOrderTest, NamesWithoutDistinctIndicesKeepTheOrderGiven) {
  const Paths no_number = {"b.png", "a.png", "c.png"};
  EXPECT_EQ(OrderedByIndexInName(no_number), no_number);
  const Paths some_without = {"image-2.png", "first.png", "image-1.png"};
  EXPECT_EQ(OrderedByIndexInName(some_without), some_without);
  const Paths repeated = {"left/3.png", "right/3.png", "left/1.png"};
  EXPECT_EQ(OrderedByIndexInName(repeated), repeated);
  EXPECT_EQ(OrderedByIndexInName({}), Paths{});
}

}  // namespace
}  // namespace eyeloop::app
