#pragma once
// Material removal by indentation cracking (MODEL.md 2; paper eqs. 3-7 after Moeller 2004).
// A contact event of maximum normal force F removes V0(F); per partition the removed volumes
// give a rate (eq. 4), the largest rate sets the scale (eq. 5) and each partition moves by its
// depth (eq. 6). SI units throughout (ProcessParams converts the config's, saw/params).
#include <span>
#include <vector>

#include "kerf/saw/records.hpp"

namespace kerf::saw {

/// The constants of the model in SI (saw::removalParams converts removal.*).
struct RemovalParams {
  double criticalForce = 0.0;  // N: an event opens above it (paper: 3 mN)
  double releaseForce = 0.0;   // N: an open event closes below it (paper: 1 mN)
  double betaStar = 0.0;       // m / N^n
  double exponent = 0.0;       // n
  double alpha = 0.0;
  double hardness = 0.0;  // Pa
  double tanPhi = 0.0;    // tan of the indenter's half angle
  double crackBeta = 0.0;
  double toughness = 0.0;  // Pa sqrt(m)
};

struct RemovalModel {
  explicit RemovalModel(const RemovalParams& p);

  double criticalForce = 0.0;  // N: an event opens above it (paper: 3 mN)
  double releaseForce = 0.0;   // N: an open event closes below it (paper: 1 mN)

  /// Lateral crack length c_L = beta* F^n [m].
  double lateralCrack(double F) const;
  /// Indentation depth h = sqrt(alpha F / H) / tan(phi) [m].
  double indentDepth(double F) const;
  /// Removed volume, eq. 3: V0 = pi alpha^1/2 beta*^2 F^((4n+1)/2) / (2 tan(phi) H^1/2)
  /// (== pi/2 c_L^2 h) [m^3]. Zero for F <= 0.
  double removedVolume(double F) const;
  /// Median crack depth, eq. 7: l_c = (beta F / K_Ic)^(2/3) [m].
  double crackDepth(double F) const;

 private:
  double betaStar_;  // m / N^n
  double exponent_;  // n
  double alpha_;
  double hardness_;  // Pa
  double tanPhi_;
  double volumeCoeff_;  // eq. 3 prefactor, m^3 / N^((4n+1)/2)
  double crackBeta_;
  double toughness_;  // Pa sqrt(m)
};

/// The result of one removal step (eqs. 4-6), buffers reused between steps.
struct RemovalStep {
  std::vector<double> rate;   // r_k [m/s]: removed volume per area and time
  std::vector<double> depth;  // du_k [m]: outward move of partition k this step
  double scale = 0.0;         // s = du* / (r_max dT) [-]; 0 when nothing moves
  double maxRate = 0.0;       // r_max [m/s]
  bool moved = false;         // false: no event anywhere, the profile stays
};

/// rate_k = sumV0_k / (A_k dT) (eq. 4); s = du*/(r_max dT) (eq. 5); du_k = r_k s dT (eq. 6),
/// evaluated as du* (r_k / r_max) so the largest depth is du* to the last bit.
/// sumV0 [m^3] and area [m^2] per partition, period dT [s], maxDepth du* [m].
/// No removal anywhere (all sumV0 zero): rates and depths 0, scale 0, moved = false.
void computeRemoval(std::span<const double> sumV0, std::span<const double> area, double period,
                    double maxDepth, RemovalStep& out);
/// The scale and depths of eqs. 5-6 from given rates r_k [m/s] (computeRemoval's second
/// half): s = du*/(r_max dT), du_k = du* r_k / r_max, maxRate = r_max; out.rate is left as
/// it is. All rates zero: depths 0, scale 0, moved = false.
void depthsFromRates(std::span<const double> rate, double period, double maxDepth,
                     RemovalStep& out);
/// The rates a profile update uses with removal.rate_memory_steps = N (docs/MODEL.md 2,
/// "Rate memory"): the mean of each partition's rate over this step (`current`) and the
/// N - 1 steps before it (`earlier`: the run's partition records, oldest first; fewer at
/// the start of a run), written to `out`. N = 1: `current` itself, the paper's update.
void rememberedRates(std::span<const double> current,
                     std::span<const std::vector<PartitionRecord>> earlier, int memorySteps,
                     std::vector<double>& out);

/// Adds the volume v0 of one event to sumV0, spread over its footprint (choice, see
/// docs/MODEL.md "Footprint"): uniformly over an interval of the profile's arc length
/// `width` wide, centred on the contact point (partition `partition`, fraction `along` of
/// its length), each partition getting the share of the interval it covers. The interval
/// is clipped to the profile's ends, so the whole of v0 is always deposited. arcStart
/// (N + 1 values) holds the arc length at each vertex, arcStart[0] = 0. width <= 0: all of
/// v0 goes to `partition`.
void depositFootprint(std::span<const double> arcStart, int partition, double along, double width,
                      double v0, std::span<double> sumV0);

}  // namespace kerf::saw
