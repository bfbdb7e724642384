#include "kerf/slurry/slurry_field.hpp"

#include "kerf/slurry/stokes.hpp"

namespace kerf::slurry {

void SlurryField::setProfile(std::span<const Vec2> profile, const Vec2& wireCentre) {
  profile_.assign(profile.begin(), profile.end());
  table_.build(wireCentre, params_.wireRadius, profile_);
  builtAt_ = wireCentre;
}

void SlurryField::assignDragCoefficients(dem::GrainStore& grains) const {
  const std::size_t n = grains.size();
  grains.dragLin.resize(n);
  grains.dragRot.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    grains.dragLin[i] = dragCoefficient(params_.viscosity, grains.radius[i]);
    grains.dragRot[i] = rotationalDragCoefficient(params_.viscosity, grains.radius[i]);
  }
}

void SlurryField::rebuildIfMoved(const Vec2& centre) {
  // The gap only changes with the wire position within a DEM period (the ingot is fixed).
  if ((centre - builtAt_).norm() > params_.rebuildDistance) {
    table_.build(centre, params_.wireRadius, profile_);
    builtAt_ = centre;
  }
}

void SlurryField::evaluate(dem::GrainStore& grains, const dem::WireState& wire) {
  // Called by every thread of the World's parallel region (dem::FluidField): one thread
  // rebuilds the table, then the team shares the grains (orphaned worksharing).
#pragma omp single
  rebuildIfMoved(Vec2(wire.position.x(), wire.position.y()));
  const Vec2 centre(wire.position.x(), wire.position.y());
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(grains.size());
#pragma omp for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < n; ++ii)
    evaluateGrain(grains, centre, wire.velocity.z(), static_cast<std::size_t>(ii));
}

void SlurryField::prepareStep(const dem::WireState& wire) {
  rebuildIfMoved(Vec2(wire.position.x(), wire.position.y()));
}

void SlurryField::evaluateRange(dem::GrainStore& grains, const dem::WireState& wire,
                                std::size_t begin, std::size_t end) {
  const Vec2 centre(wire.position.x(), wire.position.y());
  // Two grains at a time (couetteAtPair: the bits of two single evaluations).
  std::size_t i = begin;
  for (; i + 1 < end; i += 2) {
    const Vec2 p0(grains.pos[i].x(), grains.pos[i].y());
    const Vec2 p1(grains.pos[i + 1].x(), grains.pos[i + 1].y());
    couetteAtPair(table_, centre, params_.wireRadius, p0, p1, wire.velocity.z(),
                  params_.literalShearTorque, grains.fluidVel[i], grains.fluidRot[i],
                  grains.fluidVel[i + 1], grains.fluidRot[i + 1]);
  }
  if (i < end) evaluateGrain(grains, centre, wire.velocity.z(), i);
}

void SlurryField::evaluateGrain(dem::GrainStore& grains, const Vec2& centre, double vw,
                                std::size_t i) const {
  const Vec2 p(grains.pos[i].x(), grains.pos[i].y());
  const CouetteSample c =
      couetteAt(table_, centre, params_.wireRadius, p, vw, params_.literalShearTorque);
  grains.fluidVel[i] = c.velocity;
  grains.fluidRot[i] = c.rotation;
}

}  // namespace kerf::slurry
