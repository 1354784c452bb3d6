// app/option_groups.h and app/intrinsics_option.h: the shared options refuse what would wrap
// around or reach a third-party library as an "internal error".
#include "app/intrinsics_option.h"
#include "app/option_groups.h"

#include "test_utilities/input_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eyeloop::app {
namespace {

using test::InputErrorMessage;
using ::testing::HasSubstr;

TEST(OptionGroupsTest, TagIdAndSeedDoNotWrap) {
  EXPECT_EQ(ParseTagId("586"), 586);  // control
  EXPECT_THAT(InputErrorMessage([] { ParseTagId("4294967296"); }),
              HasSubstr("--tag-id: '4294967296' is outside 0..586 (AprilTag 36h11 ids)"));
  EXPECT_THAT(InputErrorMessage([] { ParseTagId("0x10"); }), HasSubstr("is not an integer"));
  EXPECT_EQ(ParseSeed("4294967295"), 4294967295u);  // control
  EXPECT_THAT(InputErrorMessage([] { ParseSeed("4294967296"); }),
              HasSubstr("--seed: '4294967296' is outside 0..4294967295"));
  EXPECT_THAT(InputErrorMessage([] { ParseSeed("18446744073709551617"); }),
              HasSubstr("is outside 0..4294967295"));
}

TEST(OptionGroupsTest, TagSizeIsPositiveAndPlausible) {
  EXPECT_EQ(ParseTagSize("0.08"), 0.08);  // control
  EXPECT_THAT(InputErrorMessage([] { ParseTagSize("1e300"); }),
              HasSubstr("--tag-size: 1e300 metres is more than 10"));
  EXPECT_THAT(InputErrorMessage([] { ParseTagSize("0"); }), HasSubstr("must be > 0"));
}

TEST(IntrinsicsOptionTest, TinyOrHugeFocalLengthsAreBadInput) {
  const vision::CameraIntrinsics good = ParseIntrinsicsOption("600,601,320,240");  // control
  EXPECT_EQ(good.py, 601.0);
  EXPECT_THAT(InputErrorMessage([] { ParseIntrinsicsOption("1e-10,600,320,240"); }),
              HasSubstr("--intrinsics: intrinsics: camera intrinsic px = 1e-10 px is outside "
                        "1..100000 px"));
  EXPECT_THAT(InputErrorMessage([] { ParseIntrinsicsOption("600,1e300,320,240"); }),
              HasSubstr("camera intrinsic py = 1e+300 px is outside"));
  EXPECT_THAT(InputErrorMessage([] { ParseIntrinsicsOption("600,600,1e7,240"); }),
              HasSubstr("camera intrinsic u0 = 1e+07 px is beyond +-1e+06 px"));
  EXPECT_THAT(InputErrorMessage([] { ParseIntrinsicsOption("600,600,320,240,"); }),
              HasSubstr("expected 4 comma-separated numbers"));
  EXPECT_THAT(InputErrorMessage([] { ParseIntrinsicsOption("0x258,600,320,240"); }),
              HasSubstr("'0x258' is not a finite number"));
}

}  // namespace
}  // namespace eyeloop::app
