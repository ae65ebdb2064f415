// The numbered names of handles whose clusters share their surfaces' name.
#include <gtest/gtest.h>

#include "cohandle/model/handle_model.h"

namespace cohandle {
namespace {

TEST(HandleNameNumbering, a_numbered_name_gives_back_its_base) {
  EXPECT_EQ(numbered_handle_name("wing-left:+x", 2), "wing-left:+x#2");
  EXPECT_EQ(numbered_handle_base(numbered_handle_name("wing-left:+x", 2)), "wing-left:+x");
  EXPECT_EQ(numbered_handle_base("spoiler#3:+y#12"), "spoiler#3:+y");
}

TEST(HandleNameNumbering, a_piece_number_or_a_plain_name_is_not_a_numbered_handle) {
  EXPECT_EQ(numbered_handle_base("body#2:+x"), "");
  EXPECT_EQ(numbered_handle_base("wheel-front-left:radial"), "");
  EXPECT_EQ(numbered_handle_base("wing-left:+x#"), "");
  EXPECT_EQ(numbered_handle_base("wing-left:+x#2b"), "");
}

}  // namespace
}  // namespace cohandle
