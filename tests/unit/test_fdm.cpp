#include <gtest/gtest.h>

TEST(Placeholderfdm, Builds) { SUCCEED(); }
