// The configuration key registry (the keys of MODEL.md 1-10): every key with its field, unit,
// meaning and allowed values. Every numeric key has a lower and an upper bound:
// the comment above each entry gives the reason; each bound admits every preset, example
// study and documented run. Cross-key rules are in checks.cpp.
#include <fmt/format.h>

#include "kerf/config/registry.hpp"
#include "kerf/dem/contact_law.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/saw/params.hpp"

namespace kerf::config {
namespace detail {

std::string Range::text() const {
  const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
  if (hasLo && hasHi)
    return fmt::format("in {}{}, {}{}", loOpen ? '(' : '[', lo, hi, hiOpen ? ')' : ']');
  if (hasLo) return fmt::format("{} {}", loOpen ? ">" : ">=", lo);
  if (hasHi) return fmt::format("{} {}", hiOpen ? "<" : "<=", hi);
  return "any finite number";
}

namespace {
constexpr Range anyNumber() {
  return {};
}
constexpr Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
constexpr Range openClosed(double lo, double hi) {
  return {lo, hi, true, false};
}
constexpr Range closedOpen(double lo, double hi) {
  return {lo, hi, false, true};
}
// Seeds up to 2^53: exact as doubles (range checks) and as TOML (signed 64-bit) integers.
constexpr Range seedRange() {
  return {0.0, 9007199254740992.0, false, false};
}

const std::vector<std::string>* gritChoices() {
  return &allowedGrits();
}
const std::vector<std::string>* shapeChoices() {
  return &allowedShapes();
}
const std::vector<std::string>* updateChoices() {
  static const std::vector<std::string> c = dem::modelNames(saw::kProfileUpdates);
  return &c;
}
const std::vector<std::string>* remeshChoices() {
  static const std::vector<std::string> c = dem::modelNames(saw::kRemeshes);
  return &c;
}
const std::vector<std::string>* lawChoices() {
  static const std::vector<std::string> c = dem::modelNames(dem::kNormalModels);
  return &c;
}
const std::vector<std::string>* dampingChoices() {
  static const std::vector<std::string> c = dem::modelNames(dem::kDampingModels);
  return &c;
}
const std::vector<std::string>* tangentialChoices() {
  static const std::vector<std::string> c = dem::modelNames(dem::kTangentialModels);
  return &c;
}
const std::vector<std::string>* wireRemovalChoices() {
  static const std::vector<std::string> c = dem::modelNames(saw::kWireRemovals);
  return &c;
}
const std::vector<std::string>* eventForceChoices() {
  static const std::vector<std::string> c = dem::modelNames(saw::kEventForces);
  return &c;
}
}  // namespace

// Key name and accessor from the struct member, so a key is always spelled as its field.
#define KERF_KEY(section, member) \
#section "." #member, [](Config & c) -> FieldRef { return &c.section.member; }

// Counts that size arrays have upper bounds far above any useful model (the paper: 4800
// grains, 64 wire sides, 41 partitions, 1 element, 400 steps, 4000 samples) and low enough
// that one key alone cannot ask for more memory than a machine has; the combination is
// estimated before a run (output::checkRunMemory). Physical keys span about two orders of
// magnitude either side of the paper's value where the physics allows.
const std::vector<KeySpec>& registry() {
  static const std::vector<KeySpec> keys = {
      {"name", [](Config& c) -> FieldRef { return &c.name; }, "",
       "name of the config, used for the default output directory (a file without it takes "
       "its file name)"},
      {"deviations", [](Config& c) -> FieldRef { return &c.deviations; }, "",
       "deviations from the paper's baseline, one line each (reported in summary.json)"},

      // a few F800 grains (tiny: 0.05) to 100x the paper's 1 mm
      {KERF_KEY(domain, length_mm), "mm", "periodic length L of the zone along the wire (z)",
       closed(0.01, 100)},

      {KERF_KEY(grains, grit), "",
       "FEPA grit of the SiC grains (size distribution, docs/MODEL.md 5)", anyNumber(),
       gritChoices},
      // 200x the paper's 4800; memory (output::checkRunMemory)
      {KERF_KEY(grains, count), "",
       "SiC grains in the zone (paper: 4800 F800 at L = 1 mm; other grits by eq. 8)",
       closed(1, 1e6)},
      {KERF_KEY(grains, shape), "",
       "grain shape: normal (cube), prolate (2x1x1), oblate (2x2x1) or a mixture (paper sec. 6)",
       anyNumber(), shapeChoices},
      // exact as doubles and as TOML integers
      {KERF_KEY(grains, seed), "", "random seed of grain shapes, sizes and placement", seedRange()},
      // as much debris as SiC at most (paper: up to 0.1137)
      {KERF_KEY(grains, debris_volume_fraction), "",
       "Si debris volume / SiC volume (paper: 0, 0.0567, 0.1137)", closed(0, 1)},
      {KERF_KEY(grains, replenish), "", "re-insert grains that leave through the flank ends"},
      {KERF_KEY(grains, inflow_fill), "",
       "keep the gap ahead of the wire at the inflow's grain volume fraction, with grains "
       "from behind the wire (docs/MODEL.md 5)"},
      // from three front partitions per angle down to 2 degrees (a grain's width at the front)
      {KERF_KEY(grains, inflow_sectors), "",
       "equal angles ahead of the wire in which inflow_fill keeps the inflow's fraction "
       "(docs/MODEL.md 5)",
       closed(2, 90)},
      // a fraction of the grains
      {KERF_KEY(grains, renewal_fraction), "",
       "fraction of the grains put back at random free spots in the gap after each process "
       "step, the slurry renewed between steps (docs/MODEL.md 5)",
       closed(0, 1)},
      // a cut per face of a finely cut body
      {KERF_KEY(grains, cuts), "", "random cutting planes per grain (docs/MODEL.md 5)",
       closed(0, 64)},
      // a cut of the whole extent leaves nothing
      {KERF_KEY(grains, cut_depth_normal), "",
       "largest fraction of a normal grain's extent one cut removes", closedOpen(0, 1)},
      // as cut_depth_normal
      {KERF_KEY(grains, cut_depth_elongated), "", "the same for prolate and oblate grains",
       closedOpen(0, 1)},
      // debris at 1/20 of the SiC median (0.3 um for F800) up to its size (paper: 0.5); finer
      // debris would outnumber the grains by 10^4
      {KERF_KEY(grains, debris_d50_ratio), "", "median size of the Si debris / SiC median",
       closed(0.05, 1)},
      // 12x the coarsest grit's largest grain (F230 ds3 = 82 um); the grit's ds3: cross-key
      {KERF_KEY(grains, min_diameter_um), "um",
       "lower truncation of the SiC size distribution; 0 = the grit's ds94 (reduced models only)",
       closed(0, 1000)},
      // as grains.min_diameter_um; the grit's ds94 and min_diameter_um: cross-key
      {KERF_KEY(grains, max_diameter_um), "um",
       "upper truncation of the SiC size distribution; 0 = the grit's ds3 (a diagnostic: which "
       "grains carry the wire)",
       closed(0, 1000)},
      // 10 mm, 140x quick's 70 um (one wire radius)
      {KERF_KEY(grains, zone_behind_wire_um), "um",
       "the zone ends this far behind the wire centre and moves with it (grains beyond have "
       "left); 0 = at the initial flank ends (docs/MODEL.md 5)",
       closed(0, 10000)},
      // as grains.min_diameter_um
      {KERF_KEY(grains, debris_min_diameter_um), "um",
       "lower truncation of the debris size distribution; 0 = its own ds94 (reduced models only)",
       closed(0, 1000)},

      // sawing wires are 60-180 um; the paper's 140 um / 14 to x 7
      {KERF_KEY(wire, diameter_um), "um", "wire diameter d_w", closed(10, 1000)},
      // 500x below the paper's slowest 5 m/s to 5x its fastest 20 m/s
      {KERF_KEY(wire, speed_m_s), "m/s", "axial wire speed v_w", closed(0.01, 100)},
      // the paper's 0.1-0.7 MPa / 100 and x 14
      {KERF_KEY(wire, pressure_MPa), "MPa",
       "lapping pressure p; lapping force p d_w L (docs/MODEL.md 6)", closed(0.001, 10)},
      // a triangle to 64x the paper's 64 sides
      {KERF_KEY(wire, sides), "", "sides of the polygonal prisms that build the wire",
       closed(3, 4096)},
      // the paper's 2 us / 2000 (implicit, any dt) to 1 s (undamped over any run)
      {KERF_KEY(wire, damping_time_s), "s", "lateral damping time tau_w of the wire, c = M/tau_w",
       closed(1e-9, 1)},
      // 0 (the cell's length) to 100 mm, beyond the few mm a transverse wave of the wire
      // reaches during one grain contact (docs/MODEL.md 6)
      {KERF_KEY(wire, inertia_length_mm), "mm",
       "length of wire whose mass M the cell's wire has (its damper c = M/tau_w); 0 = "
       "domain.length_mm, the cell's own",
       closed(0, 100)},
      {KERF_KEY(wire, ingot_removal), "",
       "what a wire-ingot contact removes: preston (as much per unit normal impulse as the "
       "run's grains remove per unit of theirs) or none (it only carries load)",
       anyNumber(), wireRemovalChoices},

      // 1250x the paper's 8; memory
      {KERF_KEY(ingot, flank_partitions), "", "straight partitions on each flank of the kerf",
       closed(1, 10000)},
      // a front needs 3; 400x the paper's 25
      {KERF_KEY(ingot, front_partitions), "",
       "partitions on the semicircular front (the sine fit uses them)", closed(3, 10000)},
      // the paper's 10 um / 100 to x 100
      {KERF_KEY(ingot, thickness_um), "um", "thickness of a partition brick (> any overlap)",
       closed(0.1, 1000)},
      // the paper's 1 x 1000; memory
      {KERF_KEY(ingot, elements_along_wire), "", "bricks per partition along z", closed(1, 1000)},
      // half the finest grains (F800 ds94 = 2 um) to 17x the coarsest study's 58.6 um
      {KERF_KEY(ingot, initial_gap_um), "um",
       "initial gap wire surface to kerf front, R0 = d_w/2 + gap", closed(1, 1000)},
      // 1: the semicircle; 0.05 of the narrowest gap (1 um) still leaves room for a fine
      // F800 grain at the apex side, below it the flanks would touch the wire
      {KERF_KEY(ingot, side_gap_ratio), "",
       "initial gap at the sides / initial_gap_um (front circle d_w/2 + ratio gap, centred "
       "(1 - ratio) gap ahead of the wire; 1: the semicircle about the wire)",
       closed(0.05, 1)},
      {KERF_KEY(ingot, update), "",
       "profile update: radial (the paper: vertices move radially, front elements widen) or "
       "normal (along each partition's normal with mitred joints; the earlier choice)",
       anyNumber(), updateChoices},
      {KERF_KEY(ingot, remesh), "",
       "where the profile's vertices sit between steps: material (they move with it; the whole "
       "cut stays in the profile) or window (kept on a mesh attached to the wire: the front on "
       "the layout's rays; material about R0 behind the wire's centre leaves)",
       anyNumber(), remeshChoices},

      // air (1.8e-5 Pa s) to 1000x the paper's 0.1 (a paste)
      {KERF_KEY(slurry, viscosity_Pa_s), "Pa s", "slurry viscosity eta (Stokes drag, eqs. 1-2)",
       closed(1e-5, 100)},
      {KERF_KEY(slurry, literal_shear_torque), "",
       "true: the paper's literal shear rate in the torque; false: half the vorticity"},

      // a coefficient of restitution
      {KERF_KEY(contact, restitution), "", "normal coefficient of restitution e", openClosed(0, 1)},
      // frictionless to 30x the paper's 0.3
      {KERF_KEY(contact, friction), "", "Coulomb friction coefficient mu", closed(0, 10)},
      // as contact.friction, or -1 for "the same" (validate() refuses (-1, 0))
      {KERF_KEY(contact, wire_friction), "",
       "Coulomb friction of the grain-wire contacts (steel against SiC and debris); -1 = "
       "contact.friction (docs/MODEL.md 1)",
       closed(-1, 10)},
      // 1e-6 (quick: 0.04, tests: 1e-4) to 10x the real stiffness; beyond, dt or its step count
      // leaves any run
      {KERF_KEY(contact, stiffness_scale), "",
       "factor on E* of every contact (1 = real stiffness; < 1 softer, larger dt)",
       closed(1e-6, 10)},
      // a fraction of the stability limit
      {KERF_KEY(contact, dt_safety), "",
       "C in dt = C min sqrt(m / k_ref), k_ref the law's reference stiffness (docs/MODEL.md 1)",
       openClosed(0, 1)},
      // 0 (automatic) or at most 1 us, 30000x the paper's automatic 33 ps
      {KERF_KEY(contact, dt_s), "s", "DEM time step; 0 = automatic from dt_safety",
       closed(0, 1e-6)},
      // 100x the default 1 um: more than any gap
      {KERF_KEY(contact, skin_um), "um", "Verlet skin of the neighbour list", closed(0, 100)},
      // a share of a grain's volume
      {KERF_KEY(contact, overlap_abort_fraction), "",
       "stop the run (exit 1) when an overlap exceeds this share of a grain's volume",
       openClosed(0, 1)},
      {KERF_KEY(contact, law), "",
       "normal force law: nassauer_kuna (F = k(x) E* sqrt(V delta), docs/MODEL.md 1) or volumetric "
       "(F = E* V / L_c, the earlier choice)",
       anyNumber(), lawChoices},
      {KERF_KEY(contact, damping), "",
       "normal damping: viscous (dashpot -2 zeta sqrt(m k_eff) v_n from restitution, "
       "docs/MODEL.md 1) or none (elastic contacts)",
       anyNumber(), dampingChoices},
      {KERF_KEY(contact, tangential), "",
       "tangential force: spring (k_t = 0.8 k_eff capped by friction |F_n|, docs/MODEL.md 1), "
       "none (frictionless) or axial_split (the spring capped along and across the wire apart: "
       "a diagnostic)",
       anyNumber(), tangentialChoices},
      // 1 (exact every step) to 1000: beyond, the tolerance alone decides
      {KERF_KEY(contact, geometry_refresh_steps), "",
       "k: a touching pair's overlap is computed exactly at least every k DEM steps and carried "
       "from the pair's relative motion in between (docs/MODEL.md 1); 1 = exact every step",
       closed(1, 1000)},
      // a fraction of the overlap's depth, up to half of it: beyond, a first-order overlap is
      // no approximation (at 1 its carried depth could reach zero)
      {KERF_KEY(contact, geometry_tolerance), "",
       "a carried overlap is computed exactly once the relative displacement at its centroid "
       "exceeds this fraction of its depth",
       openClosed(0, 0.5)},
      {KERF_KEY(contact, geometry_check), "",
       "diagnostic: carried contacts also evaluated on the exact overlap, the relative force "
       "error reported by kerf bench; changes no result"},

      // 1 (off) to 10^4: a long step's displacement must stay below a tenth of the skin (0.1
      // um), which at the paper's 30 ps step allows about 700 steps at 5 m/s, 10^4 at 0.3 m/s
      {KERF_KEY(integrator, long_step_ratio), "",
       "m: grains that provably touch nothing over m DEM steps take one long step of m dt "
       "under the Stokes drag (docs/MODEL.md 9); 1 = off",
       closed(1, 1e4)},

      // the paper's 3 mN / 30000 (tiny: 0.15) to x 300
      {KERF_KEY(removal, critical_force_mN), "mN", "normal force that starts a removal event",
       closed(1e-4, 1000)},
      // the paper's 1 mN / 10^5 (tiny: 0.05) to x 1000; below the critical force (cross-key)
      {KERF_KEY(removal, release_force_mN), "mN",
       "force below which an event ends (< critical_force_mN)", closed(1e-5, 1000)},
      // the paper's 2 / 200 to x 50
      {KERF_KEY(removal, alpha), "", "alpha in h = sqrt(alpha F / H) / tan(phi) (Table 2)",
       closed(0.01, 100)},
      // the paper's 13.76 / 1000 to x 700
      {KERF_KEY(removal, beta_star_um_per_N_n), "um/N^n", "beta* in c_L = beta* F^n (Table 2)",
       closed(0.01, 1e4)},
      // cube corner (35 deg) / 3.5 to above Vickers (68) and the paper's 70; h ~ 1/tan(phi)
      {KERF_KEY(removal, half_angle_deg), "deg", "indenter half angle phi (Table 2)",
       closed(10, 85)},
      // Si's 10.9 / 100 to diamond's ~100
      {KERF_KEY(removal, hardness_GPa), "GPa", "hardness H of Si (Table 2)", closed(0.1, 100)},
      // the paper's 0.85 / 8.5 to x 3.5
      {KERF_KEY(removal, n), "", "exponent n in c_L = beta* F^n (Table 2)", closed(0.1, 3)},
      // the paper's 1/7 / 140 to x 70
      {KERF_KEY(removal, crack_beta), "", "beta in crack depth l_c = (beta F / K_Ic)^(2/3)",
       closed(1e-3, 10)},
      // Si's 0.75 / 75 to steel's ~100
      {KERF_KEY(removal, toughness_MPa_sqrt_m), "MPa m^0.5", "fracture toughness K_Ic of Si",
       closed(0.01, 100)},
      {KERF_KEY(removal, event_force), "",
       "force an event records: elastic (the elastic normal force) or total (with the dashpot)",
       anyNumber(), eventForceChoices},
      // 0 (the partition hit) to 10 grain diameters (quick: 3)
      {KERF_KEY(removal, footprint_diameters), "",
       "width, in grain diameters, over which one event's V0 is spread along the profile "
       "about its contact point; 0 = all into the partition hit",
       closed(0, 10)},
      // 1 (the paper: no memory) to 1000 steps, beyond any run's evaluation window
      {KERF_KEY(removal, rate_memory_steps), "",
       "steps over which each partition's rate is averaged before the profile update (this "
       "step and the ones before it); 1 = this step's rates alone",
       closed(1, 1000)},

      // 0.1 ns (a few paper DEM steps) to 400x the paper's 25 us
      {KERF_KEY(process, period_us), "us", "DEM time per process step, Delta T", closed(1e-4, 1e4)},
      // the paper's 2 um / 20000 to x 25, below the paper wire's radius
      {KERF_KEY(process, max_depth_um), "um", "largest depth a partition moves per step, du*",
       closed(1e-4, 50)},
      // a window needs 2 steps; at most process.max_steps' bound
      {KERF_KEY(process, window_steps), "", "steps of the stationarity and evaluation window",
       closed(2, 1e7)},
      // a relative change
      {KERF_KEY(process, stationary_tolerance), "",
       "stationary when (max - min) / mean kerf width over the window is below this",
       openClosed(0, 1)},
      // 25000x the paper's 400; memory
      {KERF_KEY(process, max_steps), "", "process steps at most", closed(1, 1e7)},
      // process.max_steps' bound
      {KERF_KEY(process, min_steps), "", "process steps at least (no earlier stop)",
       closed(0, 1e7)},
      // a fraction of the window
      {KERF_KEY(process, max_wire_contact_fraction), "",
       "stationary sawing: at most this fraction of the window's steps may end with the wire "
       "resting on the ingot",
       closed(0, 1)},
      // a share of the lapping load (1: only a step that ends on the ingot counts)
      {KERF_KEY(process, wire_bearing_share), "",
       "a step counts as the wire resting on the ingot when the wire-ingot contact carried "
       "more than this share of the lapping load (or the step ended on it); 0 = any load",
       closed(0, 1)},
      // 500x the default 0.2 (1 already allows the whole feed)
      {KERF_KEY(process, max_front_lag_fraction), "",
       "stationary sawing: the wire-ingot gap's fitted drift over the window may be at most "
       "this fraction of the wire's feed (the front advances with the wire)",
       openClosed(0, 100)},
      // 100x the default 0.1 (at 2 the walls may diverge at 45 degrees)
      {KERF_KEY(process, max_kerf_widening_per_feed), "",
       "stationary sawing: the kerf width's max - min over the window must stay below this "
       "fraction of the wire's feed (the kerf has stopped widening)",
       openClosed(0, 10)},
      // a ratio (1: exact agreement, never met by a sampled rate) to 1000 (off in effect)
      {KERF_KEY(process, max_rate_ratio), "",
       "stationary sawing: the fitted sine's maximum and the volume-equivalent feed rate "
       "must each lie within this factor of the window's feed rate, either way",
       closed(1, 1000)},
      {KERF_KEY(process, require_window_fed), "",
       "stationary sawing with ingot.remesh = \"window\": the wire has fed the window length "
       "R0 + R0 / flank_partitions before the window's first step (the initial kerf has left "
       "the profile)"},

      // process.max_steps' bound
      {KERF_KEY(output, vtk_every), "",
       "VTK output every this many steps, plus start and end (0: start and end only)",
       closed(0, 1e7)},
      // 2500x the paper's 4000; memory
      {KERF_KEY(output, force_samples), "", "grain-ingot force samples kept (Fig. 9)",
       closed(0, 1e7)},
  };
  return keys;
}
#undef KERF_KEY

const KeySpec* findSpec(std::string_view key) {
  for (const auto& s : registry())
    if (s.key == key) return &s;
  return nullptr;
}

std::string_view sectionOf(std::string_view key) {
  const auto dot = key.find('.');
  return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

}  // namespace detail

const std::vector<std::string>& allowedGrits() {
  // The grits whose size data geom/ has (FEPA 42-2 micrograins), coarse to fine.
  static const std::vector<std::string> grits = [] {
    std::vector<std::string> v;
    for (const auto& g : geom::knownGrits()) v.push_back(g.name);
    return v;
  }();
  return grits;
}

const std::vector<std::string>& allowedShapes() {
  static const std::vector<std::string> shapes = {"normal", "prolate", "oblate", "mixture"};
  return shapes;
}

}  // namespace kerf::config
