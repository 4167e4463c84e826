// The quasi-static answer of a biaxial test under the adopted reading of the paper's damping
// constants (dem::DampingReading::rates; docs/design.md, "The damping constants"), on the
// cached 8 x 8 packing at 160 kPa: doubling the strain rate, or halving or doubling every
// damping constant, moves the mobilised friction angle by less than a degree, while contacts
// damped as the engine's earlier experiments did (relaxation times of one t_s) carry a
// viscous stress that the same doubling of the rate moves several times as much. The N = 400
// convergence study is in docs/dem-experiments.md, "Damping".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/conventions.hpp"
#include "dem/biaxial_test.hpp"
#include "dem/parameters.hpp"
#include "packing_fixture.hpp"

using namespace soilprobe::dem;

namespace {

RelaxationTimes rates() { return paper_relaxation_times(DampingReading::rates); }

// A biaxial test of the small packing to 1.5 % axial strain: q/p at its rows, and the mean
// over them of the dashpots' share of q (q_viscous_Pa / q_Pa, dem/rve.hpp StressParts).
struct Curve {
  std::vector<double> q_over_p;
  double viscous_share = 0.0;
};
Curve biaxial_curve(const RelaxationTimes& d, double rate_per_ts) {
  Simulation sim = test::small_isotropic_packing();
  sim.set_control_parameters(d.alpha1, d.alpha2, d.alpha3, 0.01);
  soilprobe::loading::BiaxialCompression program;
  program.lateral_Pa = 160e3;
  program.axial_strain = 0.015;
  program.increments = 15;
  BiaxialSettings settings;
  settings.approach.alpha4 = 200;
  // The approach measures nothing: the engine's default criterion, as `soilprobe biaxial`
  // uses (under weak damping the kinetic ratio of rattlers decays slowly).
  settings.approach.relaxation = RelaxationCriterion{};
  settings.approach.relaxation.max_time_ratio = 4000;
  settings.strain_rate_per_ts = rate_per_ts;
  const soilprobe::CsvTable t = run_biaxial(sim, program, settings);
  const auto p = t.column("p_Pa"), q = t.column("q_Pa"), qv = t.column("q_viscous_Pa");
  Curve c;
  for (std::size_t k = 1; k < p.size(); ++k) {
    c.q_over_p.push_back(q[k] / p[k]);
    c.viscous_share += qv[k] / q[k];
  }
  c.viscous_share /= static_cast<double>(p.size() - 1);
  return c;
}
std::vector<double> stress_ratio_curve(const RelaxationTimes& d, double rate_per_ts) {
  return biaxial_curve(d, rate_per_ts).q_over_p;
}

// The mobilised friction angle of a curve, asin of its mean stress ratio [deg]: the measure
// the tests compare (a 64-grain curve is a stick-slip sequence row by row; its mean is not).
double mobilised_friction_deg(const std::vector<double>& q_over_p) {
  double mean = 0;
  for (double r : q_over_p) mean += r;
  mean /= static_cast<double>(q_over_p.size());
  return std::asin(mean) * 180.0 / soilprobe::kPi;
}

// The change of the mobilised friction angle when the rate doubles, and the dashpots' share
// of q at both rates.
struct RateChange {
  double friction_deg = 0.0;
  double viscous_share_slow = 0.0, viscous_share_fast = 0.0;
};
RateChange rate_change(const RelaxationTimes& d, double slow_rate) {
  const Curve slow = biaxial_curve(d, slow_rate), fast = biaxial_curve(d, 2 * slow_rate);
  return {mobilised_friction_deg(fast.q_over_p) - mobilised_friction_deg(slow.q_over_p),
          slow.viscous_share, fast.viscous_share};
}

// The biaxial tests' strain rate of the tests [per t_s] (measured on this packing, 1.5 % of
// axial strain: the mean q/p is 0.207, 0.182, 0.167, 0.159 at 4e-5, 2e-5, 1e-5, 5e-6 under the
// rates reading, 0.275, 0.235, 0.201, 0.178 with relaxation times of one t_s).
constexpr double kSlowRate = 5e-6;

}  // namespace

TEST(QuasiStatic, UnderTheRatesReadingDoublingTheRateMovesTheMobilisedFrictionByLessThanADegree) {
  const RateChange c = rate_change(rates(), kSlowRate);
  RecordProperty("friction_change_deg", std::to_string(c.friction_deg));
  std::printf("[ measured ] 8 x 8 at 160 kPa: friction %+.3f deg at twice the rate; the dashpots "
              "carry %.3g of q at %.0e/t_s, %.3g at twice it\n",
              c.friction_deg, c.viscous_share_slow, kSlowRate, c.viscous_share_fast);
  EXPECT_LT(std::abs(c.friction_deg), 1.0);
  // A faster test carries more viscous stress, never less.
  EXPECT_GT(c.friction_deg, 0.0);
  // The stress the paper means is the springs': the dashpots carry a small part of q, and a
  // part that grows with the rate (a linear dashpot under the same motion: about twice).
  EXPECT_LT(std::abs(c.viscous_share_slow), 0.02);
  EXPECT_GT(c.viscous_share_fast, 1.3 * c.viscous_share_slow);
}

TEST(QuasiStatic, UnderTheRatesReadingHalvingOrDoublingTheDampingMovesItByLessThanADegree) {
  const RelaxationTimes d = rates();
  const double reference = mobilised_friction_deg(stress_ratio_curve(d, kSlowRate));
  // Relaxation times x 2 (half the damping) and x 1/2 (twice the damping).
  const double weaker = mobilised_friction_deg(stress_ratio_curve({2 * d.alpha1, 2 * d.alpha2, 2 * d.alpha3}, kSlowRate));
  const double stronger = mobilised_friction_deg(stress_ratio_curve({d.alpha1 / 2, d.alpha2 / 2, d.alpha3 / 2}, kSlowRate));
  EXPECT_LT(std::abs(weaker - reference), 1.0) << "reference " << reference << " deg";
  EXPECT_LT(std::abs(stronger - reference), 1.0) << "reference " << reference << " deg";
  EXPECT_LT(weaker, stronger) << "more damping, more viscous stress";
}

TEST(QuasiStatic, RelaxationTimesOfOneTsMakeTheStrengthRateDependentThoughTheirDashpotsCarryLittle) {
  // The engine's earlier experiment setting (t/t_s = 1): 10x the normal and 2x the
  // tangential damping of the rates reading; the same doubling of the rate moves the
  // mobilised friction ~3x as much.
  const RateChange hard = rate_change({1.0, 1.0, 1.0}, kSlowRate);
  const RateChange soft = rate_change(rates(), kSlowRate);
  EXPECT_GT(hard.friction_deg, 2 * soft.friction_deg)
      << "t/t_s = 1: " << hard.friction_deg << " deg, rates reading: " << soft.friction_deg << " deg";
  // Yet neither setting's dashpots carry as much as one percent of q (measured: 0.31 % and
  // 0.24 %): the rate acts on the rearrangements, which stronger damping slows down.
  EXPECT_LT(std::abs(hard.viscous_share_slow), 0.01);
  EXPECT_LT(std::abs(soft.viscous_share_slow), 0.01);
  std::printf("[ measured ] 8 x 8 at 160 kPa, dashpots' share of q at %.0e/t_s: %.3g (t/t_s = 1), "
              "%.3g (rates reading)\n", kSlowRate, hard.viscous_share_slow, soft.viscous_share_slow);
}
