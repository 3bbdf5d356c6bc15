// The shared text helpers the readers use: TSV fields.
#include "speaku2/core/text.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace speaku2::core {
namespace {

using Fields = std::vector<std::string>;

TEST(SplitTabs, KeepsEmptyFieldsAndSpaces) {
  EXPECT_EQ(splitTabs("a\tb c\t\td"), (Fields{"a", "b c", "", "d"}));
  EXPECT_EQ(splitTabs("\ta\t"), (Fields{"", "a", ""}));
  EXPECT_EQ(splitTabs(""), (Fields{""}));
  EXPECT_EQ(splitTabs("one field"), (Fields{"one field"}));
}

}  // namespace
}  // namespace speaku2::core
