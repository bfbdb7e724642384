#pragma once
// The full, validated simulation configuration as plain data. Field names equal the
// TOML keys that MODEL.md 1-10 document (units in the names where not SI). config/ fills
// and validates it; the core reads it. Defaults are the ones kerf ships (MODEL.md).
#include <cstdint>
#include <string>
#include <vector>

namespace kerf {

struct DomainConfig {
  double length_mm = 1.0;  // periodic length along the wire (z)
};

struct GrainsConfig {
  std::string grit = "F800";     // FEPA grit (F230..F1200 where known)
  int count = 4800;              // SiC grains in the zone
  std::string shape = "normal";  // normal | prolate | oblate | mixture
  std::uint64_t seed = 1;
  double debris_volume_fraction = 0.0;  // Si debris volume / SiC volume
  bool replenish = false;               // re-insert grains that leave the zone
  int cuts = 8;                         // random cutting planes per grain (MODEL.md 5)
  double cut_depth_normal = 0.3;        // max fraction of extent removed by a cut, normal
  double cut_depth_elongated = 0.1;     // same for prolate/oblate
  double debris_d50_ratio = 0.5;        // debris d50 / SiC d50
  double min_diameter_um = 0.0;         // > ds94: drop finer SiC grains (reduced models); 0 = none
  double max_diameter_um = 0.0;         // < ds3: drop coarser SiC grains (diagnostic); 0 = none
  double debris_min_diameter_um = 0.0;  // the same for the Si debris; 0 = none
  /// > 0: the process zone ends this far behind the wire centre (-y), following the wire;
  /// grains beyond it have left (and are re-inserted with `replenish`). 0: the zone ends
  /// at the flank ends of the initial kerf, which stay in the ingot (MODEL.md 5).
  double zone_behind_wire_um = 0.0;
  /// Keep the gap ahead of the wire's centre at the inflow's volume fraction (the initial
  /// placement's there) by moving grains from behind the wire into the angles that hold
  /// too few, every process step (docs/MODEL.md 5, "The inflow ahead of the wire").
  bool inflow_fill = false;
  /// The equal angles that the half-plane ahead of the wire's centre is split into for
  /// inflow_fill: 8 (22.5 degrees, about three front partitions) or up to 90.
  int inflow_sectors = 8;
  /// Fraction of the grains in the zone that leave with the slurry after each process step
  /// and are put back at random free spots in the gap (docs/MODEL.md 5, "Slurry renewal
  /// between steps"), in [0, 1]. 0: the grains stay (the paper's periodic cell); 1: each
  /// step starts from a fresh placement of the same grains.
  double renewal_fraction = 0.0;
};

struct WireConfig {
  double diameter_um = 140.0;
  double speed_m_s = 5.0;
  double pressure_MPa = 0.1;
  int sides = 64;
  double damping_time_s = 2e-6;  // tau_w, c = M / tau_w
  /// The length of wire whose mass M (and so whose damper c = M / tau_w) the cell's rigid
  /// wire has [mm]; 0: the cell's own length, domain.length_mm (the paper). The lapping
  /// force stays p d_w L of the cell (docs/MODEL.md 6, "Motion").
  double inertia_length_mm = 0.0;
  /// What a wire-ingot contact removes (MODEL.md 2 leaves it to kerf): "preston" (the
  /// contact stands for the unresolved fines and film between wire and ingot and removes,
  /// per unit of normal impulse, what the run's resolved grains remove per unit of their
  /// normal impulse on the ingot so far: Preston's law, calibrated in the same run) or
  /// "none" (it only carries load; the paper, which has no wire-ingot contact in its
  /// removal, default).
  std::string ingot_removal = "none";
};

struct IngotConfig {
  int flank_partitions = 8;
  int front_partitions = 25;
  double thickness_um = 10.0;
  int elements_along_wire = 1;
  double initial_gap_um = 22.0;  // R0 = d_w/2 + gap0; 22 um gives ~7.7 % for the paper case
  /// Initial gap at the sides (the flanks and the front's ends) over initial_gap_um, in
  /// (0, 1]. 1 (default): the front is a semicircle about the wire's centre. Below 1 the
  /// front circle has radius d_w/2 + ratio * gap0 and is centred (1 - ratio) gap0 ahead of
  /// the wire, so the apex gap stays gap0 while the kerf starts narrower: removal can only
  /// widen a kerf, so one that starts narrower than its stationary width can reach it.
  double side_gap_ratio = 1.0;
  /// How removal moves the profile (MODEL.md 2): "radial" (the paper: every vertex by the
  /// mean depth of its two partitions, front vertices along the ray from the wire's centre,
  /// flanks along x, so circular elements widen) or "normal" (each partition along its
  /// current normal with mitred joints; the earlier choice, kept for comparison).
  std::string update = "radial";
  /// Where the profile's vertices sit between steps (docs/MODEL.md 2, "The profile's
  /// window"): "material" (they move with the material they bound, so every part of the
  /// kerf ever cut stays in the profile) or "window" (after each step the profile is
  /// resampled on a mesh attached to the wire: front vertices on the rays from the wire's
  /// centre at the layout's angles, flank vertices at the layout's heights below it, down
  /// to the initial flank length; material further behind has left the process zone).
  std::string remesh = "material";
};

struct SlurryConfig {
  double viscosity_Pa_s = 0.1;
  bool literal_shear_torque = false;
};

struct ContactConfig {
  double restitution = 0.5;
  double friction = 0.3;
  /// Coulomb friction of the grain-wire contacts (SiC and debris against the steel wire);
  /// -1: the same as `friction` (docs/MODEL.md 1).
  double wire_friction = -1.0;
  double stiffness_scale = 1.0;
  double dt_safety = 0.1;
  double dt_s = 0.0;     // 0: automatic from dt_safety (MODEL.md 1)
  double skin_um = 1.0;  // Verlet skin of the neighbour list
  double overlap_abort_fraction =
      0.25;  // stop when an overlap exceeds this share of a grain's volume
  /// Normal force law (MODEL.md 1): "nassauer_kuna" (the paper's, F = k(x) E* sqrt(V delta))
  /// or "volumetric" (F = E* V / L_c, the earlier choice).
  std::string law = "nassauer_kuna";
  /// Normal damping (MODEL.md 1): "viscous" (the dashpot tuned to `restitution`) or "none"
  /// (elastic contacts).
  std::string damping = "viscous";
  /// Tangential force (MODEL.md 1): "spring" (incremental spring capped by Coulomb with
  /// `friction`) or "none" (frictionless).
  std::string tangential = "spring";
  /// k: a touching pair's overlap is computed exactly at least every k evaluations and carried
  /// from the pair's relative motion in between (docs/MODEL.md 1); 1 = exact every step.
  int geometry_refresh_steps = 1;
  /// A carried overlap is computed exactly as soon as the relative displacement at its
  /// centroid since the exact one exceeds this fraction of its depth.
  double geometry_tolerance = 0.05;
  /// Diagnostic: every carried contact also evaluated on the exact overlap, the relative force
  /// error recorded (`kerf bench`); changes no result.
  bool geometry_check = false;
};

struct IntegratorConfig {
  /// m: grains that provably touch nothing over m DEM steps take one long step of m dt under
  /// the Stokes drag (docs/MODEL.md 9); 1 = every grain takes every step.
  int long_step_ratio = 1;
};

struct RemovalConfig {
  double critical_force_mN = 3.0;
  double release_force_mN = 1.0;
  double alpha = 2.0;
  double beta_star_um_per_N_n = 13.76;
  double half_angle_deg = 70.0;
  double hardness_GPa = 10.9;
  double n = 0.85;
  double crack_beta = 1.0 / 7.0;
  double toughness_MPa_sqrt_m = 0.75;
  /// Force an event records (MODEL.md 2): "elastic" (the elastic normal force, default) or
  /// "total" (elastic + dashpot, the earlier choice).
  std::string event_force = "elastic";
  /// Width of the footprint over which one event's V0 is spread along the profile, in units
  /// of the grain's volume-equivalent diameter, centred on the contact point (choice, see
  /// docs/MODEL.md): the profile is the z-average of grains that tumble and drift, so no
  /// single grain digs a pocket narrower than itself. 0: all of V0 goes to the partition
  /// that was hit (the paper's literal bookkeeping, default).
  double footprint_diameters = 0.0;
  /// Steps over which each partition's rate is averaged before the profile update (choice,
  /// docs/MODEL.md 2, "Rate memory"): the scale and depths of eqs. 5-6 come from the mean
  /// rate of this step and the N - 1 before it. 1: this step's rates alone (the paper).
  int rate_memory_steps = 1;
};

struct ProcessConfig {
  double period_us = 25.0;
  double max_depth_um = 2.0;
  int window_steps = 30;
  double stationary_tolerance = 0.01;
  int max_steps = 400;
  int min_steps = 0;  // do not stop before this many steps
  /// Stationary sawing also needs the wire off the ingot: at most this fraction of the
  /// window's steps may end with the wire resting on the ingot (MODEL.md 3, choice).
  double max_wire_contact_fraction = 0.1;
  /// A step counts as the wire resting on the ingot when it ended on it or when the
  /// wire-ingot contact carried more than this share of the lapping load over the period
  /// (MODEL.md 3, choice; 0: any load at all, since a share of 0.1 lets a landing wire pass).
  double wire_bearing_share = 0.0;
  /// ... and the front must keep up with the wire: over the window the wire-ingot gap's
  /// least-squares drift may be at most this fraction of the wire's feed, either way
  /// (summary.json front_lag_fraction; MODEL.md 3, choice).
  double max_front_lag_fraction = 0.2;
  /// ... and the kerf must have stopped widening against the feed: over the window the
  /// kerf width's max - min must stay below this fraction of the wire's feed (the walls
  /// parallel within atan(value / 2), 2.9 degrees at 0.1). A kerf that starts narrower
  /// than it saws widens by tenths of a micrometre per micrometre of feed, inside the
  /// relative tolerance (1 % of 160 um) when the front advances slowly (choice).
  double max_kerf_widening_per_feed = 0.1;
  /// ... and the window's rates must agree (choice, MODEL.md 3): the fitted sine's maximum
  /// and the volume-equivalent feed rate (removal rate / (kerf width L)) each within this
  /// factor of the feed rate, either way. In a stationary state all three are the speed at
  /// which the front advances.
  double max_rate_ratio = 1.25;
  /// ... and, with ingot.remesh = "window", the window's widths must be of material the run
  /// cut: at the window's first step the wire has fed at least the profile's window length
  /// R0 + R0 / flank_partitions (R0 = d_w/2 + initial_gap_um), so every flank vertex of the
  /// initial kerf has left the profile (choice, MODEL.md 3). No effect with "material".
  bool require_window_fed = true;
};

struct OutputConfig {
  int vtk_every = 10;
  int force_samples = 4000;  // grain-ingot force samples kept for Fig. 9
};

struct Config {
  std::string name = "default";  // used for the default output directory
  DomainConfig domain;
  GrainsConfig grains;
  WireConfig wire;
  IngotConfig ingot;
  SlurryConfig slurry;
  ContactConfig contact;
  IntegratorConfig integrator;
  RemovalConfig removal;
  ProcessConfig process;
  OutputConfig output;
  std::vector<std::string> deviations;  // a preset's deviations from the paper, one line each
};

}  // namespace kerf
