#include "calib/observability.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace eyeloop::calib {
namespace {

constexpr Observability kAll[] = {Observability::kFull, Observability::kTranslationUpToLine,
                                  Observability::kRotationOnly, Observability::kUnobservable};

// The JSON spelling: scripts read these, so they may not change.
TEST(ObservabilityTest, ToStringGivesTheJsonSpellings) {
  EXPECT_EQ(ToString(Observability::kFull), "full");
  EXPECT_EQ(ToString(Observability::kTranslationUpToLine), "translation_up_to_line");
  EXPECT_EQ(ToString(Observability::kRotationOnly), "rotation_only");
  EXPECT_EQ(ToString(Observability::kUnobservable), "unobservable");
}

TEST(ObservabilityTest, DescriptionsAreDistinctSentences) {
  std::set<std::string> descriptions;
  for (Observability observability : kAll) {
    const std::string description = Describe(observability);
    EXPECT_FALSE(description.empty()) << ToString(observability);
    // A sentence for people, not the identifier again.
    EXPECT_NE(description, ToString(observability));
    EXPECT_NE(description.find(' '), std::string::npos) << description;
    descriptions.insert(description);
  }
  EXPECT_EQ(descriptions.size(), std::size(kAll));
}

TEST(ObservabilityTest, DescriptionsSayWhatIsDetermined) {
  EXPECT_NE(Describe(Observability::kFull).find("translation"), std::string::npos);
  EXPECT_NE(Describe(Observability::kTranslationUpToLine).find("line"), std::string::npos);
  EXPECT_NE(Describe(Observability::kRotationOnly).find("rotation"), std::string::npos);
  EXPECT_NE(Describe(Observability::kUnobservable).find("nothing"), std::string::npos);
}

}  // namespace
}  // namespace eyeloop::calib
