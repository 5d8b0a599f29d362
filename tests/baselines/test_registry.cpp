#include "vmcs/baselines/registry.hpp"

#include <gtest/gtest.h>

using namespace vmcs;

TEST(Registry, EveryListedSchemeConstructsByName) {
  const swarm::Scenario s;
  ASSERT_FALSE(baselines::schemes().empty());
  for (const auto& info : baselines::schemes()) {
    auto c = baselines::makeController(info.name, s);
    ASSERT_NE(c, nullptr) << info.name;
    EXPECT_EQ(c->name(), info.name);
    EXPECT_FALSE(info.description.empty());
  }
}

TEST(Registry, UnknownSchemeNamesTheKnownOnes) {
  try {
    (void)baselines::makeController("telepathy", swarm::Scenario{});
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("telepathy"), std::string::npos);
    EXPECT_NE(msg.find("vmcs"), std::string::npos);
  }
}
