#include <gtest/gtest.h>
// Written next (issue 4).
