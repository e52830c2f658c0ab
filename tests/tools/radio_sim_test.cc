#include <gtest/gtest.h>
TEST(Placeholder, radio_sim_test) { SUCCEED(); }
