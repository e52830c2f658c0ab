#include <gtest/gtest.h>
TEST(RadioPlaceholder, Builds) { SUCCEED(); }
