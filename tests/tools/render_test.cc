#include <gtest/gtest.h>
TEST(Placeholder, render_test) { SUCCEED(); }
