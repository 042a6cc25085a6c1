#include <gtest/gtest.h>

TEST(Placeholdermesher, Builds) { SUCCEED(); }
