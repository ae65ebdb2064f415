#include <gtest/gtest.h>

#include "cohandle/core/fnv1a.h"

using cohandle::Fnv1a;

TEST(Fnv1a, matches_the_published_test_vectors) {
  EXPECT_EQ(Fnv1a().value(), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a().add("a", 1).value(), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a().add("foobar", 6).value(), 0x85944171f73967e8ULL);
}

TEST(Fnv1a, strings_carry_their_length_so_concatenations_differ) {
  EXPECT_NE(Fnv1a().add(std::string("ab")).add(std::string("c")).value(),
            Fnv1a().add(std::string("a")).add(std::string("bc")).value());
}
