// The contact sub-model keys (MODEL.md §1): `contact.damping` and `contact.tangential`
// take the names of the dem tables, default to today's dashpot and spring, reject other
// names with the key, the value and the allowed names, and reach the World.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/saw/process.hpp"

namespace kerf::config {
namespace {

std::string parseError(const std::string& toml) {
  try {
    parseConfig(toml, "bad.toml");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ContactModelKeys, DefaultsAreTheViscousDashpotAndTheSpring) {
  const Config c;
  EXPECT_EQ(c.contact.damping, "viscous");
  EXPECT_EQ(c.contact.tangential, "spring");
  for (const auto& p : presets()) {
    const Config pc = presetConfig(p.name);
    EXPECT_EQ(pc.contact.damping, "viscous") << p.name;
    EXPECT_EQ(pc.contact.tangential, "spring") << p.name;
  }
}

TEST(ContactModelKeys, EveryNameOfTheTablesParsesAndOthersAreRefused) {
  for (const auto& m : dem::kDampingModels)
    EXPECT_EQ(parseConfig("[contact]\ndamping = \"" + std::string(m.name) + "\"\n", "ok.toml")
                  .contact.damping,
              m.name);
  for (const auto& m : dem::kTangentialModels)
    EXPECT_EQ(parseConfig("[contact]\ntangential = \"" + std::string(m.name) + "\"\n", "ok.toml")
                  .contact.tangential,
              m.name);
  const std::string d = parseError("[contact]\ndamping = \"hertzian\"\n");
  EXPECT_NE(d.find("contact.damping = \"hertzian\""), std::string::npos) << d;
  EXPECT_NE(d.find("viscous, none"), std::string::npos) << d;
  const std::string t = parseError("[contact]\ntangential = \"mindlin\"\n");
  EXPECT_NE(t.find("contact.tangential = \"mindlin\""), std::string::npos) << t;
  EXPECT_NE(t.find("spring, none, axial_split"), std::string::npos) << t;
}

TEST(ContactModelKeys, TheChosenModelsReachTheWorld) {
  Config c = presetConfig("tiny");
  c.contact.damping = "none";
  c.contact.tangential = "none";
  const saw::SawingProcess p(c);
  EXPECT_EQ(p.world().params().damping, dem::DampingModel::None);
  EXPECT_EQ(p.world().params().tangential, dem::TangentialModel::None);
  const saw::SawingProcess q(presetConfig("tiny"));
  EXPECT_EQ(q.world().params().damping, dem::DampingModel::Viscous);
  EXPECT_EQ(q.world().params().tangential, dem::TangentialModel::Spring);
}

}  // namespace
}  // namespace kerf::config
