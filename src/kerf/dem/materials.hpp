#pragma once
// Materials and pair properties (paper Table 1; MODEL.md 5, 1).
#include <array>
#include <cmath>
#include <cstdint>

namespace kerf::dem {

struct Material {
  const char* name;
  double youngs;   // E [Pa]
  double poisson;  // nu
  double density;  // rho [kg/m^3]
};

enum MaterialId : std::uint8_t {
  kSilicon = 0,
  kSiliconCarbide = 1,
  kSteel = 2,
  kMaterialCount = 3
};

/// Paper Table 1 (Si's nu = 0.4 kept as printed in the paper).
inline constexpr std::array<Material, kMaterialCount> kMaterials{{
    {"Si", 165e9, 0.4, 2330.0},
    {"SiC", 450e9, 0.3, 3210.0},
    {"steel", 210e9, 0.3, 7850.0},
}};

/// 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (MODEL.md 1).
inline double effectiveModulus(const Material& a, const Material& b) {
  return 1.0 /
         ((1.0 - a.poisson * a.poisson) / a.youngs + (1.0 - b.poisson * b.poisson) / b.youngs);
}

/// Per material pair: E* (already multiplied by the stiffness scale), friction,
/// damping ratio from restitution.
struct PairProperties {
  double effectiveModulus = 0.0;
  double friction = 0.0;
  double dampingRatio = 0.0;
};

/// zeta = -ln e / sqrt(pi^2 + ln^2 e) (MODEL.md 1): the damping ratio of a linear
/// spring-dashpot whose restitution coefficient is e.
inline double dampingRatioFromRestitution(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

class PairTable {
 public:
  PairTable() = default;
  PairTable(double stiffnessScale, double friction, double restitution) {
    for (int i = 0; i < kMaterialCount; ++i)
      for (int j = 0; j < kMaterialCount; ++j)
        table_[i][j] = {stiffnessScale * effectiveModulus(kMaterials[i], kMaterials[j]), friction,
                        dampingRatioFromRestitution(restitution)};
  }
  const PairProperties& operator()(int a, int b) const { return table_[a][b]; }
  PairProperties& at(int a, int b) { return table_[a][b]; }

 private:
  std::array<std::array<PairProperties, kMaterialCount>, kMaterialCount> table_{};
};

}  // namespace kerf::dem
