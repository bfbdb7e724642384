#pragma once
// The slurry as a force provider (MODEL.md 8, paper eqs. 1-2): Couette flow along the
// wire between the wire surface and the ingot, sampled at every grain centre.
#include <span>
#include <vector>

#include "kerf/dem/world.hpp"
#include "kerf/slurry/gap_table.hpp"

namespace kerf::slurry {

struct SlurryParams {
  double viscosity = 0.1;           // eta [Pa s]
  double wireRadius = 70e-6;        // [m]
  bool literalShearTorque = false;  // paper's literal gamma_dot instead of half the vorticity
  double rebuildDistance = 0.2e-6;  // rebuild the gap table when the wire moved this far
};

class SlurryField final : public dem::FluidField {
 public:
  explicit SlurryField(const SlurryParams& params) : params_(params) {}
  /// The ingot's inner surface (open polyline in x, y); call when it changes.
  void setProfile(std::span<const Vec2> profile, const Vec2& wireCentre);
  void evaluate(dem::GrainStore& grains, const dem::WireState& wire) override;
  /// The step's form (dem::FluidField): the table rebuild on one thread before the step,
  /// then each drifted range of grains inside the drift pass.
  void prepareStep(const dem::WireState& wire) override;
  bool evaluatesByRange() const override { return true; }
  void evaluateRange(dem::GrainStore& grains, const dem::WireState& wire, std::size_t begin,
                     std::size_t end) override;
  /// Sets the Stokes coefficients of every grain from its circumscribed radius.
  void assignDragCoefficients(dem::GrainStore& grains) const;
  const GapTable& table() const { return table_; }

 private:
  void rebuildIfMoved(const Vec2& centre);
  // The Couette flow and its rotation at grain i's centre.
  void evaluateGrain(dem::GrainStore& grains, const Vec2& centre, double vw, std::size_t i) const;

  SlurryParams params_;
  std::vector<Vec2> profile_;
  GapTable table_;
  Vec2 builtAt_ = Vec2::Zero();
};

}  // namespace kerf::slurry
