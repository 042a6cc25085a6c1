#include <gtest/gtest.h>

TEST(Placeholderfem, Builds) { SUCCEED(); }
